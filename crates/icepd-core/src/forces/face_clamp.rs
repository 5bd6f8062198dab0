//! Boundaries held at their region's face (`at_face = true`, docs/theory.md §6d).
//!
//! Holding particles clamps a body at their centres: the cells between the held particles' centres
//! and the region's face bend and stretch as if they were free, and a beam clamped so is as soft as
//! one half a spacing longer. Here each bond between a held and a free particle is stiffened by
//! `1/(1 − f)`, `f` the share of its reference length inside held particles' cells (each point of
//! space belongs to the cell of its nearest particle), as a spring whose part `f` is rigid; so the
//! body is held at the cells' face. The extra force `(1/(1 − f) − 1)` times the bond's own acts
//! while the bond is alive (it breaks by its own stretch). PMB bonds only.

use crate::discretization::neighbors::{partial_volume, Families, BLOCK};
use crate::discretization::record::Rec;
use crate::material::pmb::pair_coefficient;
use crate::material::BondParams;
use rayon::prelude::*;

/// The largest stiffening: `f` is capped at `1 − 1/MAX_FACTOR` where a bond lies almost wholly in
/// held cells.
pub const MAX_FACTOR: f64 = 8.0;

/// Samples along a bond before the held share's ends are found by bisection.
const SAMPLES: usize = 16;

/// What the face bonds' passes read of the model: current records, surface factors `sqrt(λ)`,
/// families, and each particle's body with the bodies' parameters.
#[derive(Clone, Copy)]
pub struct View<'a> {
    pub cur: &'a [Rec],
    pub scale: &'a [f64],
    pub fam: &'a Families,
    pub params: &'a [BondParams],
    pub body: &'a [u16],
}

/// The directed bonds between held and free particles, by owner (ascending).
#[derive(Clone, Debug, Default)]
pub struct FaceBonds {
    owner: Vec<u32>,
    slot: Vec<u32>,
    /// `1/(1 − f) − 1` per bond.
    extra: Vec<f64>,
}

impl FaceBonds {
    /// The bonds of `fam` between a particle `held` at a face and a free one (neither `held` nor
    /// `fixed`, held by another boundary in every component), from reference positions `x0`; in
    /// parallel over owners, collected in owner order.
    pub fn build(held: &[bool], fixed: &[bool], x0: &[[f64; 3]], fam: &Families) -> Self {
        let free = |k: usize| !held[k] && !fixed[k];
        let rows: Vec<Vec<(u32, f64)>> = (0..x0.len())
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|i| {
                let mut row = Vec::new();
                if held[i] || free(i) {
                    fam.each_bond(i, |slot, j| {
                        if (held[i] && free(j)) || (free(i) && held[j]) {
                            let f = held_share(i, j, held, x0, fam).min(1.0 - 1.0 / MAX_FACTOR);
                            if f > 0.0 {
                                row.push((slot as u32, f / (1.0 - f)));
                            }
                        }
                    });
                }
                row
            })
            .collect();
        let mut out = FaceBonds::default();
        for (i, row) in rows.into_iter().enumerate() {
            for (slot, extra) in row {
                out.owner.push(i as u32);
                out.slot.push(slot);
                out.extra.push(extra);
            }
        }
        out
    }

    pub fn len(&self) -> usize {
        self.owner.len()
    }

    pub fn is_empty(&self) -> bool {
        self.owner.is_empty()
    }

    pub fn bytes(&self) -> usize {
        self.owner.capacity() * 4 + self.slot.capacity() * 4 + self.extra.capacity() * 8
    }

    /// Per owner, the stable-step stiffness its face bonds add, `Σ (g − 1) β V_j sqrt(λ_j)/|ξ|`
    /// times its `sqrt(λ_i)` (the bond sum's units, integrate.rs `stable_dt`).
    pub fn row_stiffness<'a>(&'a self, v: View<'a>) -> impl Iterator<Item = (usize, f64)> + 'a {
        (0..self.len()).map(move |b| {
            let (i, slot) = (self.owner[b] as usize, self.slot[b] as usize);
            let p = &v.params[v.body[i] as usize];
            let l = v.fam.length(slot);
            let q = v.cur[v.fam.nbr[slot] as usize];
            (i, self.extra[b] * partial_volume(l, p.horizon, p.spacing) * q[3] / l * v.scale[i])
        })
    }

    /// Calls `f(b, i, slot, d, r)` for every living face bond `b` in bond order: its owner, slot,
    /// current bond vector and length.
    fn each_living(&self, cur: &[Rec], fam: &Families, mut f: impl FnMut(usize, usize, usize, [f64; 3], f64)) {
        for b in 0..self.len() {
            let (i, slot) = (self.owner[b] as usize, self.slot[b] as usize);
            if !fam.is_alive(slot) {
                continue;
            }
            let (x, q) = (cur[i], cur[fam.nbr[slot] as usize]);
            let d = [q[0] - x[0], q[1] - x[1], q[2] - x[2]];
            f(b, i, slot, d, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
        }
    }

    /// Add the extra force density of every living face bond to its owner (serially, in bond order).
    pub fn add_forces(&self, v: View, force: &mut [[f64; 3]]) {
        self.each_living(v.cur, v.fam, |b, i, slot, d, r| {
            let vq = v.cur[v.fam.nbr[slot] as usize][3];
            let w =
                pair_coefficient(&v.params[v.body[i] as usize], v.fam.length(slot), r, vq) * v.scale[i] * self.extra[b];
            for k in 0..3 {
                force[i][k] += w * d[k];
            }
        });
    }

    /// Add each living face bond's extra strain energy density, `(g − 1) ¼ c s² |ξ| β V_j sqrt(λ_i λ_j)`
    /// (pmb.rs `energy_row`), to its owner.
    pub fn add_energy_density(&self, v: View, w: &mut [f64]) {
        self.each_living(v.cur, v.fam, |b, i, slot, _, r| {
            let p = &v.params[v.body[i] as usize];
            let (l, vq) = (v.fam.length(slot), v.cur[v.fam.nbr[slot] as usize][3]);
            let s = (r - l) / l;
            w[i] += self.extra[b] * 0.25 * p.c * s * s * l * partial_volume(l, p.horizon, p.spacing) * vq * v.scale[i];
        });
    }
}

/// The share of bond (i, j)'s reference segment inside held particles' cells: the nearest particle
/// of each point, among i, j and their families (which hold it wherever the horizon is at least
/// about 1.8 spacings), decides; the ends of each held stretch are found by bisection.
fn held_share(i: usize, j: usize, held: &[bool], x0: &[[f64; 3]], fam: &Families) -> f64 {
    let mut near = vec![i, j];
    fam.each_bond(i, |_, k| near.push(k));
    fam.each_bond(j, |_, k| near.push(k));
    let (a, b) = (x0[i], x0[j]);
    let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])];
    let held_at = |t: f64| {
        let p = at(t);
        let d2 = |k: usize| (0..3).map(|c| (x0[k][c] - p[c]).powi(2)).sum::<f64>();
        // ties go to the lower index, so that the answer does not depend on the candidates' order
        let k = near.iter().copied().min_by(|&u, &v| d2(u).total_cmp(&d2(v)).then(u.cmp(&v))).unwrap();
        held[k]
    };
    // where the held status changes between t0 < t1 (held_at(t0) = h0)
    let edge = |mut t0: f64, mut t1: f64, h0: bool| {
        for _ in 0..40 {
            let m = 0.5 * (t0 + t1);
            if held_at(m) == h0 {
                t0 = m;
            } else {
                t1 = m;
            }
        }
        0.5 * (t0 + t1)
    };
    let (mut share, mut t_prev, mut h_prev, mut start) = (0.0, 0.0, held[i], 0.0);
    for s in 1..=SAMPLES {
        let t = s as f64 / SAMPLES as f64;
        let h = if s == SAMPLES { held[j] } else { held_at(t) };
        if h != h_prev {
            let e = edge(t_prev, t, h_prev);
            if h_prev {
                share += e - start;
            } else {
                start = e;
            }
        }
        t_prev = t;
        h_prev = h;
    }
    if h_prev {
        share += 1.0 - start;
    }
    share
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretization::neighbors::{survey, BodyRange, Families};

    /// A simple cubic lattice of `n` particles per axis, spacing 1, horizon `m`, with its families.
    fn lattice(n: usize, m: f64) -> (Vec<[f64; 3]>, Families) {
        let mut x = Vec::new();
        for a in 0..n {
            for b in 0..n {
                for c in 0..n {
                    x.push([a as f64 + 0.5, b as f64 + 0.5, c as f64 + 0.5]);
                }
            }
        }
        let bodies = [BodyRange { range: 0..x.len(), horizon: m, spacing: 1.0 }];
        let sv = survey(&x, &vec![1.0; x.len()], None, &bodies);
        let fam = Families::build(&x, &sv.counts, &sv.coded, &bodies);
        (x, fam)
    }

    #[test]
    fn a_bond_across_the_face_is_held_by_the_part_behind_it() {
        // held: x < 3 (the face at x = 3); bonds along x from the first free column (x = 3.5)
        let (x, fam) = lattice(8, 3.015);
        let held: Vec<bool> = x.iter().map(|p| p[0] < 3.0).collect();
        let at = |p: [f64; 3]| x.iter().position(|q| *q == p).unwrap();
        let i = at([3.5, 4.5, 4.5]);
        for (back, f) in [(2.5, 0.5), (1.5, 0.75), (0.5, 5.0 / 6.0)] {
            let j = at([back, 4.5, 4.5]);
            assert!((held_share(i, j, &held, &x, &fam) - f).abs() < 1e-9, "{back}");
            assert!((held_share(j, i, &held, &x, &fam) - f).abs() < 1e-9, "{back} reversed");
        }
        // a diagonal bond from (4.5, 4.5) to (2.5, 5.5) crosses x = 3 at 3/4 of its length
        let (i, j) = (at([4.5, 4.5, 4.5]), at([2.5, 5.5, 4.5]));
        assert!((held_share(i, j, &held, &x, &fam) - 0.25).abs() < 1e-9);
        // a bond between free particles has no held share
        assert_eq!(held_share(at([3.5, 4.5, 4.5]), at([5.5, 4.5, 4.5]), &held, &x, &fam), 0.0);
    }

    fn steel_like() -> BondParams {
        BondParams {
            model: crate::material::Model::Pmb,
            c: 1.0,
            bulk: 0.0,
            shear: 0.0,
            inverse_length: false,
            horizon: 3.015,
            spacing: 1.0,
            failure: crate::material::failure::Criterion::NEVER,
        }
    }

    #[test]
    fn uniform_strain_from_the_face_is_in_equilibrium_at_the_face() {
        // The patch test of docs/theory.md §6d: held x < 3, the free particles displaced by the
        // uniform strain u_x = ε (x − 3) that starts at the face. Away from the other surfaces the
        // free particles next to the face then feel no net force with the face bonds (as in the
        // bulk); without them the bonds into the clamp, stretched less than the bulk's, hold them
        // back too little and they are pulled on along +x.
        let (x, mut fam) = lattice(14, 3.015);
        let held: Vec<bool> = x.iter().map(|p| p[0] < 3.0).collect();
        let fb = FaceBonds::build(&held, &vec![false; x.len()], &x, &fam);
        let eps = 1e-6;
        let cur: Vec<Rec> = x
            .iter()
            .zip(&held)
            .map(|(q, &h)| Rec([if h { q[0] } else { q[0] + eps * (q[0] - 3.0) }, q[1], q[2], 1.0]))
            .collect();
        let n = x.len();
        let (p, body, scale) = ([steel_like()], vec![0u16; n], vec![1.0; n]);
        let mut f = vec![[0.0; 3]; n];
        crate::material::forces(&cur, &scale, None, &mut fam, &body, &p, &mut f);
        let bonds_only = f.clone();
        fb.add_forces(View { cur: &cur, scale: &scale, fam: &fam, params: &p, body: &body }, &mut f);
        // a bulk bond's force scale: c ε V over the family
        let unit = eps * 122.0;
        let mut tested = 0;
        for k in 0..n {
            let q = x[k];
            let inner = (4.0..10.0).contains(&q[1]) && (4.0..10.0).contains(&q[2]);
            if !held[k] && q[0] < 6.5 && inner {
                assert!(f[k].iter().all(|v| v.abs() < 1e-6 * unit), "{q:?}: {:?}", f[k]);
                // the first two columns (the third reaches the held cells by one bond)
                assert!(q[0] > 5.0 || bonds_only[k][0] > 0.01 * unit, "{q:?}: {:?}", bonds_only[k]);
                tested += 1;
            }
        }
        assert_eq!(tested, 3 * 6 * 6);
    }

    #[test]
    fn face_energy_is_the_potential_of_the_face_forces() {
        // E = Σ w V over the face bonds; moving a free particle next to the face by h along each
        // axis changes E by −F·h (central difference) with F the face forces on it
        let (x, fam) = lattice(8, 3.015);
        let held: Vec<bool> = x.iter().map(|p| p[0] < 3.0).collect();
        let fb = FaceBonds::build(&held, &vec![false; x.len()], &x, &fam);
        let (p, body, scale) = ([steel_like()], vec![0u16; x.len()], vec![1.0; x.len()]);
        let k = x.iter().position(|q| *q == [3.5, 4.5, 4.5]).unwrap();
        // a strained state: every free particle stretched along x and sheared along z
        let base: Vec<Rec> = x
            .iter()
            .zip(&held)
            .map(|(q, &h)| {
                let (ux, uz) = if h { (0.0, 0.0) } else { (1e-3 * (q[0] - 3.0), 5e-4 * (q[0] - 3.0)) };
                Rec([q[0] + ux, q[1], q[2] + uz, 1.0])
            })
            .collect();
        let energy = |cur: &[Rec]| {
            let mut w = vec![0.0; x.len()];
            fb.add_energy_density(View { cur, scale: &scale, fam: &fam, params: &p, body: &body }, &mut w);
            w.iter().sum::<f64>()
        };
        let mut f = vec![[0.0; 3]; x.len()];
        fb.add_forces(View { cur: &base, scale: &scale, fam: &fam, params: &p, body: &body }, &mut f);
        let h = 1e-7;
        for axis in 0..3 {
            let (mut up, mut down) = (base.clone(), base.clone());
            up[k][axis] += h;
            down[k][axis] -= h;
            // the held ends' forces do no work: they stay put; the other free particles' bonds to
            // k are not face bonds
            let de = (energy(&up) - energy(&down)) / (2.0 * h);
            assert!((de + f[k][axis]).abs() < 1e-6 * f[k][0].abs(), "{axis}: {de} {:?}", f[k]);
        }
    }

    #[test]
    fn face_bonds_pair_up_and_pull_back_a_stretched_face() {
        let (x, fam) = lattice(8, 3.015);
        let held: Vec<bool> = x.iter().map(|p| p[0] < 3.0).collect();
        let fb = FaceBonds::build(&held, &vec![false; x.len()], &x, &fam);
        // every directed face bond has its reverse with the same factor
        let mut seen = std::collections::HashMap::new();
        for b in 0..fb.len() {
            let (i, j) = (fb.owner[b] as usize, fam.nbr[fb.slot[b] as usize] as usize);
            assert!(held[i] != held[j]);
            seen.insert((i, j), fb.extra[b]);
        }
        for (&(i, j), &e) in &seen {
            assert!((seen[&(j, i)] - e).abs() < 1e-12, "{i} {j}");
        }
        // pull the free particles along +x by a uniform strain: the extra forces on the free
        // particles point back (−x) and balance those on the held ones
        let p = steel_like();
        let cur: Vec<Rec> = x
            .iter()
            .zip(&held)
            .map(|(q, &h)| Rec([if h { q[0] } else { q[0] + 1e-3 * (q[0] - 3.0) }, q[1], q[2], 1.0]))
            .collect();
        let mut f = vec![[0.0; 3]; x.len()];
        let (one, zero) = (vec![1.0; x.len()], vec![0u16; x.len()]);
        fb.add_forces(View { cur: &cur, scale: &one, fam: &fam, params: &[p], body: &zero }, &mut f);
        let (mut free, mut fixed) = (0.0, 0.0);
        for (k, h) in held.iter().enumerate() {
            if *h {
                fixed += f[k][0];
            } else {
                free += f[k][0];
            }
        }
        assert!(free < 0.0 && fixed > 0.0 && ((free + fixed) / free).abs() < 1e-12, "{free} {fixed}");
    }
}
