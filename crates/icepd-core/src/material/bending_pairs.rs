//! Bending pairs: the plate bending of thin bodies one or two layers thick (docs/theory.md §6c).
//!
//! Bonds between particles of one layer lie on its mid-surface and do not stretch when it bends, so a
//! one-layer body has no bending stiffness and a two-layer one about half. Each particle `i` of such a
//! run and each in-plane lattice offset `o` within the horizon (one of `±o`) with both `j = i + o` and
//! `k = i − o` in the body form a pair with the energy `½ s |d|²`, `d` the second difference of the
//! displacements `u_j + u_k − 2 u_i`. `d` vanishes under any rigid motion and under uniform strain; it
//! is `κ (o·e)²` times the normal under a curvature `κ` along `e`. The pair acts while both bonds
//! `(i, j)` and `(i, k)` are alive. Forces `2 s d` on `i` and `−s d` on `j` and `k` balance, and their
//! moment vanishes. Each particle sums every pair it belongs to in a fixed order, so results do not
//! depend on the thread count.
//!
//! Calibration: the pair weights `g` (`AXIS_WEIGHT` on the lattice axes, 1 off them) make the pair
//! energy isotropic on the square lattice, with Poisson coupling 1/3; `s = κ_i g` with
//! `κ_i = A Δx² / max(Σ g o_u⁴, Σ g o_v⁴)` over the particle's own pairs (a particle near an edge
//! keeps the bending stiffness along it), and `A` the plate modulus per layer, `STIFFNESS` times
//! the share of `E h³/12` the bonds lack (thin.rs `missing_bending`) over the run's layers.

use crate::discretization::neighbors::{Families, BLOCK, GROUP};
use crate::discretization::record::Rec;
use crate::discretization::thin;
use crate::material::pmb::lattice_modulus_ratio;
use crate::material::Model;
use crate::solver::simulation::BodyParams;
use rayon::prelude::*;
use std::collections::HashMap;

/// The pair plate's modulus over `E h³/12`: with Poisson coupling 1/3 it cannot match a ν = 1/4
/// plate (`E h³/(12(1 − ν²))`) and a free beam (`E h³/12` under `1 − 1/9` of it) at once; the
/// geometric mean of the two, `sqrt((16/15)(9/8))`, leaves each within 2.7% (docs/theory.md §6c).
pub const STIFFNESS: f64 = 1.0954451150103321;

/// The bending stiffness the pairs give under uniaxial stress (a free beam), over what `STIFFNESS`
/// asks: the anticlastic curvature `−κ/3` relaxes `1/9` of it.
pub const UNIAXIAL: f64 = STIFFNESS * 8.0 / 9.0;

/// The smallest horizon (in spacings) whose stencil can be made isotropic: it needs the diagonal
/// offsets (1, ±1).
pub const MIN_HORIZON: f64 = 1.5;

/// The offsets of the pair stencil in a lattice plane with a horizon of `m` spacings, one of each
/// `±o`, with their weights `g`.
pub fn stencil(m: f64) -> Vec<([i64; 2], f64)> {
    let r = m.ceil() as i64;
    let mut half = Vec::new();
    for a in -r..=r {
        for b in -r..=r {
            let l2 = (a * a + b * b) as f64;
            // strictly inside the horizon by a rounding margin, so that both bonds are in the family
            // (which compares float distances) even for a whole-number horizon
            if l2 > 0.0 && l2.sqrt() <= m * (1.0 - 1e-9) && (a > 0 || (a == 0 && b > 0)) {
                half.push([a, b]);
            }
        }
    }
    // Σ g a²b² = Σ g a⁴ / 3 (isotropy): the axis offsets carry no a²b², so their weight sets it
    let (mut axis4, mut off4, mut off22) = (0.0, 0.0, 0.0);
    for &[a, b] in &half {
        let (a, b) = (a as f64, b as f64);
        if a == 0.0 || b == 0.0 {
            axis4 += a.powi(4) + b.powi(4);
        } else {
            off4 += a.powi(4);
            off22 += a * a * b * b;
        }
    }
    // over the half stencil Σ a⁴ on the axes is half of Σ (a⁴ + b⁴); positive from m > √2 on
    // (`MIN_HORIZON`), where the stencil has diagonal offsets
    let w = if axis4 > 0.0 { (3.0 * off22 - off4) / (0.5 * axis4) } else { 1.0 };
    half.into_iter().map(|o| (o, if o[0] == 0 || o[1] == 0 { w } else { 1.0 })).collect()
}

/// The weight of the stencil's axis offsets (`stencil`).
pub fn axis_weight(m: f64) -> f64 {
    stencil(m).iter().find(|(o, _)| o[1] == 0).map_or(1.0, |&(_, w)| w)
}

/// The pairs of a model, grouped by centre.
#[derive(Clone, Debug, Default)]
pub struct BendingPairs {
    /// Per pair: its centre and ends `[i, j, k]` as member indices, and its spring `s` (N/m).
    at: Vec<[u32; 3]>,
    spring: Vec<f64>,
    /// Per pair: the slots of bonds (i, j) and (i, k) (`with_slots`).
    slots: Vec<[u32; 2]>,
    /// The particles that belong to a pair (model indices, ascending), and per member the range of
    /// the pairs centred at it (`centred[m]..centred[m + 1]`).
    members: Vec<u32>,
    centred: Vec<u32>,
    /// Work space of `add_forces`: per member its displacement and force density, per pair `s d`.
    disp: Vec<[f64; 3]>,
    gathered: Vec<[f64; 3]>,
    tensions: Vec<[f64; 3]>,
}

impl BendingPairs {
    /// The pairs of every thin body's particles in runs of at most `thin::PAIR_LAYERS` layers;
    /// `None` where there are none. `x0` holds the model's particles, `ranges` each body's.
    pub fn build(
        x0: &[[f64; 3]],
        ranges: &[std::ops::Range<usize>],
        bodies: &[BodyParams],
    ) -> Result<Option<Self>, String> {
        let mut centre = Vec::new();
        let mut ends = Vec::new();
        let mut spring = Vec::new();
        for (b, (r, bp)) in ranges.iter().zip(bodies).enumerate() {
            if bp.thin && !r.is_empty() {
                body_pairs(&x0[r.clone()], r.start as u32, bp, &mut centre, &mut ends, &mut spring)
                    .map_err(|why| format!("body {b}: {why}"))?;
            }
        }
        if centre.is_empty() {
            return Ok(None);
        }
        let n = x0.len();
        // the members, and the pairs by centre (body_pairs appends them centre by centre, ascending)
        let mut member = vec![false; n];
        for (&c, e) in centre.iter().zip(&ends) {
            member[c as usize] = true;
            member[e[0] as usize] = true;
            member[e[1] as usize] = true;
        }
        let members: Vec<u32> = (0..n as u32).filter(|&i| member[i as usize]).collect();
        let mut index = vec![u32::MAX; n];
        for (m, &i) in members.iter().enumerate() {
            index[i as usize] = m as u32;
        }
        let at: Vec<[u32; 3]> = centre
            .iter()
            .zip(&ends)
            .map(|(&c, e)| [index[c as usize], index[e[0] as usize], index[e[1] as usize]])
            .collect();
        debug_assert!(at.windows(2).all(|w| w[0][0] <= w[1][0]));
        let mut centred = vec![0u32; members.len() + 1];
        for a in &at {
            centred[a[0] as usize + 1] += 1;
        }
        for m in 0..members.len() {
            centred[m + 1] += centred[m];
        }
        Ok(Some(BendingPairs { at, spring, members, centred, ..Default::default() }))
    }

    /// Record the bond slots of every pair in `fam`; an error if a pair's bond is not in it.
    pub fn with_slots(mut self, fam: &Families) -> Result<Self, String> {
        let mut slots = Vec::with_capacity(self.at.len());
        for a in &self.at {
            let [i, j, k] = a.map(|m| self.members[m as usize] as usize);
            let s = |j: usize| fam.slot_of(i, j).map(|s| s as u32);
            match (s(j), s(k)) {
                (Some(a), Some(b)) => slots.push([a, b]),
                _ => return Err(format!("a bending pair of particle {i} reaches beyond its family")),
            }
        }
        self.slots = slots;
        Ok(self)
    }

    pub fn len(&self) -> usize {
        self.at.len()
    }

    /// The particles in any pair.
    pub fn members(&self) -> usize {
        self.members.len()
    }

    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// Per member and its index: the Gershgorin row sum of the pairs' stiffness (N/m), `8 s` per
    /// pair it centres and `4 s` per pair it ends, for the stable step (docs/theory.md §6c).
    pub fn row_stiffness(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        // each member's ends in pair order
        let mut e = vec![0.0; self.members.len()];
        for (a, s) in self.at.iter().zip(&self.spring) {
            e[a[1] as usize] += 4.0 * s;
            e[a[2] as usize] += 4.0 * s;
        }
        self.members.iter().enumerate().zip(e).map(|((m, &i), e)| {
            let c: f64 = (self.centred[m]..self.centred[m + 1]).map(|p| 8.0 * self.spring[p as usize]).sum();
            (i as usize, c + e)
        })
    }

    /// Each member's displacement `cur − x0` into `disp`.
    fn displacements(&self, cur: &[Rec], x0: &[[f64; 3]], disp: &mut Vec<[f64; 3]>) {
        disp.resize(self.members.len(), [0.0; 3]);
        disp.par_iter_mut().with_min_len(BLOCK).zip(&self.members).for_each(|(u, &i)| {
            let i = i as usize;
            *u = [cur[i][0] - x0[i][0], cur[i][1] - x0[i][1], cur[i][2] - x0[i][2]];
        });
    }

    /// `s d` of pair p from the members' displacements `u`, zero once one of its bonds is broken.
    #[inline(always)]
    fn tension(&self, p: usize, u: &[[f64; 3]], alive: &[u8]) -> [f64; 3] {
        pair_tension(self.at[p], self.slots[p], self.spring[p], u, alive)
    }

    /// Add the pairs' force densities to `force`: each pair's `s d` once and each member's sum over
    /// the pairs it centres (in parallel), then what each pair sends its two ends, in pair order
    /// (one pass, its writes within the members' displacement-sized array). Every member's sum runs
    /// in a fixed order, so results do not depend on the thread count.
    pub fn add_forces(&mut self, cur: &[Rec], x0: &[[f64; 3]], vol: &[f64], alive: &[u8], force: &mut [[f64; 3]]) {
        let mut u = std::mem::take(&mut self.disp);
        self.displacements(cur, x0, &mut u);
        let mut t = std::mem::take(&mut self.tensions);
        t.resize(self.len(), [0.0; 3]);
        t.par_chunks_mut(BLOCK)
            .zip(self.at.par_chunks(BLOCK))
            .zip(self.slots.par_chunks(BLOCK))
            .zip(self.spring.par_chunks(BLOCK))
            .for_each(|(((t, at), slots), spring)| {
                for (((tp, &a), &sl), &s) in t.iter_mut().zip(at).zip(slots).zip(spring) {
                    *tp = pair_tension(a, sl, s, &u, alive);
                }
            });
        let mut f = std::mem::take(&mut self.gathered);
        f.resize(self.members.len(), [0.0; 3]);
        f.par_iter_mut().with_min_len(BLOCK).enumerate().for_each(|(m, fm)| {
            let mut sum = [0.0; 3];
            for p in self.centred[m]..self.centred[m + 1] {
                for q in 0..3 {
                    sum[q] += 2.0 * t[p as usize][q];
                }
            }
            *fm = sum;
        });
        for (a, tp) in self.at.iter().zip(&t) {
            for e in [a[1] as usize, a[2] as usize] {
                let fe = &mut f[e];
                for q in 0..3 {
                    fe[q] -= tp[q];
                }
            }
        }
        for (&i, f) in self.members.iter().zip(&f) {
            let v = vol[i as usize];
            for q in 0..3 {
                force[i as usize][q] += f[q] / v;
            }
        }
        self.disp = u;
        self.tensions = t;
        self.gathered = f;
    }

    /// Add each pair's energy `½ s |d|²`, as a density of its centre, to `w`.
    pub fn add_energy_density(&self, cur: &[Rec], x0: &[[f64; 3]], vol: &[f64], alive: &[u8], w: &mut [f64]) {
        let mut u = Vec::new();
        self.displacements(cur, x0, &mut u);
        for p in 0..self.len() {
            let t = self.tension(p, &u, alive); // s d
            let i = self.members[self.at[p][0] as usize] as usize;
            let s = self.spring[p];
            if s > 0.0 {
                w[i] += 0.5 * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) / s / vol[i];
            }
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.at.capacity() * 12
            + self.spring.capacity() * 8
            + self.slots.capacity() * 8
            + (self.members.capacity() + self.centred.capacity()) * 4
            + (self.disp.capacity() + self.gathered.capacity() + self.tensions.capacity()) * 24
    }
}

/// `s d` of the pair centred at member `at[0]` with ends `at[1]`, `at[2]`, its bonds at `slots` and
/// its spring `s`, from the members' displacements `u`; zero once one of its bonds is broken.
#[inline(always)]
fn pair_tension(at: [u32; 3], slots: [u32; 2], s: f64, u: &[[f64; 3]], alive: &[u8]) -> [f64; 3] {
    let live = |s: u32| alive[s as usize / GROUP] >> (s as usize % GROUP) & 1 == 1;
    if !(live(slots[0]) && live(slots[1])) {
        return [0.0; 3];
    }
    let (ui, uj, uk) = (u[at[0] as usize], u[at[1] as usize], u[at[2] as usize]);
    let mut t = [0.0; 3];
    for q in 0..3 {
        t[q] = s * (uj[q] + uk[q] - 2.0 * ui[q]);
    }
    t
}

/// The pairs of one thin body's particles (`x0`, model indices from `first`) in runs of at most
/// `thin::PAIR_LAYERS` layers, appended.
fn body_pairs(
    x0: &[[f64; 3]],
    first: u32,
    bp: &BodyParams,
    centre: &mut Vec<u32>,
    ends: &mut Vec<[u32; 2]>,
    spring: &mut Vec<f64>,
) -> Result<(), String> {
    let h = bp.bond.spacing;
    let (keys, runs) =
        thin::runs_with_axis(x0, h).ok_or("thin needs particles on the body's lattice (a body built from a shape)")?;
    if !thin::paired(&runs.iter().map(|r| r.0).collect::<Vec<u8>>()) {
        return Ok(());
    }
    if bp.bond.model != Model::Pmb {
        return Err("thin is for PMB bodies".into());
    }
    let m = bp.bond.horizon / h;
    if m < MIN_HORIZON {
        return Err(format!("thin at 1-2 layers needs a horizon of at least {MIN_HORIZON} spacings (bending pairs)"));
    }
    let at: HashMap<[i64; 3], u32> = keys.iter().enumerate().map(|(i, &k)| (k, i as u32)).collect();
    let st = stencil(m);
    // the lattice's Young's modulus (uniaxial stress) from its micromodulus (calibrate.rs, ν = 1/4)
    let k_bulk = bp.bond.c * std::f64::consts::PI * bp.bond.horizon.powi(4) * lattice_modulus_ratio(m) / 18.0;
    let e = 1.5 * k_bulk;
    let mut plate = [0.0; thin::PAIR_LAYERS + 1];
    for (n, a) in plate.iter_mut().enumerate().skip(1) {
        let t = n as f64 * h;
        *a = STIFFNESS * thin::missing_bending(m, n) * e * t.powi(3) / 12.0 / n as f64;
    }
    let h4 = h.powi(4);
    for (i, (&key, &(n, _, axis))) in keys.iter().zip(&runs).enumerate() {
        let n = n as usize;
        if n > thin::PAIR_LAYERS || plate[n] <= 0.0 {
            continue;
        }
        let axis = axis as usize;
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let start = centre.len();
        let (mut su, mut sv) = (0.0, 0.0);
        for &([a, b], g) in &st {
            let mut o = [0i64; 3];
            o[u] = a;
            o[v] = b;
            let plus = [key[0] + o[0], key[1] + o[1], key[2] + o[2]];
            let minus = [key[0] - o[0], key[1] - o[1], key[2] - o[2]];
            if let (Some(&j), Some(&k)) = (at.get(&plus), at.get(&minus)) {
                centre.push(first + i as u32);
                ends.push([first + j, first + k]);
                spring.push(g);
                su += g * (a as f64).powi(4) * h4;
                sv += g * (b as f64).powi(4) * h4;
            }
        }
        let s = su.max(sv);
        if s > 0.0 {
            let kappa = plate[n] * h * h / s;
            for w in &mut spring[start..] {
                *w *= kappa;
            }
        } else {
            centre.truncate(start);
            ends.truncate(start);
            spring.truncate(start);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::failure::Criterion;
    use crate::material::{pmb, BondParams};
    use crate::solver::simulation::Simulation;

    const H: f64 = 0.002;
    const E: f64 = 70e9;

    fn sheet_params(thin: bool) -> BodyParams {
        let k = pmb::bulk_modulus(E, 0.25);
        let delta = 3.015 * H;
        BodyParams {
            density: 2700.0,
            bond: BondParams {
                model: Model::Pmb,
                c: pmb::bond_constant(k, delta) / lattice_modulus_ratio(3.015),
                bulk: k,
                shear: 0.4 * E,
                inverse_length: false,
                horizon: delta,
                spacing: H,
                failure: Criterion::NEVER,
            },
            surface_correction: false,
            thin,
            flexural: false,
            at_surface: false,
        }
    }

    /// A one-layer sheet `nx` by `ny` particles in the xy plane.
    fn sheet(nx: usize, ny: usize, thin: bool) -> Simulation {
        let mut pts = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                pts.push([i as f64 * H, j as f64 * H, 0.0]);
            }
        }
        let vols = vec![H * H * H; pts.len()];
        Simulation::new(&pts, &vols, &vec![0u16; pts.len()], &[sheet_params(thin)]).unwrap()
    }

    /// The particle at (8, 8) spacings: 5 or more from every edge of a 16 x 16 sheet.
    fn middle(s: &Simulation) -> usize {
        (0..s.len()).find(|&i| (s.x0[i][0] - 8.0 * H).abs() < 1e-9 && (s.x0[i][1] - 8.0 * H).abs() < 1e-9).unwrap()
    }

    /// A pseudo-random small deformation of every particle.
    fn deform(s: &mut Simulation) {
        for i in 0..s.len() {
            let r = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
            s.cur[i][0] += 1e-5 * r;
            s.cur[i][1] -= 3e-6 * r * r;
            s.cur[i][2] += 1e-5 * (r * r - 0.1);
        }
    }

    fn pair_energy_density(sim: &Simulation) -> Vec<f64> {
        let mut w = vec![0.0; sim.len()];
        sim.bending.as_ref().unwrap().add_energy_density(&sim.cur, &sim.x0, &sim.vol, &sim.fam.alive, &mut w);
        w
    }

    #[test]
    fn a_whole_number_horizon_builds_and_a_thick_body_keeps_its_steps_unpaired() {
        // δ = 3 Δx exactly: the offset (3, 0) is kept out of the stencil, its bond being at the
        // family's edge; and a 3-layer plate with a one-layer lip along one side (its stair step)
        // has no pairs: the lip keeps the surface correction
        let mut pts = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                pts.push([i as f64 * H, j as f64 * H, 0.0]);
            }
        }
        let mut bp = sheet_params(true);
        bp.bond.horizon = 3.0 * H;
        let vols = vec![H.powi(3); pts.len()];
        let s = Simulation::new(&pts, &vols, &vec![0u16; pts.len()], &[bp]).unwrap();
        assert!(s.bending.is_some() && stencil(3.0).len() == 12);
        let mut thick = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                for k in 0..(if i < 10 { 3 } else { 1 }) {
                    thick.push([i as f64 * H, j as f64 * H, k as f64 * H]);
                }
            }
        }
        let vols = vec![H.powi(3); thick.len()];
        let s = Simulation::new(&thick, &vols, &vec![0u16; thick.len()], &[sheet_params(true)]).unwrap();
        assert!(s.bending.is_none());
    }

    #[test]
    fn only_thin_one_and_two_layer_bodies_get_pairs() {
        assert!(sheet(12, 12, false).bending.is_none());
        let s = sheet(12, 12, true);
        // every particle at least 3 spacings from the edges centres all 14 pairs
        let b = s.bending.as_ref().unwrap();
        assert!(b.len() > 6 * 6 * 14 && b.len() < 12 * 12 * 14, "{}", b.len());
    }

    #[test]
    fn cylindrical_bending_energy_is_the_plate_modulus() {
        // w = κ x²/2: away from the edges each particle holds A κ²/2 per area, A = STIFFNESS E h³/12
        for (axis, kappa) in [(0usize, 0.7), (1, -1.3)] {
            let mut s = sheet(16, 16, true);
            for i in 0..s.len() {
                let c = s.x0[i][axis];
                s.cur[i][2] = s.x0[i][2] + 0.5 * kappa * c * c;
            }
            let w = pair_energy_density(&s);
            let a = STIFFNESS * E * H.powi(3) / 12.0;
            let want = 0.5 * a * kappa * kappa / H; // per volume: a particle holds H² of area and H³ of volume
            let got = w[middle(&s)];
            assert!((got / want - 1.0).abs() < 1e-9, "axis {axis}: {got} {want}");
        }
    }

    #[test]
    fn twist_and_saddle_follow_the_isotropic_plate() {
        // energy density A/2 (κxx² + κyy² + 2ν κxx κyy + 2(1 − ν) κxy²) with ν = 1/3 (isotropic pairs)
        let (kxx, kyy, kxy) = (0.4, -0.9, 0.6);
        let mut s = sheet(16, 16, true);
        for i in 0..s.len() {
            let (x, y) = (s.x0[i][0], s.x0[i][1]);
            s.cur[i][2] = 0.5 * kxx * x * x + 0.5 * kyy * y * y + kxy * x * y;
        }
        let w = pair_energy_density(&s);
        let a = STIFFNESS * E * H.powi(3) / 12.0;
        let nu = 1.0 / 3.0;
        let want = 0.5 * a * (kxx * kxx + kyy * kyy + 2.0 * nu * kxx * kyy + 2.0 * (1.0 - nu) * kxy * kxy) / H;
        let got = w[middle(&s)];
        assert!((got / want - 1.0).abs() < 1e-9, "{got} {want}");
    }

    #[test]
    fn forces_balance_and_vanish_under_rigid_motion() {
        let mut s = sheet(10, 9, true);
        // a pseudo-random deformation: the pairs' forces sum to zero, and so do their moments
        deform(&mut s);
        let mut b = s.bending.take().unwrap();
        let mut f = vec![[0.0; 3]; s.len()];
        b.add_forces(&s.cur, &s.x0, &s.vol, &s.fam.alive, &mut f);
        let (mut sum, mut moment, mut scale) = ([0.0f64; 3], [0.0f64; 3], 0.0f64);
        for i in 0..s.len() {
            let (y, fv) =
                ([s.cur[i][0], s.cur[i][1], s.cur[i][2]], [f[i][0] * s.vol[i], f[i][1] * s.vol[i], f[i][2] * s.vol[i]]);
            for q in 0..3 {
                sum[q] += fv[q];
                scale = scale.max(fv[q].abs());
            }
            moment[0] += y[1] * fv[2] - y[2] * fv[1];
            moment[1] += y[2] * fv[0] - y[0] * fv[2];
            moment[2] += y[0] * fv[1] - y[1] * fv[0];
        }
        assert!(scale > 0.0);
        assert!(sum.iter().all(|v| v.abs() < 1e-9 * scale), "{sum:?} {scale}");
        assert!(moment.iter().all(|v| v.abs() < 1e-9 * scale * 10.0 * H), "{moment:?}");
        // a rigid rotation by 30° about x and a shift leave no pair force
        let (c, sn) = ((30f64).to_radians().cos(), (30f64).to_radians().sin());
        for i in 0..s.len() {
            let x = s.x0[i];
            s.cur[i][0] = x[0] + 0.01;
            s.cur[i][1] = c * x[1] - sn * x[2];
            s.cur[i][2] = sn * x[1] + c * x[2] - 0.02;
        }
        let mut f = vec![[0.0; 3]; s.len()];
        b.add_forces(&s.cur, &s.x0, &s.vol, &s.fam.alive, &mut f);
        let ref_force = b.spring[0] * 1e-6 / (H * H * H); // what a 1 µm second difference would give
        assert!(f.iter().flatten().all(|v| v.abs() < 1e-6 * ref_force), "{:?}", f[40]);
    }

    #[test]
    fn forces_are_each_members_sum_in_pair_order() {
        // the scatter to the ends gives, bit for bit, each member's sum of 2 s d over the pairs it
        // centres and then of −s d over the pairs it ends, in pair order, from s d = s (u_j + u_k − 2 u_i)
        let mut s = sheet(11, 10, true);
        deform(&mut s);
        for k in (0..s.fam.alive.len()).step_by(7) {
            s.fam.alive[k] &= 0b1011_0111; // some bonds broken
        }
        let mut b = s.bending.take().unwrap();
        let mut got = vec![[0.0; 3]; s.len()];
        b.add_forces(&s.cur, &s.x0, &s.vol, &s.fam.alive, &mut got);
        let live = |slot: u32| s.fam.alive[slot as usize / GROUP] >> (slot as usize % GROUP) & 1 == 1;
        let model = |m: u32| b.members[m as usize] as usize;
        let t: Vec<[f64; 3]> = (0..b.len())
            .map(|p| {
                let [i, j, k] = b.at[p].map(model);
                let u = |n: usize, q: usize| s.cur[n][q] - s.x0[n][q];
                let on = live(b.slots[p][0]) && live(b.slots[p][1]);
                std::array::from_fn(|q| if on { b.spring[p] * (u(j, q) + u(k, q) - 2.0 * u(i, q)) } else { 0.0 })
            })
            .collect();
        assert!(t.iter().any(|t| t[2] != 0.0) && t.iter().any(|t| t[2] == 0.0));
        let mut want = vec![[0.0; 3]; s.len()];
        for m in 0..b.members() {
            let mut sum = [0.0; 3];
            for (p, a) in b.at.iter().enumerate().filter(|(_, a)| a[0] as usize == m) {
                assert_eq!(a[0] as usize, m);
                sum = std::array::from_fn(|q| sum[q] + 2.0 * t[p][q]);
            }
            for (p, _) in b.at.iter().enumerate().filter(|(_, a)| a[1] as usize == m || a[2] as usize == m) {
                sum = std::array::from_fn(|q| sum[q] - t[p][q]);
            }
            let i = model(m as u32);
            want[i] = std::array::from_fn(|q| sum[q] / s.vol[i]);
        }
        assert_eq!(got, want);
    }

    #[test]
    fn pairs_lower_the_stable_step_and_a_broken_bond_ends_its_pairs() {
        let plain = sheet(12, 12, false).stable_dt;
        let mut s = sheet(12, 12, true);
        // the thin weights stiffen the one-layer membrane (0.46x without) and the pairs add to it
        assert!(s.stable_dt < plain, "{} {plain}", s.stable_dt);
        for i in 0..s.len() {
            s.cur[i][2] += 1e-4 * (s.x0[i][0] / H).powi(2);
        }
        let before: f64 = pair_energy_density(&s).iter().sum();
        s.fam.alive.iter_mut().for_each(|a| *a = 0);
        let after: f64 = pair_energy_density(&s).iter().sum();
        assert!(before > 0.0 && after == 0.0);
    }

    #[test]
    fn a_free_sheet_vibrating_in_bending_keeps_its_energy() {
        // the pairs' forces derive from the energy `energy_density` counts: kinetic + strain stays
        // put over many periods (velocity Verlet, dt half the stable step)
        let mut s = sheet(14, 14, true);
        for i in 0..s.len() {
            let (x, y) = (s.x0[i][0] / (13.0 * H) - 0.5, s.x0[i][1] / (13.0 * H) - 0.5);
            s.vel[i][2] = 0.05 * (1.0 - 4.0 * x * x) * (1.0 - 4.0 * y * y);
        }
        let dt = 0.5 * s.stable_dt;
        s.set_dt(dt);
        let total = |s: &Simulation| crate::observe::kinetic_energy(s) + crate::observe::strain_energy(s);
        let e0 = total(&s);
        s.advance(4000).unwrap();
        let strain = crate::observe::strain_energy(&s);
        let mut w = vec![0.0; s.len()];
        s.bending.as_ref().unwrap().add_energy_density(&s.cur, &s.x0, &s.vol, &s.fam.alive, &mut w);
        let pairs: f64 = w.iter().zip(&s.vol).map(|(w, v)| w * v).sum();
        assert!(pairs > 0.1 * strain, "the sheet bends: pairs {pairs} of {strain}");
        let e1 = total(&s);
        assert!((e1 / e0 - 1.0).abs() < 2e-3, "{e0} -> {e1}");
    }

    #[test]
    fn one_and_two_layer_plates_bend_as_reported() {
        let m = 3.015;
        let one = thin::corrected_moduli(m, 1, false, true).unwrap();
        assert!((one[0] - 1.0).abs() < 1e-9 && (one[1] - UNIAXIAL).abs() < 1e-9, "{one:?}");
        let two = thin::corrected_moduli(m, 2, false, true).unwrap();
        assert!((two[0] - 1.0).abs() < 1e-9 && two[1] > 0.97 && two[1] < 1.0, "{two:?}");
        // without thin a single layer has no bending stiffness
        assert_eq!(thin::corrected_moduli(m, 1, false, false).unwrap()[1], 0.0);
    }

    #[test]
    fn stencil_is_isotropic() {
        // Σ g a²b² = Σ g a⁴/3 and the axis weight positive, for the horizons in use
        for m in [1.5, 2.015, 3.015, 4.015, 5.015] {
            let st = stencil(m);
            let a4: f64 = st.iter().map(|(o, g)| g * (o[0] as f64).powi(4)).sum();
            let b4: f64 = st.iter().map(|(o, g)| g * (o[1] as f64).powi(4)).sum();
            let ab: f64 = st.iter().map(|(o, g)| g * (o[0] * o[0] * o[1] * o[1]) as f64).sum();
            assert!((a4 - b4).abs() < 1e-12 * a4, "{m}");
            assert!((ab - a4 / 3.0).abs() < 1e-12 * a4, "{m}: {ab} {a4}");
            assert!(axis_weight(m) > 0.0);
        }
        // m = 3.015: 14 pairs; the axis weight (3·100 − 136)/196 worked by hand
        assert_eq!(stencil(3.015).len(), 14);
        assert!((axis_weight(3.015) - 164.0 / 196.0).abs() < 1e-12);
    }
}
