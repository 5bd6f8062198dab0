//! Neighbour search (cell list) and the families of bonds in padded CSR form.
//!
//! Families are full (both directions) and gather-style: row i lists every j of the same body with
//! |x_j − x_i| ≤ δ (docs/physics.md §1), sorted by j. Rows are padded to a multiple of [`GROUP`] with dead
//! self-bonds so kernels never handle tails; one alive bit per bond, one byte per group.
//!
//! A bond of a body on a simple cubic lattice has one of a few reference lengths, `Δx sqrt(n)` with
//! `n = a² + b² + c²`: such a body stores a one-byte length class per bond instead of its length
//! (docs/theory.md §1); any other body keeps an f32 length per bond.

use crate::contact::cell_pairs::grid_size;
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// Bonds per group: the SIMD width of an f64 AVX-512 register.
pub const GROUP: usize = 8;
/// Particles per parallel work item (fixed, so results never depend on the thread count).
pub const BLOCK: usize = 512;
/// Length classes per body (one AVX-512 two-register permute).
pub const WINDOW: usize = 16;
/// The class of a bond whose body keeps per-bond lengths.
pub const UNCODED: u8 = u8::MAX;

/// The length classes `n = a² + b² + c²` (ascending) of a simple cubic lattice of spacing `spacing`
/// within `horizon`, as the neighbour search includes them (r² ≤ δ²).
pub fn lattice_classes(horizon: f64, spacing: f64) -> Vec<u32> {
    let m = (horizon / spacing).ceil() as u32;
    let mut ns: Vec<u32> = (1..=3 * m * m)
        .filter(|&n| {
            let sums = (0..=m).any(|a| (0..=a).any(|b| (0..=b).any(|c| a * a + b * b + c * c == n)));
            sums && (n as f64).sqrt() * spacing <= horizon * (1.0 + 1e-12)
        })
        .collect();
    ns.dedup();
    ns
}

/// Bytes per bond slot of the families of bodies `coded` as a survey found them: the neighbour
/// (4) and the length class (1), and an f32 length for every slot if any body is not coded.
pub fn slot_bytes(coded: &[bool]) -> usize {
    if coded.iter().all(|&c| c) {
        5
    } else {
        9
    }
}

/// The class index among `ns` of a bond of length `r`, if `r` is `spacing sqrt(n)` for one of them
/// to within rounding (1e-9 spacings).
fn class_of(r: f64, spacing: f64, ns: &[u32]) -> Option<usize> {
    let n = (r / spacing).powi(2).round();
    let k = ns.binary_search(&(n as u32)).ok()?;
    ((r - spacing * n.sqrt()).abs() <= 1e-9 * spacing).then_some(k)
}

/// Partial-volume factor β of a neighbour at distance `r` (docs/physics.md §1, Madenci & Oterkus 2014).
#[inline(always)]
pub fn partial_volume(r: f64, horizon: f64, spacing: f64) -> f64 {
    ((horizon + 0.5 * spacing - r) / spacing).clamp(0.0, 1.0)
}

/// A uniform cell grid over one contiguous range of particles (one body).
pub struct Grid<'a> {
    points: &'a [[f64; 3]],
    first: usize,
    origin: [f64; 3],
    h: f64,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    horizon2: f64,
}

impl<'a> Grid<'a> {
    /// Grid of cell size `horizon` over `points[range]`.
    pub fn new(points: &'a [[f64; 3]], range: std::ops::Range<usize>, horizon: f64) -> Self {
        let pts = &points[range.clone()];
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        // cells one horizon wide, coarser where points lie far apart (a points file's outlier must
        // not size the grid)
        let (h, dims) = grid_size(lo, hi, horizon, 64.0 * pts.len() as f64 + (1 << 20) as f64);
        let mut g = Grid {
            points,
            first: range.start,
            origin: lo,
            h,
            dims,
            cell_start: vec![0; dims[0] * dims[1] * dims[2] + 1],
            sorted: vec![0; pts.len()],
            horizon2: horizon * horizon,
        };
        let cells: Vec<usize> = pts.iter().map(|p| g.cell_index(g.cell_of(*p))).collect();
        for &c in &cells {
            g.cell_start[c + 1] += 1;
        }
        for c in 0..g.cell_start.len() - 1 {
            g.cell_start[c + 1] += g.cell_start[c];
        }
        let mut fill = g.cell_start.clone();
        for (local, &c) in cells.iter().enumerate() {
            g.sorted[fill[c] as usize] = (range.start + local) as u32;
            fill[c] += 1;
        }
        g
    }

    fn cell_of(&self, p: [f64; 3]) -> [usize; 3] {
        let mut c = [0; 3];
        for k in 0..3 {
            c[k] = (((p[k] - self.origin[k]) / self.h).floor().max(0.0) as usize).min(self.dims[k] - 1);
        }
        c
    }

    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// Calls `f(j, r)` for every j ≠ i of this grid with r = |x_j − x_i| ≤ horizon (any order).
    pub fn visit(&self, i: usize, mut f: impl FnMut(u32, f64)) {
        let p = self.points[i];
        let c = self.cell_of(p);
        for a in c[0].saturating_sub(1)..(c[0] + 2).min(self.dims[0]) {
            for b in c[1].saturating_sub(1)..(c[1] + 2).min(self.dims[1]) {
                for d in c[2].saturating_sub(1)..(c[2] + 2).min(self.dims[2]) {
                    let ci = self.cell_index([a, b, d]);
                    for &j in &self.sorted[self.cell_start[ci] as usize..self.cell_start[ci + 1] as usize] {
                        if j as usize == i {
                            continue;
                        }
                        let q = self.points[j as usize];
                        let r2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2);
                        if r2 <= self.horizon2 {
                            f(j, r2.sqrt());
                        }
                    }
                }
            }
        }
    }

    pub fn first(&self) -> usize {
        self.first
    }
}

/// Bond families in padded CSR form.
#[derive(Clone, Debug, Default)]
pub struct Families {
    /// Row i spans groups `group_start[i]..group_start[i+1]`.
    pub group_start: Vec<u32>,
    /// Neighbour index per bond slot (padding slots point at the particle itself).
    pub nbr: Vec<u32>,
    /// Length class per slot, an index into `lengths`, or [`UNCODED`] where the body's bonds keep
    /// their own length in `len`. The classes of one body lie in one window of [`WINDOW`] classes
    /// (`class & !(WINDOW − 1)` is the window's first), padding slots included.
    pub class: Vec<u8>,
    /// Reference bond length |ξ| of each class, exact in f64.
    pub lengths: Vec<f64>,
    /// Reference bond length |ξ| per slot (padding: 1.0), kept only if some body is not coded.
    pub len: Vec<f32>,
    /// Alive bits, one byte per group: bit k is slot k of the group.
    pub alive: Vec<u8>,
    /// Number of real (non-padding) bonds, directed.
    pub bonds: u64,
}

/// The reference bond lengths of [`Families`] by slot: a class into `table`, or `len` where the
/// class is [`UNCODED`].
#[derive(Clone, Copy)]
pub struct BondLengths<'a> {
    pub class: &'a [u8],
    pub table: &'a [f64],
    pub len: &'a [f32],
}

impl BondLengths<'_> {
    #[inline(always)]
    pub fn get(&self, slot: usize) -> f64 {
        let c = self.class[slot];
        if c == UNCODED {
            self.len[slot] as f64
        } else {
            self.table[c as usize]
        }
    }

    /// The first class of the window of the row whose groups are `groups`, or `None` where its
    /// body keeps per-bond lengths (and for an empty row).
    #[inline(always)]
    pub fn window(&self, groups: std::ops::Range<usize>) -> Option<usize> {
        match self.class.get(groups.start * GROUP) {
            Some(&c) if c != UNCODED && !groups.is_empty() => Some(c as usize & !(WINDOW - 1)),
            _ => None,
        }
    }
}

/// A body's particle range, horizon and lattice spacing, as the neighbour search needs them.
#[derive(Clone, Debug)]
pub struct BodyRange {
    pub range: std::ops::Range<usize>,
    pub horizon: f64,
    pub spacing: f64,
}

/// Per particle: the number of neighbours, `Σ_j β_ij V_j w_j / |ξ_ij|` (the stiffness sum of the
/// stable time step, docs/physics.md §3, with neighbour weights w, 1 without surface correction) and the
/// moment `Σ_j β_ij V_j |ξ_ij|` (surface.rs), found without storing any bond.
pub struct Survey {
    pub counts: Vec<u32>,
    pub stiffness: Vec<f64>,
    pub moment: Vec<f64>,
    /// Per body: whether every bond lies on its lattice, so that `Families::build` codes its lengths.
    pub coded: Vec<bool>,
}

pub fn survey(points: &[[f64; 3]], volumes: &[f64], weights: Option<&[f64]>, bodies: &[BodyRange]) -> Survey {
    let n = points.len();
    let (mut counts, mut stiffness, mut moment) = (vec![0u32; n], vec![0.0f64; n], vec![0.0f64; n]);
    let mut coded = Vec::new();
    for b in bodies {
        let ns = lattice_classes(b.horizon, b.spacing);
        let on = std::sync::atomic::AtomicBool::new(ns.len() <= WINDOW);
        let grid = Grid::new(points, b.range.clone(), b.horizon);
        let r = b.range.clone();
        counts[r.clone()]
            .par_iter_mut()
            .zip(&mut stiffness[r.clone()])
            .zip(&mut moment[r.clone()])
            .enumerate()
            .for_each(|(local, ((c, k), s))| {
                let mut row: Vec<(u32, f64)> = Vec::new();
                grid.visit(grid.first() + local, |j, r| row.push((j, r)));
                row.sort_unstable_by_key(|e| e.0); // fixed summation order
                *c = row.len() as u32;
                let bv = |j: u32, r: f64| partial_volume(r, b.horizon, b.spacing) * volumes[j as usize];
                let w = |j: u32| weights.map_or(1.0, |w| w[j as usize]);
                *k = row.iter().map(|&(j, r)| bv(j, r) * w(j) / r).sum();
                *s = row.iter().map(|&(j, r)| bv(j, r) * r).sum();
                if row.iter().any(|&(_, r)| class_of(r, b.spacing, &ns).is_none()) {
                    on.store(false, std::sync::atomic::Ordering::Relaxed);
                }
            });
        coded.push(on.into_inner());
    }
    Survey { counts, stiffness, moment, coded }
}

/// Each block of `BLOCK` particles' alive groups (`Families::alive` split by `group_start`), as
/// disjoint slices for passes that update the alive bits block by block in parallel.
pub fn alive_blocks<'a>(alive: &'a mut [u8], group_start: &[u32]) -> Vec<&'a mut [u8]> {
    let n = group_start.len() - 1;
    let lens =
        (0..n.div_ceil(BLOCK)).map(|b| (group_start[((b + 1) * BLOCK).min(n)] - group_start[b * BLOCK]) as usize);
    split_mut(alive, lens)
}

/// The loop of the passes that give back, after the kernels, bonds they broke (material/crushing.rs,
/// material/confinement.rs): each bond of a particle `rows` picks that broke since `before` (the
/// alive bits before the force pass) is restored where `keep(i, j, r, l)` holds, with `r = |y_j − y_i|`
/// now and `l` its reference length. Blocks in parallel; a bond's two slots see the same r and l.
pub fn restore_broken(
    fam: &mut Families,
    cur: &[Rec],
    before: &[u8],
    rows: impl Fn(usize) -> bool + Sync,
    keep: impl Fn(usize, usize, f64, f64) -> bool + Sync,
) {
    let (nbr, gs, n) = (&fam.nbr, &fam.group_start, cur.len());
    // field by field: the alive bits are borrowed apart
    let lengths = BondLengths { class: &fam.class, table: &fam.lengths, len: &fam.len };
    alive_blocks(&mut fam.alive, gs).into_par_iter().enumerate().for_each(|(blk, alive)| {
        let base = gs[blk * BLOCK] as usize;
        for i in (blk * BLOCK..((blk + 1) * BLOCK).min(n)).filter(|&i| rows(i)) {
            let yi = cur[i];
            for g in gs[i] as usize..gs[i + 1] as usize {
                let gone = before[g] & !alive[g - base];
                for lane in (0..GROUP).filter(|lane| gone >> lane & 1 == 1) {
                    let slot = g * GROUP + lane;
                    let j = nbr[slot] as usize;
                    let d = [cur[j][0] - yi[0], cur[j][1] - yi[1], cur[j][2] - yi[2]];
                    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    if keep(i, j, r, lengths.get(slot)) {
                        alive[g - base] |= 1 << lane;
                    }
                }
            }
        }
    });
}

/// Split `data` into consecutive mutable pieces of the given lengths.
pub fn split_mut<T>(mut data: &mut [T], lens: impl Iterator<Item = usize>) -> Vec<&mut [T]> {
    let mut out = Vec::new();
    for l in lens {
        let (a, b) = std::mem::take(&mut data).split_at_mut(l);
        out.push(a);
        data = b;
    }
    out
}

impl Families {
    /// Build the families of all bodies from a survey's neighbour `counts` and the bodies it found
    /// `coded` (on their lattices). Particles of each body must be contiguous.
    pub fn build(points: &[[f64; 3]], counts: &[u32], coded: &[bool], bodies: &[BodyRange]) -> Families {
        let n = points.len();
        let mut group_start = vec![0u32; n + 1];
        let mut bonds = 0u64;
        for i in 0..n {
            bonds += counts[i] as u64;
            group_start[i + 1] = group_start[i] + (counts[i] as usize).div_ceil(GROUP) as u32;
        }
        // each body's class window: bodies of the same spacing and horizon share one
        let mut lengths: Vec<f64> = Vec::new();
        let mut keys: Vec<(u64, u64)> = Vec::new();
        let windows: Vec<Option<(u8, Vec<u32>)>> = bodies
            .iter()
            .zip(coded)
            .map(|(b, &coded)| {
                if !coded {
                    return None;
                }
                let ns = lattice_classes(b.horizon, b.spacing);
                let key = (b.spacing.to_bits(), b.horizon.to_bits());
                let w = match keys.iter().position(|k| *k == key) {
                    Some(w) => w,
                    None if ns.len() <= WINDOW && (keys.len() + 1) * WINDOW <= UNCODED as usize => {
                        keys.push(key);
                        lengths.extend((0..WINDOW).map(|k| ns.get(k).map_or(1.0, |&n| b.spacing * (n as f64).sqrt())));
                        keys.len() - 1
                    }
                    None => return None,
                };
                Some(((w * WINDOW) as u8, ns))
            })
            .collect();
        let slots = group_start[n] as usize * GROUP;
        let mut nbr = vec![0u32; slots];
        let mut class = vec![UNCODED; slots];
        // per-bond lengths only where a body is off its lattice (then for every slot)
        let keep = windows.iter().any(|w| w.is_none());
        let mut len = vec![1.0f32; if keep { slots } else { 0 }];
        let mut alive = vec![0u8; group_start[n] as usize];
        let nblocks = n.div_ceil(BLOCK);
        let block_slots = |blk: usize| {
            let a = blk * BLOCK;
            let b = ((blk + 1) * BLOCK).min(n);
            (group_start[b] - group_start[a]) as usize * GROUP
        };
        let grids: Vec<Grid> = bodies.iter().map(|b| Grid::new(points, b.range.clone(), b.horizon)).collect();
        let body_of = |i: usize| bodies.iter().position(|b| b.range.contains(&i)).unwrap();
        let nbr_blocks = split_mut(&mut nbr, (0..nblocks).map(block_slots));
        let class_blocks = split_mut(&mut class, (0..nblocks).map(block_slots));
        let len_blocks = split_mut(&mut len, (0..nblocks).map(|b| if keep { block_slots(b) } else { 0 }));
        let alive_blocks = split_mut(&mut alive, (0..nblocks).map(|b| block_slots(b) / GROUP));
        nbr_blocks.into_par_iter().zip(class_blocks).zip(len_blocks).zip(alive_blocks).enumerate().for_each(
            |(blk, (((nb, cl), ln), al))| {
                let base = group_start[blk * BLOCK] as usize;
                let mut row: Vec<(u32, f64)> = Vec::new();
                for i in blk * BLOCK..((blk + 1) * BLOCK).min(n) {
                    let b = body_of(i);
                    row.clear();
                    grids[b].visit(i, |j, r| row.push((j, r)));
                    row.sort_unstable_by_key(|e| e.0);
                    let g0 = group_start[i] as usize - base;
                    let g1 = group_start[i + 1] as usize - base;
                    let (first, ns) = windows[b].as_ref().map_or((UNCODED, &[][..]), |(w, ns)| (*w, &ns[..]));
                    for s in 0..(g1 - g0) * GROUP {
                        let slot = g0 * GROUP + s;
                        if let Some(&(j, r)) = row.get(s) {
                            nb[slot] = j;
                            al[slot / GROUP] |= 1 << (slot % GROUP);
                            if keep {
                                ln[slot] = r as f32;
                            }
                            if first != UNCODED {
                                // the survey found this bond on the lattice, by the same distance
                                let k =
                                    class_of(r, bodies[b].spacing, ns).expect("a coded body's bond off its lattice");
                                cl[slot] = first + k as u8;
                            }
                        } else {
                            nb[slot] = i as u32;
                            cl[slot] = first;
                        }
                    }
                }
            },
        );
        Families { group_start, nbr, class, lengths, len, alive, bonds }
    }

    /// The reference length |ξ| of the bond in `slot`.
    #[inline(always)]
    pub fn length(&self, slot: usize) -> f64 {
        self.bond_lengths().get(slot)
    }

    /// The reference lengths, borrowed apart from the alive bits.
    #[inline(always)]
    pub fn bond_lengths(&self) -> BondLengths<'_> {
        BondLengths { class: &self.class, table: &self.lengths, len: &self.len }
    }

    pub fn groups(&self, i: usize) -> std::ops::Range<usize> {
        self.group_start[i] as usize..self.group_start[i + 1] as usize
    }

    /// Calls `f(slot, j)` for every real (non-padding) bond of particle i, alive or not.
    #[inline]
    pub fn each_bond(&self, i: usize, mut f: impl FnMut(usize, usize)) {
        for g in self.groups(i) {
            for lane in 0..GROUP {
                let slot = g * GROUP + lane;
                let j = self.nbr[slot] as usize;
                if j != i {
                    f(slot, j);
                }
            }
        }
    }

    /// The number of real (non-padding) bonds of particle i.
    pub fn real_len(&self, i: usize) -> usize {
        let g = self.groups(i);
        let row = &self.nbr[g.start * GROUP..g.end * GROUP];
        row.len() - row.iter().rev().take(GROUP).take_while(|&&k| k as usize == i).count()
    }

    /// The slot of bond (i, j), if j is in i's family (rows are sorted by j, padding at the end).
    pub fn slot_of(&self, i: usize, j: usize) -> Option<usize> {
        self.slot_among(i, self.real_len(i), j)
    }

    /// `slot_of` for a caller that already knows `real = real_len(i)`.
    pub fn slot_among(&self, i: usize, real: usize, j: usize) -> Option<usize> {
        let start = self.group_start[i] as usize * GROUP;
        self.nbr[start..start + real].binary_search(&(j as u32)).ok().map(|k| start + k)
    }

    #[inline(always)]
    pub fn is_alive(&self, slot: usize) -> bool {
        self.alive[slot / GROUP] >> (slot % GROUP) & 1 == 1
    }

    /// Number of bonds still alive.
    pub fn alive_bonds(&self) -> u64 {
        self.alive.iter().map(|m| m.count_ones() as u64).sum()
    }

    /// Bytes held by the families.
    pub fn bytes(&self) -> usize {
        self.group_start.capacity() * 4
            + self.nbr.capacity() * 4
            + self.class.capacity()
            + self.lengths.capacity() * 8
            + self.len.capacity() * 4
            + self.alive.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::lattice::lattice;
    use crate::geometry::shape::Shape;

    #[test]
    fn bulk_particle_has_122_neighbours() {
        let dx = 1.0;
        let pts = lattice(&Shape::Box { min: [0.0; 3], max: [9.0; 3] }, dx);
        let bodies = [BodyRange { range: 0..pts.len(), horizon: 3.015 * dx, spacing: dx }];
        let sv = survey(&pts, &vec![1.0; pts.len()], None, &bodies);
        let fam = Families::build(&pts, &sv.counts, &sv.coded, &bodies);
        let centre = pts.iter().position(|p| *p == [4.5, 4.5, 4.5]).unwrap();
        let g = fam.groups(centre);
        let real: u32 = fam.alive[g.clone()].iter().map(|m| m.count_ones()).sum();
        assert_eq!(real, 122);
        assert_eq!(g.len(), 16);
        // families are symmetric
        for i in 0..pts.len() {
            for s in fam.groups(i).start * GROUP..fam.groups(i).end * GROUP {
                if fam.alive[s / GROUP] >> (s % GROUP) & 1 == 1 {
                    let j = fam.nbr[s] as usize;
                    let back = (fam.groups(j).start * GROUP..fam.groups(j).end * GROUP)
                        .any(|t| fam.nbr[t] as usize == i && fam.alive[t / GROUP] >> (t % GROUP) & 1 == 1);
                    assert!(back);
                }
            }
        }
        assert_eq!(fam.alive_bonds(), fam.bonds);
    }

    #[test]
    fn bodies_do_not_bond_to_each_other() {
        let mut pts = lattice(&Shape::Box { min: [0.0; 3], max: [4.0; 3] }, 1.0);
        let n0 = pts.len();
        pts.extend(lattice(&Shape::Box { min: [4.0, 0.0, 0.0], max: [8.0, 4.0, 4.0] }, 1.0));
        let bodies = [
            BodyRange { range: 0..n0, horizon: 3.015, spacing: 1.0 },
            BodyRange { range: n0..pts.len(), horizon: 3.015, spacing: 1.0 },
        ];
        let sv = survey(&pts, &vec![1.0; pts.len()], None, &bodies);
        let fam = Families::build(&pts, &sv.counts, &sv.coded, &bodies);
        for i in 0..n0 {
            for s in fam.groups(i).start * GROUP..fam.groups(i).end * GROUP {
                assert!((fam.nbr[s] as usize) < n0);
            }
        }
    }

    #[test]
    fn lattice_classes_of_the_usual_horizons() {
        // a² + b² + c² ≤ 9.09: every n but 7 (not a sum of three squares)
        assert_eq!(lattice_classes(3.015, 1.0), vec![1, 2, 3, 4, 5, 6, 8, 9]);
        assert_eq!(lattice_classes(1.5, 2.0), Vec::<u32>::new());
        assert_eq!(lattice_classes(4.015e-3, 1e-3), vec![1, 2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 13, 14, 16]);
    }

    /// A lattice body is coded, a jittered one keeps f32 lengths, and `length` is the reference
    /// distance of every bond either way.
    #[test]
    fn coded_and_uncoded_lengths() {
        let dx = 1e-3;
        let mut pts = lattice(&Shape::Box { min: [0.0; 3], max: [6.0 * dx; 3] }, dx);
        let n0 = pts.len();
        let mut other = lattice(&Shape::Box { min: [0.1, 0.0, 0.0], max: [0.1 + 6.0 * dx, 6.0 * dx, 6.0 * dx] }, dx);
        for (k, p) in other.iter_mut().enumerate() {
            p[0] += 0.01 * dx * ((k * 7919 % 13) as f64 / 13.0 - 0.5);
        }
        pts.extend(other);
        let all = [BodyRange { range: 0..n0, horizon: 3.015 * dx, spacing: dx }];
        let both = [all[0].clone(), BodyRange { range: n0..pts.len(), horizon: 3.015 * dx, spacing: dx }];
        let distance = |i: usize, j: usize| ((0..3).map(|k| (pts[j][k] - pts[i][k]).powi(2)).sum::<f64>()).sqrt();
        for (bodies, coded) in [(&all[..], true), (&both[..], false)] {
            let pts = &pts[..bodies.last().unwrap().range.end];
            let sv = survey(pts, &vec![1.0; pts.len()], None, bodies);
            assert_eq!(sv.coded, [true, false][..bodies.len()]);
            let fam = Families::build(pts, &sv.counts, &sv.coded, bodies);
            assert_eq!(fam.len.is_empty(), coded);
            for i in 0..bodies.last().unwrap().range.end {
                let first_body = i < n0;
                assert_eq!(fam.bond_lengths().window(fam.groups(i)).is_some(), first_body);
                fam.each_bond(i, |slot, j| {
                    let (l, r) = (fam.length(slot), distance(i, j));
                    let tol = if first_body { 1e-14 } else { 1e-7 };
                    assert!((l - r).abs() <= tol * r, "{i}-{j}: {l} vs {r}");
                    assert_eq!(fam.class[slot] == UNCODED, !first_body);
                });
            }
        }
    }

    #[test]
    fn partial_volume_factor() {
        assert_eq!(partial_volume(2.0, 3.015, 1.0), 1.0);
        assert!((partial_volume(3.0, 3.015, 1.0) - 0.515).abs() < 1e-12);
        assert!((partial_volume(2.828, 3.015, 1.0) - 0.687).abs() < 1e-12);
    }
}
