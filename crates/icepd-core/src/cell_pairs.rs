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

/// The grid and its work arrays, kept between searches so that a search allocates nothing.
#[derive(Default)]
pub struct CellPairs {
    cells: Vec<u32>,
    cell_start: Vec<u32>,
    fill: Vec<u32>,
    /// Particles in cell order, and each particle's place in it.
    id: Vec<u32>,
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
        let (lo, hi) = bounds(cur);
        // cells one reach wide, coarser if fragments spread far
        let mut h = 2.0 * max_reach;
        let vol_box: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(h)).product();
        h = h.max((vol_box / (8.0 * n as f64)).cbrt());
        let dims: [usize; 3] = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).floor() as usize + 1);
        let cell_of = |c: &[f64]| -> [usize; 3] { [0, 1, 2].map(|k| (((c[k] - lo[k]) / h) as usize).min(dims[k] - 1)) };
        let index = |q: [usize; 3]| (q[0] * dims[1] + q[1]) * dims[2] + q[2];
        cur.par_iter().with_min_len(4096).map(|c| index(cell_of(&c[..])) as u32).collect_into_vec(&mut self.cells);
        self.cell_start.clear();
        self.cell_start.resize(dims[0] * dims[1] * dims[2] + 1, 0);
        for &c in &self.cells {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..self.cell_start.len() - 1 {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.fill.clone_from(&self.cell_start);
        self.id.resize(n, 0);
        self.slot.resize(n, 0);
        self.pos.resize(n, [0.0; 4]);
        for (i, &c) in self.cells.iter().enumerate() {
            let (p, s) = (&cur[i], self.fill[c as usize] as usize);
            self.id[s] = i as u32;
            self.slot[i] = s as u32;
            self.pos[s] = [p[0], p[1], p[2], reach(i)];
            self.fill[c as usize] += 1;
        }
        out.resize_with(n.div_ceil(BLOCK), Vec::new);
        let (pos, ids, slot, cell_start) = (&self.pos, &self.id, &self.slot, &self.cell_start);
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
        (self.cells.capacity() + self.cell_start.capacity() + self.fill.capacity()) * 4
            + (self.id.capacity() + self.slot.capacity()) * 4
            + self.pos.capacity() * 32
    }
}
