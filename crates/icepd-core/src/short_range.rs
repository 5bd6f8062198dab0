//! Short-range repulsion between particles that no intact bond joins: particles of different bodies
//! and broken fragments of one body (physics.md §4, Silling & Askari 2005):
//! `f = min(0, k (|y_j − y_i| − d)) (y_j − y_i)/|y_j − y_i|`, `d = min(a |x_j − x_i|, 1.35 (r_i + r_j))`
//! (`a = 0.9` in physics.md §4, and always within a body; across bodies `a` may be 1, which puts bodies
//! placed touching in contact at rest),
//! `k = c_S/δ` with `c_S = factor · c` per body, and the series value `2 k_i k_j/(k_i + k_j)` across
//! bodies. Force density on i: `Σ_j f V_j`.
//!
//! Candidate pairs come from a cell grid of current positions (cell_pairs.rs), kept with a Verlet
//! skin checked cell by cell (cell_skin.rs). A list holds only pairs without an intact bond at its build;
//! bonds that break later add their pair to a side list at once (found by comparing the alive bits
//! with a snapshot), so intact ice carries no pairs at all. Each particle sums its contributions in ascending j over both lists,
//! so the result never depends on when the lists were built.

use crate::cell_pairs::CellPairs;
use crate::cell_skin::CellSkin;
use crate::neighbors::{Families, BLOCK, GROUP};
use crate::record::Rec;
use rayon::prelude::*;

/// One listed pair as the force pass reads it: the partner, the contact distance `d` and `k V_j`,
/// fixed by the reference configuration (so the same whenever the pair is listed).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pair {
    d: f64,
    kv: f64,
    j: u32,
}

/// A pair as the search finds it, once: both particles, the contact distance and the stiffness.
struct Half {
    i: u32,
    j: u32,
    d: f64,
    k: f64,
}

/// Work arrays of the list build, kept between builds so that rebuilding allocates nothing.
#[derive(Default)]
struct Scratch {
    search: CellPairs,
    /// Each particle's number of real bonds, and that with the number of intact ones.
    real: Vec<u32>,
    bonds: Vec<(u32, u32)>,
    halves: Vec<Vec<Half>>,
    fill: Vec<u32>,
}

impl Scratch {
    fn bytes(&self) -> usize {
        self.search.bytes()
            + self.real.capacity() * 4
            + self.bonds.capacity() * 8
            + self.halves.iter().map(|h| h.capacity()).sum::<usize>() * std::mem::size_of::<Half>()
            + self.fill.capacity() * 4
    }
}

pub struct ShortRange {
    /// `k = c_S/δ` per body.
    pub stiffness: Vec<f64>,
    /// Contact radius `r = Δx/2` per body.
    pub radius: Vec<f64>,
    /// `a` in `d = min(a |x_j − x_i|, 1.35 (r_i + r_j))` for pairs of different bodies.
    pub reference_factor: f64,
    /// The Verlet skin `w` (m).
    pub skin_width: f64,
    /// Squared horizon per body: pairs closer in the reference configuration are family members.
    pub horizon2: Vec<f64>,
    skin: CellSkin,
    start: Vec<u32>,
    pairs: Vec<Pair>,
    /// Alive bits at the build, to find bonds broken since.
    snapshot: Vec<u8>,
    /// Pairs whose bond broke since the build, ascending in (i, j), and their rows per particle.
    extra: Vec<(u32, Pair)>,
    extra_start: Vec<u32>,
    /// With several bodies: each particle's force density from the other bodies, last step.
    cross: Vec<[f64; 3]>,
    scratch: Scratch,
    pub rebuilds: u64,
    /// Wall-clock seconds spent rebuilding the pair lists.
    pub rebuild_seconds: f64,
}

impl ShortRange {
    pub fn new(
        stiffness: Vec<f64>,
        radius: Vec<f64>,
        horizon: &[f64],
        reference_factor: f64,
        skin_width: f64,
    ) -> ShortRange {
        ShortRange {
            horizon2: horizon.iter().map(|h| h * h).collect(),
            stiffness,
            radius,
            reference_factor,
            skin_width,
            skin: CellSkin::default(),
            start: Vec::new(),
            pairs: Vec::new(),
            snapshot: Vec::new(),
            extra: Vec::new(),
            extra_start: Vec::new(),
            cross: Vec::new(),
            scratch: Scratch::default(),
            rebuilds: 0,
            rebuild_seconds: 0.0,
        }
    }

    pub fn invalidate(&mut self) {
        self.skin.invalidate();
    }

    /// A particle's share of a pair's list reach, `1.35 r + w/2`: pairs closer than the sum of the
    /// two shares are listed.
    #[inline(always)]
    fn half_reach(&self, body: u16) -> f64 {
        1.35 * self.radius[body as usize] + 0.5 * self.skin_width
    }

    /// The pair (i, j) with its contact distance and `k V_j` (series stiffness across bodies).
    #[inline(always)]
    fn pair(&self, i: usize, j: usize, x0: &[[f64; 3]], vol: &[f64], body: &[u16]) -> Pair {
        let (d, k) = self.contact(i, j, x0, body);
        Pair { d, kv: k * vol[j], j: j as u32 }
    }

    /// The contact distance `d` and stiffness `k` of the pair (i, j), both symmetric in i and j.
    #[inline(always)]
    fn contact(&self, i: usize, j: usize, x0: &[[f64; 3]], body: &[u16]) -> (f64, f64) {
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
        ((cap * r0).min(1.35 * (self.radius[a] + self.radius[b])), k)
    }

    /// Build the pair lists: pair (i, j) is listed when `|y_j − y_i| < b_i + b_j + w` (`b = 1.35 r`,
    /// `w` the skin) and no intact bond joins it. Each pair is found once (cell_pairs.rs), then
    /// written into both rows.
    fn rebuild(&mut self, cur: &[Rec], x0: &[[f64; 3]], vol: &[f64], body: &[u16], fam: &Families) {
        let n = cur.len();
        let w = self.skin_width;
        let bmax = 1.35 * self.radius.iter().cloned().fold(0.0, f64::max);
        let mut sc = std::mem::take(&mut self.scratch);
        // each particle's number of real bonds (fixed, found once) and of intact ones: with all
        // intact any family partner of its is bonded, with none any family partner is free
        if sc.real.len() != n {
            (0..n).into_par_iter().with_min_len(BLOCK).map(|i| fam.real_len(i) as u32).collect_into_vec(&mut sc.real);
        }
        let real = &sc.real;
        (0..n)
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|i| (real[i], fam.alive[fam.groups(i)].iter().map(|m| m.count_ones()).sum::<u32>()))
            .collect_into_vec(&mut sc.bonds);
        let this = &*self;
        let bonds = &sc.bonds;
        // no intact bond joins the pair: other bodies, beyond the horizon in the reference
        // configuration (the family test, neighbors.rs), or a broken bond
        let unbonded = |i: usize, j: usize| -> bool {
            if body[i] != body[j] {
                return true;
            }
            let (p, q) = (x0[i], x0[j]);
            let r2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
            let h2 = this.horizon2[body[i] as usize];
            if r2 > h2 * (1.0 + 1e-9) {
                return true;
            }
            if r2 < h2 * (1.0 - 1e-9) {
                let ((ri, ai), (rj, aj)) = (bonds[i], bonds[j]);
                if ai == ri || aj == rj {
                    return false;
                }
                if ai == 0 || aj == 0 {
                    return true;
                }
            }
            fam.slot_among(i, bonds[i].0 as usize, j).is_none_or(|k| !fam.is_alive(k))
        };
        let reach = |i: usize| this.half_reach(body[i]);
        let keep = |i: usize, j: usize| {
            unbonded(i, j).then(|| {
                let (d, k) = this.contact(i, j, x0, body);
                Half { i: i as u32, j: j as u32, d, k }
            })
        };
        sc.search.find(cur, reach, bmax + 0.5 * w, keep, &mut sc.halves);
        // both rows of every pair, then each row ascending in j
        self.start.clear();
        self.start.resize(n + 1, 0);
        for e in sc.halves.iter().flatten() {
            self.start[e.i as usize + 1] += 1;
            self.start[e.j as usize + 1] += 1;
        }
        for i in 0..n {
            self.start[i + 1] += self.start[i];
        }
        self.pairs.clear();
        self.pairs.resize(self.start[n] as usize, Pair { d: 0.0, kv: 0.0, j: 0 });
        sc.fill.clone_from(&self.start);
        for e in sc.halves.iter().flatten() {
            let (i, j) = (e.i as usize, e.j as usize);
            self.pairs[sc.fill[i] as usize] = Pair { d: e.d, kv: e.k * vol[j], j: e.j };
            sc.fill[i] += 1;
            self.pairs[sc.fill[j] as usize] = Pair { d: e.d, kv: e.k * vol[i], j: e.i };
            sc.fill[j] += 1;
        }
        let mut rows = Vec::with_capacity(n);
        let mut rest = self.pairs.as_mut_slice();
        for i in 0..n {
            let (row, tail) = rest.split_at_mut((self.start[i + 1] - self.start[i]) as usize);
            rows.push(row);
            rest = tail;
        }
        rows.into_par_iter().with_min_len(BLOCK).for_each(|row| row.sort_unstable_by_key(|p| p.j));
        self.scratch = sc;
        self.snapshot.clear();
        self.snapshot.extend_from_slice(&fam.alive);
        self.extra.clear();
        self.extra_start.clear();
        self.skin.reset(cur, 2.0 * (bmax + 0.5 * w), w);
        self.rebuilds += 1;
    }

    /// Add the pairs of bonds broken since the last look to the side list.
    /// Only pairs within the list's reach at the build can come into contact before the next one
    /// (the skin argument), so bonds broken between particles farther apart then are left out.
    fn collect_broken(&mut self, x0: &[[f64; 3]], vol: &[f64], body: &[u16], fam: &Families) {
        let n = self.start.len() - 1;
        let (snap, this) = (&self.snapshot, &*self);
        let at_build = self.skin.reference();
        let reach = |i: usize, j: usize| {
            let (p, o) = (at_build[i], at_build[j]);
            let r = this.half_reach(body[i]) + this.half_reach(body[j]);
            (o[0] - p[0]).powi(2) + (o[1] - p[1]).powi(2) + (o[2] - p[2]).powi(2) < r * r
        };
        // a block's groups are contiguous: one comparison finds the blocks where something broke
        let groups_of = |blk: usize| fam.groups(blk * BLOCK).start..fam.groups(((blk + 1) * BLOCK).min(n) - 1).end;
        let changed: Vec<usize> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .filter(|&blk| snap[groups_of(blk)] != fam.alive[groups_of(blk)])
            .collect();
        if changed.is_empty() {
            return;
        }
        let found: Vec<(u32, Pair)> = changed
            .par_iter()
            .flat_map_iter(|&blk| {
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
                                    if reach(i, j) {
                                        v.push((i as u32, this.pair(i, j, x0, vol, body)));
                                    }
                                }
                            }
                        }
                    }
                }
                v
            })
            .collect();
        for &blk in &changed {
            self.snapshot[groups_of(blk)].copy_from_slice(&fam.alive[groups_of(blk)]);
        }
        if found.is_empty() {
            return;
        }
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
        if !self.skin.fits(cur, self.skin_width) {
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

    /// The partners listed for particle i, ascending (both lists merged).
    pub fn partners(&self, i: usize) -> Vec<u32> {
        let mut v: Vec<u32> =
            self.pairs[self.start[i] as usize..self.start[i + 1] as usize].iter().map(|p| p.j).collect();
        if !self.extra_start.is_empty() {
            let e = &self.extra[self.extra_start[i] as usize..self.extra_start[i + 1] as usize];
            v.extend(e.iter().map(|p| p.1.j));
        }
        v.sort_unstable();
        v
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
            + self.scratch.bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::ShortRange;

    /// The reference factor caps the contact distance of pairs across bodies only; fragments of one
    /// body keep physics.md §4's 0.9 (a bond broken in compression is not pushed apart at once).
    #[test]
    fn reference_factor_applies_across_bodies_only() {
        let sr = ShortRange::new(vec![2.0, 2.0], vec![0.5e-3, 0.5e-3], &[3e-3, 3e-3], 1.0, 0.1e-3);
        let x0 = [[0.0; 3], [1.0e-3, 0.0, 0.0]];
        let vol = [1e-9, 1e-9];
        let same = sr.pair(0, 1, &x0, &vol, &[0, 0]);
        let across = sr.pair(0, 1, &x0, &vol, &[0, 1]);
        assert!((same.d - 0.9e-3).abs() < 1e-15, "{}", same.d);
        assert!((across.d - 1.0e-3).abs() < 1e-15, "{}", across.d);
        assert_eq!(across.kv, 2.0 * 1e-9); // series value of equal stiffnesses
    }
}
