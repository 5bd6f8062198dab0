//! Pairs of nearby particles from a cell grid of current positions (short_range.rs keeps them as
//! Verlet lists). Particles are sorted by cell and each pair is tested once, against the rest of
//! its own cell and the 13 cells of a half shell.

use crate::neighbors::BLOCK;
use crate::record::Rec;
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
    /// about `n / per_cell` cells (fragments spread far).
    pub fn bin(&mut self, cur: &[Rec], h: f64, per_cell: f64) {
        let n = cur.len();
        let (lo, hi) = bounds(cur);
        let vol_box: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(h)).product();
        self.h = h.max((vol_box / (per_cell * n.max(1) as f64)).cbrt());
        self.lo = lo;
        self.dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / self.h).floor() as usize + 1);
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
    /// Each particle's place in cell order.
    slot: Vec<u32>,
    /// Positions and reach in cell order, side by side so that the search streams.
    pos: Vec<[f64; 4]>,
}

impl CellPairs {
    /// Every pair (i, j) closer than `reach(i) + reach(j)` (all reaches at most `max_reach`) is
    /// offered once to `keep`; what it returns is collected into `out`, one list per block of
    /// `BLOCK` particles, ascending in i (the order within an i depends on the grid).
    pub fn find<T: Send>(
        &mut self,
        cur: &[Rec],
        reach: impl Fn(usize) -> f64 + Sync,
        max_reach: f64,
        keep: impl Fn(usize, usize) -> Option<T> + Sync,
        out: &mut Vec<Vec<T>>,
    ) {
        let n = cur.len();
        // cells one reach wide, coarser if fragments spread far
        self.grid.bin(cur, 2.0 * max_reach, 8.0);
        self.slot.resize(n, 0);
        self.pos.resize(n, [0.0; 4]);
        for (s, &i) in self.grid.order.iter().enumerate() {
            let (p, i) = (&cur[i as usize], i as usize);
            self.slot[i] = s as u32;
            self.pos[s] = [p[0], p[1], p[2], reach(i)];
        }
        let g = &self.grid;
        let (dims, cell_of, index) = (g.dims, |c: &[f64]| g.coords(c), |q: [usize; 3]| g.index(q));
        out.resize_with(n.div_ceil(BLOCK), Vec::new);
        let (pos, ids, slot, cell_start) = (&self.pos, &g.order, &self.slot, &g.start);
        out.par_iter_mut().enumerate().for_each(|(blk, out)| {
            out.clear();
            let mut hits: Vec<u32> = Vec::new();
            for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                let s = slot[i] as usize;
                let p = pos[s];
                let q = cell_of(&p[..]);
                let z1 = (q[2] + 1).min(dims[2] - 1);
                // the rest of the own cell and the next cell along z are one run
                let mut runs = [(s + 1, cell_start[index([q[0], q[1], z1]) + 1] as usize); 5];
                let mut m = 1;
                for (a, b) in
                    [(q[0], q[1] + 1), (q[0] + 1, q[1].wrapping_sub(1)), (q[0] + 1, q[1]), (q[0] + 1, q[1] + 1)]
                {
                    if a < dims[0] && b < dims[1] {
                        let (c0, c1) = (index([a, b, q[2].saturating_sub(1)]), index([a, b, z1]));
                        runs[m] = (cell_start[c0] as usize, cell_start[c1 + 1] as usize);
                        m += 1;
                    }
                }
                // distance tests without branches: every candidate is written, the hits kept
                let mut k = 0;
                for &(t0, t1) in &runs[..m] {
                    if hits.len() < k + (t1 - t0) {
                        hits.resize(k + (t1 - t0), 0);
                    }
                    for (t, o) in (t0..).zip(&pos[t0..t1]) {
                        let r = p[3] + o[3];
                        let d2 = (o[0] - p[0]).powi(2) + (o[1] - p[1]).powi(2) + (o[2] - p[2]).powi(2);
                        hits[k] = ids[t];
                        k += (d2 < r * r) as usize;
                    }
                }
                out.extend(hits[..k].iter().filter_map(|&j| keep(i, j as usize)));
            }
        });
    }

    pub fn bytes(&self) -> usize {
        self.grid.bytes() + self.slot.capacity() * 4 + self.pos.capacity() * 32
    }
}
