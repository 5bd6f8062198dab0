//! Short-range repulsion between particles that no intact bond joins: particles of different bodies
//! and broken fragments of one body (physics.md §4, Silling & Askari 2005):
//! `f = min(0, k (|y_j − y_i| − d)) (y_j − y_i)/|y_j − y_i|`, `d = min(0.9 |x_j − x_i|, 1.35 (r_i + r_j))`,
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

pub struct ShortRange {
    /// `k = c_S/δ` per body.
    pub stiffness: Vec<f64>,
    /// Contact radius `r = Δx/2` per body.
    pub radius: Vec<f64>,
    pub width: f64,
    skin: Skin,
    start: Vec<u32>,
    nbr: Vec<u32>,
    /// Alive bits at the build, to find bonds broken since.
    snapshot: Vec<u8>,
    /// Pairs (i, j) whose bond broke since the build, ascending, and their rows per particle.
    extra: Vec<(u32, u32)>,
    extra_start: Vec<u32>,
    pub rebuilds: u64,
    /// Wall-clock seconds spent rebuilding the pair lists.
    pub rebuild_seconds: f64,
}

impl ShortRange {
    pub fn new(stiffness: Vec<f64>, radius: Vec<f64>, width: f64) -> ShortRange {
        ShortRange {
            stiffness,
            radius,
            width,
            skin: Skin::new(),
            start: Vec::new(),
            nbr: Vec::new(),
            snapshot: Vec::new(),
            extra: Vec::new(),
            extra_start: Vec::new(),
            rebuilds: 0,
            rebuild_seconds: 0.0,
        }
    }

    pub fn invalidate(&mut self) {
        self.skin.invalidate();
    }

    #[inline(always)]
    fn pair_stiffness(&self, a: usize, b: usize) -> f64 {
        if a == b {
            self.stiffness[a]
        } else {
            let (x, y) = (self.stiffness[a], self.stiffness[b]);
            2.0 * x * y / (x + y)
        }
    }

    fn rebuild(&mut self, cur: &[Rec], body: &[u16], fam: &Families) {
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
        let vol: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(h)).product();
        h = h.max((vol / (8.0 * n as f64)).cbrt());
        let dims: [usize; 3] = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).floor() as usize + 1);
        let cell_of = |c: &Rec| -> [usize; 3] { [0, 1, 2].map(|k| (((c[k] - lo[k]) / h) as usize).min(dims[k] - 1)) };
        let index = |q: [usize; 3]| (q[0] * dims[1] + q[1]) * dims[2] + q[2];
        let mut cell_start = vec![0u32; dims[0] * dims[1] * dims[2] + 1];
        let cells: Vec<usize> = cur.par_iter().map(|c| index(cell_of(c))).collect();
        for &c in &cells {
            cell_start[c + 1] += 1;
        }
        for c in 0..cell_start.len() - 1 {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut sorted = vec![0u32; n];
        for (i, &c) in cells.iter().enumerate() {
            sorted[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        let lists: Vec<Vec<u32>> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|blk| {
                let mut out = Vec::new();
                let mut row: Vec<u32> = Vec::new();
                for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                    let (yi, bi) = (&cur[i], body[i] as usize);
                    let q = cell_of(yi);
                    row.clear();
                    for a in q[0].saturating_sub(1)..(q[0] + 2).min(dims[0]) {
                        for b in q[1].saturating_sub(1)..(q[1] + 2).min(dims[1]) {
                            for d in q[2].saturating_sub(1)..(q[2] + 2).min(dims[2]) {
                                let c = index([a, b, d]);
                                for &j in &sorted[cell_start[c] as usize..cell_start[c + 1] as usize] {
                                    let ju = j as usize;
                                    if ju == i {
                                        continue;
                                    }
                                    let reach = 1.35 * (self.radius[bi] + self.radius[body[ju] as usize]) + self.width;
                                    let yj = &cur[ju];
                                    let r2 = (yj[0] - yi[0]).powi(2) + (yj[1] - yi[1]).powi(2) + (yj[2] - yi[2]).powi(2);
                                    if r2 <= reach * reach {
                                        row.push(j);
                                    }
                                }
                            }
                        }
                    }
                    row.sort_unstable();
                    // drop the pairs an intact bond joins: merge with i's (sorted) family row
                    let g = fam.groups(i);
                    let (fam_nbr, mut k) = (&fam.nbr[g.start * GROUP..g.end * GROUP], 0);
                    let real = fam_nbr.len() - fam_nbr.iter().rev().take(GROUP).take_while(|&&x| x as usize == i).count();
                    out.push(0);
                    let at = out.len() - 1;
                    for &j in &row {
                        while k < real && fam_nbr[k] < j {
                            k += 1;
                        }
                        if k < real && fam_nbr[k] == j && fam.is_alive(g.start * GROUP + k) {
                            continue;
                        }
                        out.push(j);
                    }
                    out[at] = (out.len() - at - 1) as u32;
                }
                out
            })
            .collect();
        self.start.clear();
        self.nbr.clear();
        self.start.push(0);
        for out in &lists {
            let mut k = 0;
            while k < out.len() {
                let c = out[k] as usize;
                self.nbr.extend_from_slice(&out[k + 1..k + 1 + c]);
                self.start.push(self.nbr.len() as u32);
                k += 1 + c;
            }
        }
        self.snapshot.clear();
        self.snapshot.extend_from_slice(&fam.alive);
        self.extra.clear();
        self.extra_start.clear();
        self.skin.reset(cur);
        self.rebuilds += 1;
    }

    /// Add the pairs of bonds broken since the last look to the side list.
    fn collect_broken(&mut self, fam: &Families) {
        let n = self.start.len() - 1;
        let snap = &self.snapshot;
        let found: Vec<(u32, u32)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .flat_map_iter(|blk| {
                let mut v = Vec::new();
                for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                    for g in fam.groups(i) {
                        let gone = snap[g] & !fam.alive[g];
                        if gone != 0 {
                            for lane in 0..GROUP {
                                if gone >> lane & 1 == 1 {
                                    v.push((i as u32, fam.nbr[g * GROUP + lane]));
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
        self.extra.extend(found);
        self.extra.sort_unstable();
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
    pub fn apply(&mut self, cur: &[Rec], x0: &[[f64; 3]], vol: &[f64], body: &[u16], fam: &Families, force: &mut [[f64; 3]]) {
        self.skin.measure(cur);
        if self.skin.stale() || self.skin.relative_displacement > self.width {
            let t0 = std::time::Instant::now();
            self.rebuild(cur, body, fam);
            self.rebuild_seconds += t0.elapsed().as_secs_f64();
        } else {
            self.collect_broken(fam);
        }
        let this = &*self;
        force.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, f)| {
            let row = &this.nbr[this.start[i] as usize..this.start[i + 1] as usize];
            let extra: &[(u32, u32)] = if this.extra_start.is_empty() {
                &[]
            } else {
                &this.extra[this.extra_start[i] as usize..this.extra_start[i + 1] as usize]
            };
            if row.is_empty() && extra.is_empty() {
                return;
            }
            let (yi, bi, xi) = (&cur[i], body[i] as usize, x0[i]);
            let mut acc = [0.0; 3];
            let mut add = |j: usize| {
                let bj = body[j] as usize;
                let yj = &cur[j];
                let d = [yj[0] - yi[0], yj[1] - yi[1], yj[2] - yi[2]];
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                let xj = x0[j];
                let r02 = (xj[0] - xi[0]).powi(2) + (xj[1] - xi[1]).powi(2) + (xj[2] - xi[2]).powi(2);
                let cap = 1.35 * (this.radius[bi] + this.radius[bj]);
                let dc2 = (0.81 * r02).min(cap * cap);
                if r2 >= dc2 || r2 == 0.0 {
                    return;
                }
                let r = r2.sqrt();
                let s = this.pair_stiffness(bi, bj) * (r - dc2.sqrt()) / r * vol[j];
                for c in 0..3 {
                    acc[c] += s * d[c];
                }
            };
            // both lists ascending in j and disjoint: merge them so the order is canonical
            let (mut a, mut b) = (0, 0);
            while a < row.len() || b < extra.len() {
                if b == extra.len() || (a < row.len() && row[a] < extra[b].1) {
                    add(row[a] as usize);
                    a += 1;
                } else {
                    add(extra[b].1 as usize);
                    b += 1;
                }
            }
            for c in 0..3 {
                f[c] += acc[c];
            }
        });
    }

    pub fn pairs(&self) -> usize {
        self.nbr.len() + self.extra.len()
    }

    pub fn bytes(&self) -> usize {
        self.skin.bytes()
            + self.start.capacity() * 4
            + self.nbr.capacity() * 4
            + self.snapshot.capacity()
            + self.extra.capacity() * 8
            + self.extra_start.capacity() * 4
    }
}
