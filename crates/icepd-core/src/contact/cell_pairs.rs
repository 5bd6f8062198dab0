//! Nearby particles from a cell grid of current positions (short_range.rs keeps them as Verlet
//! lists). Particles are sorted by cell; each particle finds its own partners in the 27 cells
//! around its own, so that rows are built in parallel with no scatter.

use crate::discretization::neighbors::BLOCK;
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// The box around the positions: the smallest and largest coordinate per axis.
pub fn bounds(cur: &[Rec]) -> ([f64; 3], [f64; 3]) {
    let id = || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    cur.par_iter()
        .with_min_len(4096)
        .fold(id, |(mut lo, mut hi), c| {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
            (lo, hi)
        })
        .reduce(id, |a, b| ([0, 1, 2].map(|k| a.0[k].min(b.0[k])), [0, 1, 2].map(|k| a.1[k].max(b.1[k]))))
}

/// The cell width, at least `h`, and the cells per axis of a grid over the box `lo..hi` that holds
/// at most `max_cells` cells (capped where a cell index would not fit 32 bits): the width grows
/// until it does, so that no position, however far, sizes an allocation. A box that is not finite
/// (no particles, or a non-finite position) is one cell.
pub fn grid_size(lo: [f64; 3], hi: [f64; 3], h: f64, max_cells: f64) -> (f64, [usize; 3]) {
    let max_cells = max_cells.min(u32::MAX as f64 - 1.0);
    let count = |h: f64| (0..3).map(|k| ((hi[k] - lo[k]) / h).floor() + 1.0).product::<f64>();
    let mut h = h;
    // written to fail on NaN: a box that is not finite coarsens to h = inf
    while !(count(h) <= max_cells) && h <= f64::MAX {
        h *= 1.25;
    }
    let dims = [0, 1, 2].map(|k| {
        let d = ((hi[k] - lo[k]) / h).floor();
        if d.is_finite() && d >= 0.0 {
            d as usize + 1
        } else {
            1
        }
    });
    (h, dims)
}

/// A cell grid over the box of some positions, and the particles sorted by cell (also used by
/// cell_skin.rs), kept between binnings so that binning allocates nothing.
#[derive(Default)]
pub struct Binned {
    pub lo: [f64; 3],
    /// Cell width, and cells per axis.
    pub h: f64,
    pub dims: [usize; 3],
    /// Each particle's cell, the cells' offsets into `order`, and the particles by cell (ascending
    /// within one).
    pub cell: Vec<u32>,
    pub start: Vec<u32>,
    pub order: Vec<u32>,
    fill: Vec<u32>,
}

impl Binned {
    /// Bin `cur` in cells at least `h` wide, coarser where the box would otherwise hold more than
    /// about `per_particle · n` cells (fragments spread far).
    pub fn bin(&mut self, cur: &[Rec], h: f64, per_particle: f64) {
        let n = cur.len();
        let (lo, hi) = bounds(cur);
        let vol_box: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(h)).product();
        let h = h.max((vol_box / (per_particle * n.max(1) as f64)).cbrt());
        // the estimate above counts thin axes one h wide; past 8x its cells (one particle flown
        // far along one axis), the grid is coarsened instead
        (self.h, self.dims) = grid_size(lo, hi, h, 8.0 * per_particle * n as f64 + 8.0);
        self.lo = lo;
        let mut cell = std::mem::take(&mut self.cell);
        let this = &*self;
        cur.par_iter().with_min_len(4096).map(|c| this.index(this.coords(&c[..])) as u32).collect_into_vec(&mut cell);
        self.cell = cell;
        self.start.clear();
        self.start.resize(self.dims[0] * self.dims[1] * self.dims[2] + 1, 0);
        for &c in &self.cell {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..self.start.len() - 1 {
            self.start[c + 1] += self.start[c];
        }
        self.fill.clone_from(&self.start);
        self.order.resize(n, 0);
        for (i, &c) in self.cell.iter().enumerate() {
            self.order[self.fill[c as usize] as usize] = i as u32;
            self.fill[c as usize] += 1;
        }
    }

    /// The cell coordinates of a point.
    #[inline(always)]
    pub fn coords(&self, c: &[f64]) -> [usize; 3] {
        [0, 1, 2].map(|k| (((c[k] - self.lo[k]) / self.h) as usize).min(self.dims[k] - 1))
    }

    #[inline(always)]
    pub fn index(&self, q: [usize; 3]) -> usize {
        (q[0] * self.dims[1] + q[1]) * self.dims[2] + q[2]
    }

    pub fn bytes(&self) -> usize {
        (self.cell.capacity() + self.start.capacity() + self.order.capacity() + self.fill.capacity()) * 4
    }
}

/// The grid and its work arrays, kept between searches so that a search allocates nothing.
#[derive(Default)]
pub struct CellPairs {
    grid: Binned,
    /// Positions and reach in cell order, one array per coordinate so that the distance tests
    /// vectorise.
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
}

impl CellPairs {
    /// For every particle i, its partners: every j ≠ i closer than `reach(i) + reach(j)` (all
    /// reaches at most `max_reach`), ascending in j, handed to `row(i, partners, out)`. `out` holds
    /// one list per block of `BLOCK` particles, each filled in ascending i; every row is found by its
    /// own particle, so blocks are independent and the rows do not depend on the thread count.
    /// `ends[i]` is where i's row ends in its block's list.
    pub fn rows<T: Send>(
        &mut self,
        cur: &[Rec],
        reach: impl Fn(usize) -> f64 + Sync,
        max_reach: f64,
        row: impl Fn(usize, &[u32], &mut Vec<T>) + Sync,
        out: &mut Vec<Vec<T>>,
        ends: &mut Vec<u32>,
    ) {
        let n = cur.len();
        // cells one reach wide, coarser if fragments spread far
        self.grid.bin(cur, 2.0 * max_reach, 8.0);
        // three spare entries: the vector scan reads whole vectors past a run's end
        for v in [&mut self.x, &mut self.y, &mut self.z, &mut self.r] {
            v.resize(n + 3, 0.0);
        }
        (&mut self.x[..n], &mut self.y[..n], &mut self.z[..n], &mut self.r[..n], &self.grid.order[..])
            .into_par_iter()
            .with_min_len(4096)
            .for_each(|(x, y, z, r, &i)| {
                let p = &cur[i as usize];
                (*x, *y, *z, *r) = (p[0], p[1], p[2], reach(i as usize));
            });
        let g = &self.grid;
        let (xs, ys, zs, rs) = (&self.x[..], &self.y[..], &self.z[..], &self.r[..]);
        out.resize_with(n.div_ceil(BLOCK), Vec::new);
        ends.resize(n, 0);
        out.par_iter_mut().zip(ends.par_chunks_mut(BLOCK)).enumerate().for_each(|(blk, (out, ends))| {
            out.clear();
            let mut hits = Vec::<u32>::new();
            for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                let p = &cur[i];
                let (pr, q) = (reach(i), g.coords(&p[..]));
                let (z0, z1) = (q[2].saturating_sub(1), (q[2] + 1).min(g.dims[2] - 1));
                // the 27 cells around i's as 9 runs of 3 along z, contiguous in cell order
                let (mut runs, mut m) = ([(0, 0); 9], 0);
                for a in q[0].saturating_sub(1)..=(q[0] + 1).min(g.dims[0] - 1) {
                    for b in q[1].saturating_sub(1)..=(q[1] + 1).min(g.dims[1] - 1) {
                        runs[m] = (g.start[g.index([a, b, z0])] as usize, g.start[g.index([a, b, z1]) + 1] as usize);
                        m += 1;
                    }
                }
                scan(&runs[..m], (xs, ys, zs, rs), &g.order, p, pr, &mut hits);
                hits.retain(|&j| j as usize != i);
                hits.sort_unstable();
                row(i, &hits, out);
                ends[i - blk * BLOCK] = out.len() as u32;
            }
        });
    }

    pub fn bytes(&self) -> usize {
        self.grid.bytes() + (self.x.capacity() + self.y.capacity() + self.z.capacity() + self.r.capacity()) * 8
    }
}

/// Positions and reaches in cell order, one array each.
type Soa<'a> = (&'a [f64], &'a [f64], &'a [f64], &'a [f64]);

/// Sets `hits` to the ids (`ids`, in cell order) of the candidates in `runs` closer to `p` than
/// `pr + r`; vectorised where the processor has AVX2 (the same arithmetic, so the same answer).
#[inline(always)]
fn scan(runs: &[(usize, usize)], soa: Soa, ids: &[u32], p: &Rec, pr: f64, hits: &mut Vec<u32>) {
    hits.clear();
    hits.reserve(runs.iter().map(|r| r.1 - r.0).sum());
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 is present, and `hits` has room for every candidate.
        return unsafe { scan_avx2(runs, soa, ids, p, pr, hits) };
    }
    for &(t0, t1) in runs {
        scan_scalar(t0..t1, soa, ids, p, pr, hits);
    }
}

/// `scan` of the candidates `ts`, one at a time.
#[inline(always)]
fn scan_scalar(ts: std::ops::Range<usize>, (x, y, z, r): Soa, ids: &[u32], p: &Rec, pr: f64, hits: &mut Vec<u32>) {
    for t in ts {
        let (dx, dy, dz, rr) = (x[t] - p[0], y[t] - p[1], z[t] - p[2], pr + r[t]);
        if dx * dx + dy * dy + dz * dz < rr * rr {
            hits.push(ids[t]);
        }
    }
}

/// # Safety
/// AVX2; every run lies within `ids`, the arrays hold 3 entries more, and `hits` has room for all
/// candidates.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn scan_avx2(runs: &[(usize, usize)], soa: Soa, ids: &[u32], p: &Rec, pr: f64, hits: &mut Vec<u32>) {
    use std::arch::x86_64::*;
    let (x, y, z, r) = soa;
    let (px, py, pz, pv) = (_mm256_set1_pd(p[0]), _mm256_set1_pd(p[1]), _mm256_set1_pd(p[2]), _mm256_set1_pd(pr));
    let out = hits.as_mut_ptr();
    let mut k = 0;
    for &(t0, t1) in runs {
        // whole vectors to the end of each run (the arrays hold 3 spare entries); lanes past it
        // are masked off
        for t in (t0..t1).step_by(4) {
            let dx = _mm256_sub_pd(_mm256_loadu_pd(x.as_ptr().add(t)), px);
            let dy = _mm256_sub_pd(_mm256_loadu_pd(y.as_ptr().add(t)), py);
            let dz = _mm256_sub_pd(_mm256_loadu_pd(z.as_ptr().add(t)), pz);
            let rr = _mm256_add_pd(pv, _mm256_loadu_pd(r.as_ptr().add(t)));
            // no fused multiply-add: the scalar loop's rounding exactly
            let d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
            let mut m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, _mm256_mul_pd(rr, rr))) as u32;
            m &= (1u32 << (t1 - t).min(4)) - 1;
            while m != 0 {
                *out.add(k) = *ids.get_unchecked(t + m.trailing_zeros() as usize);
                k += 1;
                m &= m - 1;
            }
        }
    }
    hits.set_len(k);
}

/// The closest pair of particles of different bodies among those closer than `reach(i) + reach(j)`
/// (all reaches at most `max_reach`), as (i, j, distance) with i < j, ties to the lowest (i, j); None
/// if there is none. `icepd` refuses bodies placed overlapping with it.
pub fn closest_across_bodies(
    cur: &[Rec],
    body: &[u16],
    reach: impl Fn(usize) -> f64 + Sync,
    max_reach: f64,
) -> Option<(usize, usize, f64)> {
    let d2 = |i: usize, j: usize| (0..3).map(|k| (cur[j][k] - cur[i][k]).powi(2)).sum::<f64>();
    let row = |i: usize, partners: &[u32], out: &mut Vec<(u32, u32)>| {
        let best = partners
            .iter()
            .map(|&j| j as usize)
            .filter(|&j| j > i && body[j] != body[i])
            .min_by(|&a, &b| d2(i, a).total_cmp(&d2(i, b)).then(a.cmp(&b)));
        if let Some(j) = best {
            out.push((i as u32, j as u32));
        }
    };
    let (mut rows, mut ends) = (Vec::new(), Vec::new());
    CellPairs::default().rows(cur, reach, max_reach, row, &mut rows, &mut ends);
    rows.iter()
        .flatten()
        .map(|&(i, j)| (i as usize, j as usize))
        .min_by(|&(a, b), &(c, d)| d2(a, b).total_cmp(&d2(c, d)).then((a, b).cmp(&(c, d))))
        .map(|(i, j)| (i, j, d2(i, j).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::{closest_across_bodies, grid_size, Binned};
    use crate::discretization::record::Rec;

    /// A point flown far along one axis, or to infinity, sizes no grid beyond its bound; an ordinary
    /// box keeps cells of the asked width.
    #[test]
    fn grids_stay_bounded() {
        let (h, dims) = grid_size([0.0; 3], [1.0, 1.0, 1.0], 0.1, 1e6);
        assert_eq!((h, dims), (0.1, [11, 11, 11]));
        let (h, dims) = grid_size([0.0; 3], [1e29, 0.01, 0.01], 0.01, 1000.0);
        assert!(h >= 1e26 && dims.iter().product::<usize>() <= 1000, "{h} {dims:?}");
        assert_eq!(grid_size([0.0; 3], [f64::INFINITY, 1.0, 1.0], 0.1, 1e6).1, [1, 1, 1]);
        assert_eq!(grid_size([0.0; 3], [f64::NAN, 1.0, 1.0], 0.1, 1e6).1, [1, 1, 1]);
        // 27 particles on a 3x3x3 lattice and one at 1e29 m: every particle finds its cell
        let mut cur: Vec<Rec> =
            (0..27).map(|k| Rec([(k % 3) as f64, (k / 3 % 3) as f64, (k / 9) as f64, 0.0])).collect();
        cur.push(Rec([1e29, 0.0, 0.0, 0.0]));
        let mut g = Binned::default();
        g.bin(&cur, 1.0, 8.0);
        let cells = g.dims.iter().product::<usize>();
        assert!(cells <= 8 * 8 * 28 + 8, "{:?}", g.dims);
        assert_eq!(g.start[cells] as usize, 28);
    }

    /// Two bodies of four points each, one point of body 1 pushed towards body 0: the closest pair
    /// across bodies is found, pairs within a body never count, and beyond the reach there is none.
    #[test]
    fn finds_the_closest_pair_across_bodies() {
        let mut p: Vec<[f64; 3]> = (0..4).map(|k| [k as f64, 0.0, 0.0]).collect();
        p.extend((0..4).map(|k| [k as f64, 1.5, 0.0]));
        p[6][1] = 0.4; // body 1's third point, 0.4 from body 0's third
        let cur: Vec<Rec> = p.iter().map(|c| Rec([c[0], c[1], c[2], 1.0])).collect();
        let body = [0, 0, 0, 0, 1, 1, 1, 1];
        let (i, j, d) = closest_across_bodies(&cur, &body, |_| 0.6, 0.6).unwrap();
        assert_eq!((i, j), (2, 6));
        assert!((d - 0.4).abs() < 1e-12);
        assert!(closest_across_bodies(&cur, &body, |_| 0.15, 0.15).is_none());
        // one body only: nothing across
        assert!(closest_across_bodies(&cur, &[0; 8], |_| 0.6, 0.6).is_none());
    }
}
