//! A Verlet skin checked cell by cell (short_range.rs). Lists built with skin `w` hold every pair
//! closer than its reach `b_i + b_j + w` (at most `R`) at the build; they stay valid while no pair
//! left out can have come within its contact distance `d ≤ b_i + b_j`, i.e. while
//! `|Δ_i − Δ_j| < w` for the pairs that matter (Δ the displacements since the build).
//!
//! At the build the particles are binned in cells of width `g ≥ 2R`. Two particles whose cells are
//! two or more apart along some axis were more than `g` apart, so they need `|Δ_i − Δ_j| < g − R + w`,
//! bounded by twice the largest displacement about a common centre (the middle of the displacements'
//! range). Particles in the same or adjacent cells need
//! `|Δ_i − Δ_j| < w`, bounded by the two cells' displacement boxes; where two boxes fail, the two
//! cells' pairs are looked at one by one, and the lists still hold while none left out is within its
//! contact distance. So a few fast fragments no longer force a rebuild of every list; all bounds are
//! exact, never optimistic.

use crate::contact::cell_pairs::Binned;
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// Cells per parallel work item of the near test.
const CELLS_PER_TASK: usize = 256;

/// A particle looked at one by one: index, current and build position, share of the reach.
type Loose = (usize, [f64; 3], [f64; 3], f64);

/// The box around no displacement at all.
const EMPTY: [f64; 6] =
    [f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];

/// Particles of failing cell pairs looked at one by one, per particle, beyond which rebuilding the
/// lists is cheaper (a build tests about 100 candidates per particle).
const DIRECT_PER_PARTICLE: usize = 16;

#[derive(Default)]
pub struct CellSkin {
    /// Positions at the last build.
    reference: Vec<[f64; 3]>,
    /// The particles binned at the build; the occupied cells, and their ranges in `grid.order`.
    grid: Binned,
    occupied: Vec<u32>,
    range: Vec<u32>,
    /// Each cell's place among the occupied ones (`u32::MAX` where empty).
    place: Vec<u32>,
    /// Room left for pairs in cells two or more apart: `g − R + w`.
    far_room: f64,
    /// Each particle's cell's place among the occupied ones.
    at: Vec<u32>,
    /// Per occupied cell, the displacements' box `[lo; 3, hi; 3]` (work array).
    boxes: Vec<[f64; 6]>,
}

impl CellSkin {
    pub fn invalidate(&mut self) {
        self.reference.clear();
    }

    /// Positions at the last build.
    pub fn reference(&self) -> &[[f64; 3]] {
        &self.reference
    }

    /// Take the current positions as the build's, for lists of largest reach `reach` (`R`) and
    /// skin `skin` (`w`).
    pub fn reset(&mut self, cur: &[Rec], reach: f64, skin: f64) {
        let n = cur.len();
        cur.par_iter().with_min_len(4096).map(|c| [c[0], c[1], c[2]]).collect_into_vec(&mut self.reference);
        // at least 2R wide; coarser when the particles are spread thin (at most about n cells)
        self.grid.bin(cur, 2.0 * reach, 1.0);
        // cell indices come from a division: leave a hair of room for its rounding
        self.far_room = self.grid.h * (1.0 - 1e-9) - reach + skin;
        let start = &self.grid.start;
        self.occupied.clear();
        self.range.clear();
        self.place.clear();
        self.place.resize(start.len() - 1, u32::MAX);
        for c in 0..start.len() - 1 {
            if start[c + 1] > start[c] {
                self.place[c] = self.occupied.len() as u32;
                self.occupied.push(c as u32);
                self.range.push(start[c]);
            }
        }
        self.range.push(n as u32);
        let place = &self.place;
        self.grid.cell.par_iter().with_min_len(4096).map(|&c| place[c as usize]).collect_into_vec(&mut self.at);
    }

    /// Whether the lists built at the last `reset` still hold every pair that can be in contact
    /// (false before the first build); `half(i)` is particle i's share of a pair's list reach.
    pub fn fits(&mut self, cur: &[Rec], skin: f64, half: impl Fn(usize) -> f64 + Sync) -> bool {
        if self.reference.is_empty() || self.reference.len() != cur.len() {
            return false;
        }
        // the displacement boxes, the particles read in their own order (a few pieces, one box
        // array each, merged: min and max do not depend on the order)
        let (at, reference, cells) = (&self.at, &self.reference, self.occupied.len());
        let piece = cur.len().div_ceil(rayon::current_num_threads()).max(4096);
        let pieces: Vec<Option<Vec<[f64; 6]>>> = cur
            .par_chunks(piece)
            .zip(reference.par_chunks(piece))
            .zip(at.par_chunks(piece))
            .map(|((cur, reference), at)| {
                let mut boxes = vec![EMPTY; cells];
                let mut finite = true;
                for ((c, r), &a) in cur.iter().zip(reference).zip(at) {
                    let b = &mut boxes[a as usize];
                    for k in 0..3 {
                        let d = c[k] - r[k];
                        finite &= d.is_finite();
                        b[k] = b[k].min(d);
                        b[3 + k] = b[3 + k].max(d);
                    }
                }
                // min and max pass over NaN: then the lists are rebuilt
                finite.then_some(boxes)
            })
            .collect();
        let Some(mut pieces) = pieces.into_iter().collect::<Option<Vec<_>>>() else {
            return false;
        };
        self.boxes = pieces.swap_remove(0);
        for other in &pieces {
            for (b, o) in self.boxes.iter_mut().zip(other) {
                for k in 0..3 {
                    b[k] = b[k].min(o[k]);
                    b[3 + k] = b[3 + k].max(o[3 + k]);
                }
            }
        }
        let range = &self.range;
        let boxes = &self.boxes;
        // far pairs: twice the largest displacement about the middle of the boxes' range
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for b in boxes {
            for k in 0..3 {
                lo[k] = lo[k].min(b[k]);
                hi[k] = hi[k].max(b[3 + k]);
            }
        }
        let mid = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let m2 = boxes
            .iter()
            .map(|b| (0..3).map(|k| (b[3 + k] - mid[k]).max(mid[k] - b[k]).powi(2)).sum::<f64>())
            .fold(0.0, f64::max);
        if !(4.0 * m2 < self.far_room * self.far_room) {
            return false;
        }
        // near pairs: each occupied cell against itself and the 13 cells of a half shell; where the
        // two displacement boxes are farther apart than the skin, the two cells' pairs are checked
        // one by one
        let (dims, occupied, place) = (self.grid.dims, &self.occupied, &self.place);
        // a hair below the skin: the displacements' own rounding must not make the test optimistic
        let w2 = (skin * (1.0 - 1e-9)).powi(2);
        let failing: Vec<(u32, u32)> = (0..occupied.len())
            .into_par_iter()
            .with_min_len(CELLS_PER_TASK)
            .flat_map_iter(|a| {
                let c = occupied[a] as usize;
                let q = [c / (dims[1] * dims[2]), c / dims[2] % dims[1], c % dims[2]];
                let ba = &boxes[a];
                HALF_SHELL.iter().filter_map(move |o| {
                    let p = [0, 1, 2].map(|k| q[k].wrapping_add_signed(o[k]));
                    if (0..3).any(|k| p[k] >= dims[k]) {
                        return None;
                    }
                    let s = place[(p[0] * dims[1] + p[1]) * dims[2] + p[2]];
                    if s == u32::MAX {
                        return None;
                    }
                    let bb = &boxes[s as usize];
                    let gap2: f64 = (0..3).map(|k| (ba[3 + k] - bb[k]).max(bb[3 + k] - ba[k]).powi(2)).sum();
                    (!(gap2 < w2)).then_some((a as u32, s))
                })
            })
            .collect();
        if failing.is_empty() {
            return true;
        }
        let size = |a: u32| (range[a as usize + 1] - range[a as usize]) as usize;
        if failing.iter().map(|&(a, b)| size(a) + size(b)).sum::<usize>() > DIRECT_PER_PARTICLE * cur.len() {
            return false;
        }
        failing
            .par_iter()
            .with_min_len(16)
            .map_init(Default::default, |bufs, &(a, b)| {
                self.cells_apart((a as usize, b as usize), cur, skin, &half, bufs)
            })
            .all(|apart| apart)
    }

    /// Whether no pair of particles of cells a and b (places among the occupied) that the lists left
    /// out has come within its largest contact distance `h_i + h_j − w`. Left out are the pairs at
    /// least their reach `h_i + h_j` apart at the build; those closer were listed, or joined by a bond
    /// then, and the side lists take them when it breaks (short_range.rs). A pair needs looking at
    /// only where both particles' displacements lie a skin or more from the farthest corner of the
    /// other cell's displacement box (else `|Δ_i − Δ_j| < w` already).
    fn cells_apart(
        &self,
        (a, b): (usize, usize),
        cur: &[Rec],
        w: f64,
        half: &impl Fn(usize) -> f64,
        (la, lb): &mut (Vec<Loose>, Vec<Loose>),
    ) -> bool {
        let cell = |a: usize| &self.grid.order[self.range[a] as usize..self.range[a + 1] as usize];
        let w2 = (w * (1.0 - 1e-9)).powi(2);
        // the particles of one cell whose displacement is not within the skin of all the other's
        let loose = |of: usize, against: usize, out: &mut Vec<Loose>| {
            let bx = &self.boxes[against];
            out.clear();
            out.extend(cell(of).iter().map(|&i| i as usize).filter_map(|i| {
                let (c, r) = (&cur[i], &self.reference[i]);
                let far2: f64 = (0..3).map(|k| (c[k] - r[k] - bx[k]).max(bx[3 + k] - (c[k] - r[k])).powi(2)).sum();
                (!(far2 < w2)).then(|| (i, [c[0], c[1], c[2]], *r, half(i)))
            }));
        };
        let d2 = |p: &[f64; 3], q: &[f64; 3]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
        loose(a, b, la);
        loose(b, a, lb);
        la.iter().all(|(i, ci, ri, hi)| {
            lb.iter().all(|(j, cj, rj, hj)| {
                let h = hi + hj;
                // rounding margins: a pair on the edge of the reach counts as left out, and its
                // contact distance as a hair larger
                i == j || d2(ci, cj) > (h - w) * (h - w) * (1.0 + 1e-9) || d2(ri, rj) < h * h * (1.0 - 1e-9)
            })
        })
    }

    pub fn bytes(&self) -> usize {
        self.reference.capacity() * 24
            + self.grid.bytes()
            + (self.occupied.capacity() + self.range.capacity() + self.place.capacity() + self.at.capacity()) * 4
            + self.boxes.capacity() * 48
    }
}

/// A cell itself and the 13 neighbours that, with their mirror images, make up the other 26.
const HALF_SHELL: [[isize; 3]; 14] = [
    [0, 0, 0],
    [0, 0, 1],
    [0, 1, -1],
    [0, 1, 0],
    [0, 1, 1],
    [1, -1, -1],
    [1, -1, 0],
    [1, -1, 1],
    [1, 0, -1],
    [1, 0, 0],
    [1, 0, 1],
    [1, 1, -1],
    [1, 1, 0],
    [1, 1, 1],
];

#[cfg(test)]
mod tests {
    use super::CellSkin;
    use crate::discretization::record::Rec;

    fn recs(p: &[[f64; 3]]) -> Vec<Rec> {
        p.iter().map(|c| Rec([c[0], c[1], c[2], 0.0])).collect()
    }

    /// Two nearby particles closing on each other (1.5 apart, so left out of lists of reach 1):
    /// past the skin their cells' boxes fail, and the pair itself is looked at, which holds until it
    /// is within `R − w` = 0.8. A far particle may run off much farther (here the cells are coarse,
    /// g = 5.1, so the far room is g − R + w = 4.3).
    #[test]
    fn near_pairs_use_the_skin_and_far_ones_the_room() {
        let (reach, w) = (1.0, 0.2);
        let half = |_: usize| 0.5;
        let x = [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [100.0, 0.0, 0.0]];
        let mut s = CellSkin::default();
        assert!(!s.fits(&recs(&x), w, half));
        s.reset(&recs(&x), reach, w);
        assert!(s.fits(&recs(&x), w, half));
        let moved = |a: f64, far: f64| recs(&[[a, 0.0, 0.0], [1.5, 0.0, 0.0], [100.0 + far, 0.0, 0.0]]);
        assert!(s.fits(&moved(0.19, 0.0), w, half));
        assert!(s.fits(&moved(0.21, 0.0), w, half));
        assert!(s.fits(&moved(0.69, 0.0), w, half));
        assert!(!s.fits(&moved(0.71, 0.0), w, half));
        // the far particle alone: only the global bound applies, 2 |Δ about the centre| < g − R + w
        assert!(s.fits(&moved(0.0, 4.2), w, half));
        assert!(!s.fits(&moved(0.0, 4.4), w, half));
    }

    /// Whenever the skin says the lists still hold, no pair that was at least `R` apart at the build
    /// has come closer than `R − w` (brute force over all pairs), for random clouds under smooth
    /// flows with noise of growing size; and both answers occur.
    #[test]
    fn never_optimistic() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (reach, w) = (1.0, 0.25);
        let (mut held, mut failed) = (0, 0);
        for trial in 0..60 {
            let x: Vec<[f64; 3]> = (0..300).map(|_| [0, 1, 2].map(|_| 8.0 * rnd())).collect();
            let mut s = CellSkin::default();
            s.reset(&recs(&x), reach, w);
            let scale = 0.04 * (trial % 20) as f64;
            let grad = [0, 1, 2].map(|_| 0.03 * (rnd() - 0.5));
            let y: Vec<[f64; 3]> =
                x.iter().map(|p| [0, 1, 2].map(|k| p[k] + grad[k] * p[(k + 1) % 3] + scale * (rnd() - 0.5))).collect();
            if !s.fits(&recs(&y), w, |_| 0.5 * reach) {
                failed += 1;
                continue;
            }
            held += 1;
            for i in 0..x.len() {
                for j in 0..i {
                    let d = |p: &[[f64; 3]]| (0..3).map(|k| (p[i][k] - p[j][k]).powi(2)).sum::<f64>().sqrt();
                    if d(&x) >= reach {
                        assert!(d(&y) > reach - w, "trial {trial}: pair ({i}, {j}) closed from {} to {}", d(&x), d(&y));
                    }
                }
            }
        }
        assert!(held > 5 && failed > 5, "{held} held, {failed} failed");
    }
}
