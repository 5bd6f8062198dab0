//! Bonds across the shared surface of two bodies (docs/physics.md §7, the EIDI study): ice adhered to a
//! substrate. A bond from `i` in the first body to `j` in the second is split by the interface plane
//! into `ℓ_A` and `ℓ_B`; series springs give `c_AB = |ξ| / (ℓ_A/c_A + ℓ_B/c_B)`. Bonds along the
//! interface normal (the lattice's most normal crossing direction) are *tensile*, all others
//! *shear*; each kind has its own critical stretch, calibrated from the interfacial fracture energies
//! by a discrete sum over the crossing bonds actually present:
//! `G_S A = Σ_shear e_ij s_S²` and `G_T A = Σ_tensile e_ij s_T² + Σ_shear e_ij s_S²`,
//! with `e_ij = ½ c_AB |ξ| β V_i V_j` the bond's energy per squared stretch and `A` the interface area.
//! A slip along the interface stretches only the shear bonds leaning along it (about 40% of their
//! energy coefficient on a cubic lattice; the others shorten or turn). `G_S` is spread over all shear
//! bonds as the EIDI study does (`ShearCalibration::All`, the default) or over those that a slip stretches
//! (`ShearCalibration::Slip`, so that a shear-off test releases `G_S`).
//! Interface bonds act as PMB bonds (force `c_AB β V_j s`, breaking in tension only).

use crate::discretization::neighbors::{partial_volume, split_mut, Grid, BLOCK};
use crate::discretization::record::Rec;
use crate::error::Error;
use crate::geometry::vec3::dot;
pub use crate::spec::{InterfaceSpec, ShearCalibration, Strength};
use rayon::prelude::*;

/// What the build found, for `icepd check` and the summary.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Calibration {
    pub tensile_bonds: u64,
    pub shear_bonds: u64,
    /// Interface area (m²) over which the bodies face each other (`facing_area`): the first body's
    /// facing layer, each particle's layer area weighted by the share of its cell over the second body.
    pub area: f64,
    /// Position of the plane along the unit normal (pointing from the first body to the second).
    pub offset: f64,
    #[serde(rename = "tensile_critical_stretch")]
    pub tensile_stretch: f64,
    #[serde(rename = "shear_critical_stretch")]
    pub shear_stretch: f64,
    /// `Σ e_ij` per unit area of each kind (J/m² per squared stretch).
    pub tensile_energy_coefficient: f64,
    pub shear_energy_coefficient: f64,
    /// Share of the shear bonds' energy coefficient in bonds that a slip along an in-plane lattice
    /// direction stretches.
    pub slip_share: f64,
}

pub struct Interface {
    pub name: String,
    pub bodies: [u16; 2],
    /// Rows for every particle (empty for particles away from the interface), ascending in j.
    start: Vec<u32>,
    nbr: Vec<u32>,
    len: Vec<f64>,
    /// `c_AB β V_j` per directed bond.
    k: Vec<f64>,
    crit: Vec<f64>,
    tensile: Vec<bool>,
    pub alive: Vec<u8>,
    /// Particle ranges of the force pass's blocks, with the bond ranges they own.
    blocks: Vec<(usize, usize)>,
    /// Particles of the first body that hold interface bonds at the start.
    adhered: Vec<u32>,
    pub calibration: Calibration,
}

/// The area over which the two bodies face each other across the plane: for each particle of the
/// first body's facing layer (`n · x` within half a spacing of `top_a`, its highest), its layer area
/// `V/Δx_A` times the share of its square cell (side Δx_A, in the plane) that the cells of the second
/// body's facing layer (within half a spacing of `low_b`, side Δx_B) cover. Where the first body
/// overhangs the second, its particles beyond the edge do not count, though their diagonal bonds
/// reach across; the EIDI study's ice on a larger skin counts its whole layer. Exact for lattices aligned
/// with the in-plane axes (`along`, a lattice axis projected on the plane, and `n × along`).
fn facing_area(
    x0: &[[f64; 3]],
    vols: &[f64],
    (ra, rb): (std::ops::Range<usize>, std::ops::Range<usize>),
    n: [f64; 3],
    (top_a, low_b): (f64, f64),
    (dx_a, dx_b): (f64, f64),
    along: [f64; 3],
) -> f64 {
    let e1 = along.map(|c| c / dot(along, along).sqrt());
    let e2 = [n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0]];
    let uv = |x: [f64; 3]| (dot(e1, x), dot(e2, x));
    let cell = |(u, v): (f64, f64)| ((u / dx_b).floor() as i64, (v / dx_b).floor() as i64);
    let mut layer: std::collections::HashMap<(i64, i64), Vec<(f64, f64)>> = std::collections::HashMap::new();
    for j in rb.filter(|&j| dot(n, x0[j]) < low_b + 0.5 * dx_b) {
        let p = uv(x0[j]);
        layer.entry(cell(p)).or_default().push(p);
    }
    // cells of the second body within (Δx_A + Δx_B)/2 along each axis can overlap a first-body cell
    let reach = (0.5 * (dx_a + dx_b) / dx_b).ceil() as i64;
    let overlap =
        |a: f64, b: f64| ((a + 0.5 * dx_a).min(b + 0.5 * dx_b) - (a - 0.5 * dx_a).max(b - 0.5 * dx_b)).max(0.0);
    let covered = |p: (f64, f64)| {
        let (cu, cv) = cell(p);
        let mut s = 0.0;
        for a in cu - reach..=cu + reach {
            for b in cv - reach..=cv + reach {
                for q in layer.get(&(a, b)).into_iter().flatten() {
                    s += overlap(p.0, q.0) * overlap(p.1, q.1);
                }
            }
        }
        (s / (dx_a * dx_a)).min(1.0)
    };
    ra.filter(|&i| dot(n, x0[i]) > top_a - 0.5 * dx_a).map(|i| vols[i] * covered(uv(x0[i]))).sum::<f64>() / dx_a
}

/// The bond constant, horizon and spacing of a body as the interface needs them.
#[derive(Clone, Copy, Debug)]
pub struct Side {
    pub c: f64,
    pub horizon: f64,
    pub spacing: f64,
}

impl Interface {
    /// Find the crossing bonds between the two bodies (within the smaller horizon) and calibrate.
    pub fn build(
        spec: &InterfaceSpec,
        x0: &[[f64; 3]],
        vols: &[f64],
        ranges: &[std::ops::Range<usize>],
        sides: [Side; 2],
    ) -> Result<Interface, Error> {
        let name = &spec.name;
        let bad = |m: String| Error::invalid(&spec.key, format!("interface {name:?}: {m}"));
        let [a, b] = spec.bodies;
        if a == b {
            return Err(bad("needs two different bodies".into()));
        }
        let (ra, rb) = (ranges[a as usize].clone(), ranges[b as usize].clone());
        let horizon = sides[0].horizon.min(sides[1].horizon);
        let nn = dot(spec.normal, spec.normal).sqrt();
        if !(nn > 0.0) || !nn.is_finite() {
            return Err(bad("normal must be a non-zero vector".into()));
        }
        let grid = Grid::new(x0, rb.clone(), horizon);
        let pairs: Vec<(u32, u32, f64)> = ra
            .clone()
            .into_par_iter()
            .with_min_len(BLOCK)
            .flat_map_iter(|i| {
                let mut v = Vec::new();
                grid.visit(i, |j, r| v.push((i as u32, j, r)));
                v.sort_unstable_by_key(|p| p.1);
                v
            })
            .collect();
        if pairs.is_empty() {
            return Err(bad("the two bodies have no particles within a horizon of each other".into()));
        }
        // orient the normal from the first body to the second, and put the plane midway between the
        // facing layers
        let mut n = spec.normal.map(|x| x / nn);
        let (sa, sb) = pairs
            .iter()
            .fold((0.0, 0.0), |(sa, sb), &(i, j, _)| (sa + dot(n, x0[i as usize]), sb + dot(n, x0[j as usize])));
        if sb < sa {
            n = n.map(|x| -x);
        }
        let top_a = pairs.iter().map(|&(i, _, _)| dot(n, x0[i as usize])).fold(f64::NEG_INFINITY, f64::max);
        let low_b = pairs.iter().map(|&(_, j, _)| dot(n, x0[j as usize])).fold(f64::INFINITY, f64::min);
        if !(top_a < low_b) {
            return Err(bad(format!(
                "the bodies do not face each other across a plane with normal [{}, {}, {}] (they overlap along it)",
                spec.normal[0], spec.normal[1], spec.normal[2]
            )));
        }
        let offset = 0.5 * (top_a + low_b);
        struct Bond {
            i: u32,
            j: u32,
            l: f64,
            c: f64,
            cos: f64,
        }
        let bonds: Vec<Bond> = pairs
            .iter()
            .filter_map(|&(i, j, l)| {
                let (hi, hj) = (dot(n, x0[i as usize]), dot(n, x0[j as usize]));
                if !(hi < offset && offset < hj) {
                    return None;
                }
                let t = (offset - hi) / (hj - hi); // share of the bond inside the first body
                let c = 1.0 / (t / sides[0].c + (1.0 - t) / sides[1].c);
                Some(Bond { i, j, l, c, cos: (hj - hi) / l })
            })
            .collect();
        if bonds.is_empty() {
            return Err(bad("no bond crosses the plane between the bodies".into()));
        }
        let most_normal = bonds.iter().map(|b| b.cos).fold(0.0, f64::max);
        let is_tensile = |b: &Bond| b.cos >= most_normal - 1e-9;
        let spacing = sides[0].spacing;
        let energy = |b: &Bond| {
            0.5 * b.c * b.l * partial_volume(b.l, horizon, spacing) * vols[b.i as usize] * vols[b.j as usize]
        };
        // an in-plane slip direction: the lattice axis most perpendicular to the normal, projected
        let axis = (0..3).min_by(|&p, &q| n[p].abs().total_cmp(&n[q].abs())).unwrap();
        let mut slip = [0.0; 3];
        slip[axis] = 1.0;
        let along = dot(slip, n);
        let slip = [0, 1, 2].map(|c| slip[c] - along * n[c]);
        let (mut kt, mut ks, mut kslip, mut nt, mut ns) = (0.0, 0.0, 0.0, 0u64, 0u64);
        for b in &bonds {
            if is_tensile(b) {
                kt += energy(b);
                nt += 1;
            } else {
                ks += energy(b);
                ns += 1;
                let xi = [0, 1, 2].map(|c| x0[b.j as usize][c] - x0[b.i as usize][c]);
                if dot(xi, slip) > 1e-9 * b.l {
                    kslip += energy(b);
                }
            }
        }
        let slip_share = if ks > 0.0 { kslip / ks } else { 0.0 };
        let area =
            facing_area(x0, vols, (ra.clone(), rb.clone()), n, (top_a, low_b), (spacing, sides[1].spacing), slip);
        if !(area > 0.0) {
            return Err(bad("the bodies' facing layers do not overlap in the plane (no interface area)".into()));
        }
        let (kt, ks) = (kt / area, ks / area);
        let share = match spec.shear_calibration {
            ShearCalibration::Slip => slip_share,
            ShearCalibration::All => 1.0,
        };
        let s_shear = match spec.shear {
            Strength::Stretch(s) => s,
            Strength::Energy(g) if ks > 0.0 => (g / (share * ks)).sqrt(),
            Strength::Energy(_) => return Err(bad("no shear bonds cross it (horizon under two spacings?)".into())),
        };
        let s_tensile = match spec.tensile {
            Strength::Stretch(s) => s,
            Strength::Energy(g) => {
                let rest = g - ks * s_shear * s_shear;
                if !(rest > 0.0) {
                    return Err(bad(format!(
                        "tensile_fracture_energy {g} J/m² must exceed the energy all shear bonds release \
                         in an opening crack ({:.4e} J/m²{}; docs/physics.md §7)",
                        ks * s_shear * s_shear,
                        if share < 1.0 {
                            format!(
                                ", the shear energy over the slip share {share:.3} of the shear bonds; \
                                 shear_calibration = \"all\" spreads it over all of them instead"
                            )
                        } else {
                            String::new()
                        }
                    )));
                }
                (rest / kt).sqrt()
            }
        };
        // directed rows: each bond from both ends, ascending in the partner
        let np = x0.len();
        let mut directed: Vec<(u32, u32, f64, f64, f64, bool)> = Vec::with_capacity(2 * bonds.len());
        for bd in &bonds {
            let t = is_tensile(bd);
            let s = if t { s_tensile } else { s_shear };
            let beta = partial_volume(bd.l, horizon, spacing);
            directed.push((bd.i, bd.j, bd.l, bd.c * beta * vols[bd.j as usize], s, t));
            directed.push((bd.j, bd.i, bd.l, bd.c * beta * vols[bd.i as usize], s, t));
        }
        directed.sort_unstable_by_key(|d| (d.0, d.1));
        let mut start = vec![0u32; np + 1];
        for d in &directed {
            start[d.0 as usize + 1] += 1;
        }
        for i in 0..np {
            start[i + 1] += start[i];
        }
        let blocks = (0..np.div_ceil(BLOCK)).map(|k| (k * BLOCK, ((k + 1) * BLOCK).min(np))).collect();
        let mut adhered: Vec<u32> = bonds.iter().map(|b| b.i).collect();
        adhered.sort_unstable();
        adhered.dedup();
        Ok(Interface {
            name: name.clone(),
            bodies: spec.bodies,
            start,
            nbr: directed.iter().map(|d| d.1).collect(),
            len: directed.iter().map(|d| d.2).collect(),
            k: directed.iter().map(|d| d.3).collect(),
            crit: directed.iter().map(|d| d.4).collect(),
            tensile: directed.iter().map(|d| d.5).collect(),
            alive: vec![1; directed.len()],
            blocks,
            adhered,
            calibration: Calibration {
                tensile_bonds: nt,
                shear_bonds: ns,
                area,
                offset,
                tensile_stretch: s_tensile,
                shear_stretch: s_shear,
                tensile_energy_coefficient: kt,
                shear_energy_coefficient: ks,
                slip_share,
            },
        })
    }

    /// Add the interface bond forces to `force`. A bond breaks (from the next step on) at the step
    /// nearest to its stretch crossing the critical one: when `s + ½ Δt ṡ > s_c`, with the stretch
    /// rate `ṡ` from the particles' velocities. Breaking only once `s > s_c` would remove bonds on
    /// average half a step's stretch past critical and dissipate O(Δt) too much energy
    /// (docs/theory.md "Interfaces").
    /// `hold`: the bonds do not break (a relaxation between its failure tests, solver/relaxation.rs).
    pub fn add_forces(&mut self, cur: &[Rec], vel: &[[f64; 3]], dt: f64, hold: bool, force: &mut [[f64; 3]]) {
        let start = &self.start;
        let lens = self.blocks.iter().map(|&(a, b)| (start[b] - start[a]) as usize);
        let alive = split_mut(&mut self.alive, lens);
        let fchunks = split_mut(force, self.blocks.iter().map(|&(a, b)| b - a));
        let (nbr, len, k, crit) = (&self.nbr, &self.len, &self.k, &self.crit);
        self.blocks.par_iter().zip(alive).zip(fchunks).for_each(|((&(a, b), alive), f)| {
            let base = start[a] as usize;
            for i in a..b {
                let row = start[i] as usize..start[i + 1] as usize;
                if row.is_empty() {
                    continue;
                }
                let (yi, vi) = (cur[i], vel[i]);
                let mut acc = [0.0; 3];
                for e in row {
                    if alive[e - base] == 0 {
                        continue;
                    }
                    let j = nbr[e] as usize;
                    let (q, vj) = (cur[j], vel[j]);
                    let d = [q[0] - yi[0], q[1] - yi[1], q[2] - yi[2]];
                    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let l = len[e];
                    let w = k[e] * (r - l) / (l * r);
                    for c in 0..3 {
                        acc[c] += w * d[c];
                    }
                    let rate = (d[0] * (vj[0] - vi[0]) + d[1] * (vj[1] - vi[1]) + d[2] * (vj[2] - vi[2])) / r;
                    if !hold && r - l + 0.5 * dt * rate > crit[e] * l {
                        alive[e - base] = 0;
                    }
                }
                let fi = &mut f[i - a];
                for c in 0..3 {
                    fi[c] += acc[c];
                }
            }
        });
    }

    /// `Σ c_AB β V_j/|ξ|` of particle i (its share of the stable-step denominator, docs/physics.md §3).
    pub fn stiffness(&self, i: usize) -> f64 {
        (self.start[i] as usize..self.start[i + 1] as usize).map(|e| self.k[e] / self.len[e]).sum()
    }

    /// Particles that hold interface bonds.
    pub fn particles(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.start.len() - 1).filter(|&i| self.start[i + 1] > self.start[i])
    }

    /// Strain energy density of the living interface bonds at each particle (J/m³), added to `w`.
    pub fn add_energy_density(&self, cur: &[Rec], w: &mut [f64]) {
        let start = &self.start;
        w.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, wi)| {
            let yi = cur[i];
            for e in start[i] as usize..start[i + 1] as usize {
                if self.alive[e] == 0 {
                    continue;
                }
                let q = cur[self.nbr[e] as usize];
                let r = ((q[0] - yi[0]).powi(2) + (q[1] - yi[1]).powi(2) + (q[2] - yi[2]).powi(2)).sqrt();
                let s = (r - self.len[e]) / self.len[e];
                *wi += 0.25 * self.k[e] * s * s * self.len[e];
            }
        });
    }

    /// Share of each particle's interface bonds that broke (0 where it has none).
    pub fn detachment(&self) -> Vec<f64> {
        (0..self.start.len() - 1)
            .map(|i| {
                let row = self.start[i] as usize..self.start[i + 1] as usize;
                if row.is_empty() {
                    return 0.0;
                }
                let dead = self.alive[row.clone()].iter().filter(|&&a| a == 0).count();
                dead as f64 / row.len() as f64
            })
            .collect()
    }

    /// Stripping (exfoliation) rate: the share of the first body's interface particles that have
    /// lost all their interface bonds (docs/physics.md §7).
    pub fn stripping_rate(&self) -> f64 {
        let gone = self
            .adhered
            .iter()
            .filter(|&&i| {
                let i = i as usize;
                self.alive[self.start[i] as usize..self.start[i + 1] as usize].iter().all(|&a| a == 0)
            })
            .count();
        gone as f64 / self.adhered.len() as f64
    }

    /// Shares of the tensile and of the shear bonds that broke.
    pub fn broken_shares(&self) -> (f64, f64) {
        let (mut n, mut dead) = ([0usize; 2], [0usize; 2]);
        for (&t, &a) in self.tensile.iter().zip(&self.alive) {
            n[t as usize] += 1;
            dead[t as usize] += (a == 0) as usize;
        }
        let share = |k: usize| if n[k] > 0 { dead[k] as f64 / n[k] as f64 } else { 0.0 };
        (share(1), share(0))
    }

    pub fn bonds(&self) -> usize {
        self.nbr.len() / 2
    }

    pub fn bytes(&self) -> usize {
        self.start.capacity() * 4
            + self.nbr.capacity() * 4
            + (self.len.capacity() + self.k.capacity() + self.crit.capacity()) * 8
            + self.alive.capacity()
            + self.tensile.capacity()
            + self.adhered.capacity() * 4
    }
}
