//! Short-range repulsion between particles that no intact bond joins: particles of different bodies
//! and broken fragments of one body (physics.md §4, Silling & Askari 2005):
//! `f = min(0, k (|y_j − y_i| − d)) (y_j − y_i)/|y_j − y_i|`, `d = min(0.9 |x_j − x_i|, 1.35 (r_i + r_j))`,
//! `k = c_S/δ` with `c_S = factor · c` per body, and the series value `2 k_i k_j/(k_i + k_j)` across
//! bodies. Force density on i: `Σ_j f V_j`.
//!
//! Candidate pairs come from a cell grid of current positions, kept with a Verlet skin (skin.rs);
//! family pairs carry their bond slot so an intact bond excludes the pair at no search cost.

use crate::neighbors::{Families, BLOCK, GROUP};
use crate::record::Rec;
use crate::skin::Skin;
use rayon::prelude::*;

const NO_BOND: u16 = u16::MAX;

pub struct ShortRange {
    /// `k = c_S/δ` per body.
    pub stiffness: Vec<f64>,
    /// Contact radius `r = Δx/2` per body.
    pub radius: Vec<f64>,
    /// Horizon per body (pairs within it at reference are family pairs).
    pub horizon: Vec<f64>,
    pub width: f64,
    skin: Skin,
    start: Vec<u32>,
    nbr: Vec<u32>,
    /// Slot of the pair's bond relative to the row's first slot, or NO_BOND.
    rel: Vec<u16>,
    pub rebuilds: u64,
}

fn cell_key(c: [u64; 3]) -> u64 {
    (c[0] << 42) | (c[1] << 21) | c[2]
}

impl ShortRange {
    pub fn new(stiffness: Vec<f64>, radius: Vec<f64>, horizon: Vec<f64>, width: f64) -> ShortRange {
        ShortRange { stiffness, radius, horizon, width, skin: Skin::new(), start: Vec::new(), nbr: Vec::new(), rel: Vec::new(), rebuilds: 0 }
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

    fn rebuild(&mut self, cur: &[Rec], x0: &[[f64; 3]], body: &[u16], fam: &Families) {
        let n = cur.len();
        let rmax = self.radius.iter().cloned().fold(0.0, f64::max);
        let h = 2.7 * rmax + self.width; // the largest contact distance 1.35 (r_i + r_j) plus the skin
        let mut lo = [f64::INFINITY; 3];
        for c in cur {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
            }
        }
        let cell = |c: &Rec| -> [u64; 3] {
            let mut q = [0u64; 3];
            for k in 0..3 {
                q[k] = (((c[k] - lo[k]) / h).floor().max(0.0) as u64 + 1).min((1 << 21) - 2);
            }
            q
        };
        let mut keyed: Vec<(u64, u32)> = (0..n).into_par_iter().map(|i| (cell_key(cell(&cur[i])), i as u32)).collect();
        keyed.par_sort_unstable();
        let keys: Vec<u64> = keyed.iter().map(|e| e.0).collect();
        let lists: Vec<(Vec<u32>, Vec<u16>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|blk| {
                let (mut nb, mut rl) = (Vec::new(), Vec::new());
                let mut row: Vec<(u32, u16)> = Vec::new();
                for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                    let (yi, bi) = (&cur[i], body[i] as usize);
                    let q = cell(yi);
                    row.clear();
                    for a in [q[0] - 1, q[0], q[0] + 1] {
                        for b in [q[1] - 1, q[1], q[1] + 1] {
                            let k0 = keys.partition_point(|&k| k < cell_key([a, b, q[2] - 1]));
                            let k1 = keys.partition_point(|&k| k <= cell_key([a, b, q[2] + 1]));
                            for &(_, j) in &keyed[k0..k1] {
                                let j = j as usize;
                                if j == i {
                                    continue;
                                }
                                let bj = body[j] as usize;
                                let reach = 1.35 * (self.radius[bi] + self.radius[bj]) + self.width;
                                let yj = &cur[j];
                                let r2 = (yj[0] - yi[0]).powi(2) + (yj[1] - yi[1]).powi(2) + (yj[2] - yi[2]).powi(2);
                                if r2 > reach * reach {
                                    continue;
                                }
                                let mut rel = NO_BOND;
                                if bi == bj {
                                    let (p, q0) = (x0[i], x0[j]);
                                    let xi2 = (p[0] - q0[0]).powi(2) + (p[1] - q0[1]).powi(2) + (p[2] - q0[2]).powi(2);
                                    if xi2 <= self.horizon[bi] * self.horizon[bi] {
                                        if let Some(s) = fam.slot_of(i, j) {
                                            rel = u16::try_from(s - fam.groups(i).start * GROUP).unwrap_or(NO_BOND);
                                        }
                                    }
                                }
                                row.push((j as u32, rel));
                            }
                        }
                    }
                    row.sort_unstable(); // fixed summation order
                    nb.push(row.len() as u32);
                    for &(j, r) in &row {
                        nb.push(j);
                        rl.push(r);
                    }
                }
                (nb, rl)
            })
            .collect();
        // flatten: each block's vector holds (count, j...) runs
        self.start.clear();
        self.nbr.clear();
        self.rel.clear();
        self.start.push(0);
        for (nb, rl) in &lists {
            let mut k = 0;
            let mut r = 0;
            while k < nb.len() {
                let c = nb[k] as usize;
                self.nbr.extend_from_slice(&nb[k + 1..k + 1 + c]);
                self.rel.extend_from_slice(&rl[r..r + c]);
                self.start.push(self.nbr.len() as u32);
                k += 1 + c;
                r += c;
            }
        }
        self.skin.reset(cur);
        self.rebuilds += 1;
    }

    /// Add the repulsion force densities to `force`.
    pub fn apply(&mut self, cur: &[Rec], x0: &[[f64; 3]], vol: &[f64], body: &[u16], fam: &Families, force: &mut [[f64; 3]]) {
        self.skin.measure(cur);
        if self.skin.stale() || 2.0 * self.skin.max_displacement > self.width {
            self.rebuild(cur, x0, body, fam);
        }
        let this = &*self;
        force.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, f)| {
            let (a, b) = (this.start[i] as usize, this.start[i + 1] as usize);
            if a == b {
                return;
            }
            let base = fam.groups(i).start * GROUP;
            let (yi, bi, xi) = (&cur[i], body[i] as usize, x0[i]);
            let mut acc = [0.0; 3];
            for k in a..b {
                let rel = this.rel[k];
                if rel != NO_BOND && fam.is_alive(base + rel as usize) {
                    continue;
                }
                let j = this.nbr[k] as usize;
                let bj = body[j] as usize;
                let yj = &cur[j];
                let d = [yj[0] - yi[0], yj[1] - yi[1], yj[2] - yi[2]];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let xj = x0[j];
                let r0 = ((xj[0] - xi[0]).powi(2) + (xj[1] - xi[1]).powi(2) + (xj[2] - xi[2]).powi(2)).sqrt();
                let dc = (0.9 * r0).min(1.35 * (this.radius[bi] + this.radius[bj]));
                if r >= dc || r == 0.0 {
                    continue;
                }
                let s = this.pair_stiffness(bi, bj) * (r - dc) / r * vol[j];
                for c in 0..3 {
                    acc[c] += s * d[c];
                }
            }
            for c in 0..3 {
                f[c] += acc[c];
            }
        });
    }

    pub fn pairs(&self) -> usize {
        self.nbr.len()
    }

    pub fn bytes(&self) -> usize {
        self.skin.bytes() + self.start.capacity() * 4 + self.nbr.capacity() * 4 + self.rel.capacity() * 2
    }
}
