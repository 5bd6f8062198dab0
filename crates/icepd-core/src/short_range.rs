//! Short-range repulsion between particles that no intact bond joins: particles of different bodies
//! and broken fragments of one body (physics.md §4, Silling & Askari 2005):
//! `f = min(0, k (|y_j − y_i| − d)) (y_j − y_i)/|y_j − y_i|`, `d = min(a |x_j − x_i|, 1.35 (r_i + r_j))`
//! (`a = 0.9` in physics.md §4, and always within a body; across bodies `a` may be 1, which puts bodies
//! placed touching in contact at rest),
//! `k = c_S/δ` with `c_S = factor · c` per body, and the series value `2 k_i k_j/(k_i + k_j)` across
//! bodies. Force density on i: `Σ_j f V_j`.
//!
//! Candidate pairs come from a cell grid of current positions, kept with a Verlet skin (skin.rs).
//! A list holds only pairs without an intact bond at its build; bonds that break later add their
//! pair to a side list at once (found by comparing the alive bits with a snapshot), so intact ice
//! carries no pairs at all. Each particle sums its contributions in ascending j over both lists,
//! so the result never depends on when the lists were built.

use crate::neighbors::{Families, BLOCK, GROUP};
use crate::record::Rec;
use crate::skin::Skin;
use rayon::prelude::*;

/// One listed pair as the force pass reads it: the partner, the contact distance `d` and `k V_j`,
/// fixed by the reference configuration (so the same whenever the pair is listed).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pair {
    d: f64,
    kv: f64,
    j: u32,
}

pub struct ShortRange {
    /// `k = c_S/δ` per body.
    pub stiffness: Vec<f64>,
    /// Contact radius `r = Δx/2` per body.
    pub radius: Vec<f64>,
    /// `a` in `d = min(a |x_j − x_i|, 1.35 (r_i + r_j))` for pairs of different bodies.
    pub reference_factor: f64,
    pub width: f64,
    skin: Skin,
    start: Vec<u32>,
    pairs: Vec<Pair>,
    /// Alive bits at the build, to find bonds broken since.
    snapshot: Vec<u8>,
    /// Pairs whose bond broke since the build, ascending in (i, j), and their rows per particle.
    extra: Vec<(u32, Pair)>,
    extra_start: Vec<u32>,
    /// With several bodies: each particle's force density from the other bodies, last step.
    cross: Vec<[f64; 3]>,
    pub rebuilds: u64,
    /// Wall-clock seconds spent rebuilding the pair lists.
    pub rebuild_seconds: f64,
}

impl ShortRange {
    pub fn new(stiffness: Vec<f64>, radius: Vec<f64>, reference_factor: f64, width: f64) -> ShortRange {
        ShortRange {
            stiffness,
            radius,
            reference_factor,
            width,
            skin: Skin::new(),
            start: Vec::new(),
            pairs: Vec::new(),
            snapshot: Vec::new(),
            extra: Vec::new(),
            extra_start: Vec::new(),
            cross: Vec::new(),
            rebuilds: 0,
            rebuild_seconds: 0.0,
        }
    }

    pub fn invalidate(&mut self) {
        self.skin.invalidate();
    }

    /// The pair (i, j) with its contact distance and `k V_j` (series stiffness across bodies).
    #[inline(always)]
    fn pair(&self, i: usize, j: usize, x0: &[[f64; 3]], vol: &[f64], body: &[u16]) -> Pair {
        let (a, b) = (body[i] as usize, body[j] as usize);
        let k = if a == b {
            self.stiffness[a]
        } else {
            let (x, y) = (self.stiffness[a], self.stiffness[b]);
            2.0 * x * y / (x + y)
        };
        let (xi, xj) = (x0[i], x0[j]);
        let r0 = ((xj[0] - xi[0]).powi(2) + (xj[1] - xi[1]).powi(2) + (xj[2] - xi[2]).powi(2)).sqrt();
        // across bodies the reference cap is `a` (1 for bodies placed touching); fragments keep 0.9
        let cap = if a == b { 0.9 } else { self.reference_factor };
        let d = (cap * r0).min(1.35 * (self.radius[a] + self.radius[b]));
        Pair { d, kv: k * vol[j], j: j as u32 }
    }

    fn rebuild(&mut self, cur: &[Rec], x0: &[[f64; 3]], vol: &[f64], body: &[u16], fam: &Families) {
        let n = cur.len();
        let rmax = self.radius.iter().cloned().fold(0.0, f64::max);
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for c in cur {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        // cells at least the largest contact distance plus the skin, coarser if fragments spread far
        let mut h = 2.7 * rmax + self.width;
        let vol_box: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(h)).product();
        h = h.max((vol_box / (8.0 * n as f64)).cbrt());
        let dims: [usize; 3] = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).floor() as usize + 1);
        let cell_of = |c: &Rec| -> [usize; 3] { [0, 1, 2].map(|k| (((c[k] - lo[k]) / h) as usize).min(dims[k] - 1)) };
        let index = |q: [usize; 3]| (q[0] * dims[1] + q[1]) * dims[2] + q[2];
        let mut cell_start = vec![0u32; dims[0] * dims[1] * dims[2] + 1];
        let cells: Vec<u32> = cur.par_iter().map(|c| index(cell_of(c)) as u32).collect();
        for &c in &cells {
            cell_start[c as usize + 1] += 1;
        }
        for c in 0..cell_start.len() - 1 {
            cell_start[c + 1] += cell_start[c];
        }
        // particles in cell order, positions and `1.35 r` side by side so the search streams
        let mut fill = cell_start.clone();
        let mut sorted = vec![(0u32, [0.0f64; 4]); n];
        for (i, &c) in cells.iter().enumerate() {
            let p = &cur[i];
            sorted[fill[c as usize] as usize] = (i as u32, [p[0], p[1], p[2], 1.35 * self.radius[body[i] as usize]]);
            fill[c as usize] += 1;
        }
        drop(fill);
        let w = self.width;
        let this = &*self;
        let lists: Vec<(Vec<u32>, Vec<Pair>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|blk| {
                let (mut counts, mut out) = (Vec::with_capacity(BLOCK), Vec::new());
                let mut row: Vec<u32> = Vec::new();
                for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                    let yi = &cur[i];
                    let ri = 1.35 * this.radius[body[i] as usize] + w;
                    let q = cell_of(yi);
                    row.clear();
                    for a in q[0].saturating_sub(1)..(q[0] + 2).min(dims[0]) {
                        for b in q[1].saturating_sub(1)..(q[1] + 2).min(dims[1]) {
                            // cells along z are adjacent in the sorted order: one run per (a, b)
                            let c0 = index([a, b, q[2].saturating_sub(1)]);
                            let c1 = index([a, b, (q[2] + 1).min(dims[2] - 1)]);
                            for &(j, p) in &sorted[cell_start[c0] as usize..cell_start[c1 + 1] as usize] {
                                let reach = ri + p[3];
                                let r2 = (p[0] - yi[0]).powi(2) + (p[1] - yi[1]).powi(2) + (p[2] - yi[2]).powi(2);
                                if r2 <= reach * reach && j as usize != i {
                                    row.push(j);
                                }
                            }
                        }
                    }
                    row.sort_unstable();
                    // drop the pairs an intact bond joins: merge with i's (sorted) family row
                    let g = fam.groups(i);
                    let (fam_nbr, mut k) = (&fam.nbr[g.start * GROUP..g.end * GROUP], 0);
                    let real =
                        fam_nbr.len() - fam_nbr.iter().rev().take(GROUP).take_while(|&&x| x as usize == i).count();
                    let before = out.len();
                    for &j in &row {
                        while k < real && fam_nbr[k] < j {
                            k += 1;
                        }
                        if k < real && fam_nbr[k] == j && fam.is_alive(g.start * GROUP + k) {
                            continue;
                        }
                        out.push(this.pair(i, j as usize, x0, vol, body));
                    }
                    counts.push((out.len() - before) as u32);
                }
                (counts, out)
            })
            .collect();
        self.start.clear();
        self.pairs.clear();
        self.start.push(0);
        let mut total = 0u32;
        for (counts, out) in &lists {
            for &c in counts {
                total += c;
                self.start.push(total);
            }
            self.pairs.extend_from_slice(out);
        }
        self.snapshot.clear();
        self.snapshot.extend_from_slice(&fam.alive);
        self.extra.clear();
        self.extra_start.clear();
        self.skin.reset(cur);
        self.rebuilds += 1;
    }

    /// Add the pairs of bonds broken since the last look to the side list.
    fn collect_broken(&mut self, x0: &[[f64; 3]], vol: &[f64], body: &[u16], fam: &Families) {
        let n = self.start.len() - 1;
        let (snap, this) = (&self.snapshot, &*self);
        let found: Vec<(u32, Pair)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .flat_map_iter(|blk| {
                let mut v = Vec::new();
                for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                    let gs = fam.groups(i);
                    if snap[gs.clone()] == fam.alive[gs.clone()] {
                        continue;
                    }
                    for g in gs {
                        let gone = snap[g] & !fam.alive[g];
                        if gone != 0 {
                            for lane in 0..GROUP {
                                if gone >> lane & 1 == 1 {
                                    let j = fam.nbr[g * GROUP + lane] as usize;
                                    v.push((i as u32, this.pair(i, j, x0, vol, body)));
                                }
                            }
                        }
                    }
                }
                v
            })
            .collect();
        if found.is_empty() {
            return;
        }
        self.snapshot.copy_from_slice(&fam.alive);
        // `found` comes ascending in (i, j) (blocks, groups and lanes in order): merge, don't sort
        let old = std::mem::take(&mut self.extra);
        self.extra.reserve(old.len() + found.len());
        let (mut a, mut b) = (old.into_iter().peekable(), found.into_iter().peekable());
        loop {
            let take_old = match (a.peek(), b.peek()) {
                (Some(x), Some(y)) => (x.0, x.1.j) < (y.0, y.1.j),
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            self.extra.push(if take_old { a.next().unwrap() } else { b.next().unwrap() });
        }
        self.extra_start.clear();
        self.extra_start.resize(n + 1, 0);
        for &(i, _) in &self.extra {
            self.extra_start[i as usize + 1] += 1;
        }
        for i in 0..n {
            self.extra_start[i + 1] += self.extra_start[i];
        }
    }

    /// Add the repulsion force densities to `force`.
    pub fn apply(
        &mut self,
        cur: &[Rec],
        x0: &[[f64; 3]],
        vol: &[f64],
        body: &[u16],
        fam: &Families,
        force: &mut [[f64; 3]],
    ) {
        self.skin.measure(cur);
        if self.skin.stale() || self.skin.relative_bound() > self.width {
            let t0 = std::time::Instant::now();
            self.rebuild(cur, x0, vol, body, fam);
            self.rebuild_seconds += t0.elapsed().as_secs_f64();
        } else {
            self.collect_broken(x0, vol, body, fam);
        }
        if self.stiffness.len() > 1 {
            // several bodies: keep each particle's force density from the other bodies too
            let mut cross = std::mem::take(&mut self.cross);
            let this = &*self;
            force
                .par_iter_mut()
                .enumerate()
                .with_min_len(BLOCK)
                .map(|(i, f)| {
                    let (all, other) = this.sum::<true>(i, cur, body);
                    for c in 0..3 {
                        f[c] += all[c];
                    }
                    other
                })
                .collect_into_vec(&mut cross);
            self.cross = cross;
        } else {
            let this = &*self;
            force.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, f)| {
                let (all, _) = this.sum::<false>(i, cur, body);
                for c in 0..3 {
                    f[c] += all[c];
                }
            });
        }
    }

    /// Particle i's repulsion force density, and (with `CROSS`) the part from other bodies.
    #[inline(always)]
    fn sum<const CROSS: bool>(&self, i: usize, cur: &[Rec], body: &[u16]) -> ([f64; 3], [f64; 3]) {
        let row = &self.pairs[self.start[i] as usize..self.start[i + 1] as usize];
        let extra: &[(u32, Pair)] = if self.extra_start.is_empty() {
            &[]
        } else {
            &self.extra[self.extra_start[i] as usize..self.extra_start[i + 1] as usize]
        };
        let (mut acc, mut other) = ([0.0; 3], [0.0; 3]);
        if row.is_empty() && extra.is_empty() {
            return (acc, other);
        }
        let yi = &cur[i];
        let mut add = |p: &Pair| {
            let yj = &cur[p.j as usize];
            let d = [yj[0] - yi[0], yj[1] - yi[1], yj[2] - yi[2]];
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if r2 >= p.d * p.d || r2 == 0.0 {
                return;
            }
            let r = r2.sqrt();
            let s = p.kv * (r - p.d) / r;
            for c in 0..3 {
                acc[c] += s * d[c];
            }
            if CROSS && body[p.j as usize] != body[i] {
                for c in 0..3 {
                    other[c] += s * d[c];
                }
            }
        };
        if extra.is_empty() {
            row.iter().for_each(&mut add);
        } else {
            // both lists ascending in j and disjoint: merge them so the order is canonical
            let (mut a, mut b) = (0, 0);
            while a < row.len() || b < extra.len() {
                if b == extra.len() || (a < row.len() && row[a].j < extra[b].1.j) {
                    add(&row[a]);
                    a += 1;
                } else {
                    add(&extra[b].1);
                    b += 1;
                }
            }
        }
        (acc, other)
    }

    /// Each particle's force density (N/m³) from the other bodies, last step (empty with one body or
    /// before the first step).
    pub fn cross_force(&self) -> &[[f64; 3]] {
        &self.cross
    }

    /// The force (N) each body feels from the others through short-range forces, last step; summed
    /// per body in particle order (bodies are contiguous), so thread-independent.
    pub fn body_forces(&self, vol: &[f64], ranges: &[std::ops::Range<usize>]) -> Vec<[f64; 3]> {
        ranges
            .iter()
            .map(|r| {
                let mut f = [0.0; 3];
                if self.cross.len() == vol.len() {
                    for i in r.clone() {
                        for c in 0..3 {
                            f[c] += self.cross[i][c] * vol[i];
                        }
                    }
                }
                f
            })
            .collect()
    }

    pub fn pairs(&self) -> usize {
        self.pairs.len() + self.extra.len()
    }

    pub fn bytes(&self) -> usize {
        self.skin.bytes()
            + self.start.capacity() * 4
            + self.pairs.capacity() * std::mem::size_of::<Pair>()
            + self.snapshot.capacity()
            + self.extra.capacity() * std::mem::size_of::<(u32, Pair)>()
            + self.extra_start.capacity() * 4
            + self.cross.capacity() * 24
    }
}

#[cfg(test)]
mod tests {
    use super::ShortRange;

    /// The reference factor caps the contact distance of pairs across bodies only; fragments of one
    /// body keep physics.md §4's 0.9 (a bond broken in compression is not pushed apart at once).
    #[test]
    fn reference_factor_applies_across_bodies_only() {
        let sr = ShortRange::new(vec![2.0, 2.0], vec![0.5e-3, 0.5e-3], 1.0, 0.1e-3);
        let x0 = [[0.0; 3], [1.0e-3, 0.0, 0.0]];
        let vol = [1e-9, 1e-9];
        let same = sr.pair(0, 1, &x0, &vol, &[0, 0]);
        let across = sr.pair(0, 1, &x0, &vol, &[0, 1]);
        assert!((same.d - 0.9e-3).abs() < 1e-15, "{}", same.d);
        assert!((across.d - 1.0e-3).abs() < 1e-15, "{}", across.d);
        assert_eq!(across.kv, 2.0 * 1e-9); // series value of equal stiffnesses
    }
}
