//! Bending correction of thin bodies (docs/theory.md §6b).
//!
//! A body a few lattice layers thick is too soft in bending: its bonds act as fibres at their
//! midpoints, which lie closer to the mid-surface than the continuum's outer fibres, and its outer
//! layers miss the bonds that would cross the free faces. The correction keeps the kernels: every
//! particle gets a scalar weight and a bond is scaled by the product of its ends' weights, as in the
//! surface correction (surface.rs). A particle in a run of 1 or 2 layers gets one weight that sets
//! the membrane modulus; the bending its bonds lack comes from bending pairs
//! (material/bending_pairs.rs, docs/theory.md §6c). A particle in an n-layer run (3 ≤ n ≤ `MAX_LAYERS`) gets the
//! layer weight `g_k = a (1 + b ζ_k²)` (ζ from −1 to 1 through the thickness) times an in-plane
//! edge factor `(S_plate(n, k)/S_i)^(1/4)`. `a` and `b` are solved so that the n-layer lattice plate,
//! homogenised (per-layer shifts relaxed, `plate_moduli`), has the continuum's membrane and bending
//! moduli under uniaxial stress. The edge factor is the square root of the surface correction's
//! (relative to the plate's own family): a free strip 3 or 4 layers thick and 9-12 wide then has
//! its bending and axial stiffness within 1%, where the full factor makes it 7-10% too stiff and none
//! 5-7% too soft (docs/theory.md §6b).

use crate::discretization::neighbors::partial_volume;
use crate::discretization::surface;
use crate::material::bending_pairs;
use crate::material::pmb::lattice_modulus_ratio;
use std::collections::HashMap;

/// The thickest run (in layers) that the correction solves factors for; thicker runs count as bulk.
pub const MAX_LAYERS: usize = 16;

/// Runs of at most this many layers bend through bending pairs (material/bending_pairs.rs).
pub const PAIR_LAYERS: usize = 2;

/// A family's offsets on the unit lattice with a horizon of `m` spacings: offset, |ξ| and β.
fn offsets(m: f64) -> Vec<([i64; 3], f64, f64)> {
    let r = m.ceil() as i64;
    let mut out = Vec::new();
    for a in -r..=r {
        for b in -r..=r {
            for c in -r..=r {
                let xi = ((a * a + b * b + c * c) as f64).sqrt();
                if xi > 0.0 && xi <= m {
                    out.push(([a, b, c], xi, partial_volume(xi, m, 1.0)));
                }
            }
        }
    }
    out
}

/// Solve `A x = B` in place for a dense symmetric positive definite `A` (n×n, row-major) and `k`
/// right-hand sides (n×k); `B` holds the solution on return.
fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize, k: usize) {
    for col in 0..n {
        let p = (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs())).unwrap();
        if p != col {
            for c in 0..n {
                a.swap(col * n + c, p * n + c);
            }
            for c in 0..k {
                b.swap(col * k + c, p * k + c);
            }
        }
        let d = a[col * n + col];
        for row in col + 1..n {
            let f = a[row * n + col] / d;
            if f == 0.0 {
                continue;
            }
            for c in col..n {
                a[row * n + c] -= f * a[col * n + c];
            }
            for c in 0..k {
                b[row * k + c] -= f * b[col * k + c];
            }
        }
    }
    for col in (0..n).rev() {
        for c in 0..k {
            let mut s = b[col * k + c];
            for j in col + 1..n {
                s -= a[col * n + j] * b[j * k + c];
            }
            b[col * k + c] = s / a[col * n + col];
        }
    }
}

/// Membrane and bending moduli, relative to the bulk lattice's, of an infinite plate of `g.len()`
/// layers (layer weights `g`, a horizon of `m` spacings) under uniaxial in-plane stress. The
/// macroscopic fields are the in-plane strains `[ε_yy, ε_zz]` and curvatures `[κ_yy, κ_zz]`
/// (thickness along x); a bond's stretch is `n·(v_l − v_k)/|ξ| + s_macro` with
/// `s_macro = n_y² ε_yy + n_z² ε_zz − z_mid (n_y² κ_yy + n_z² κ_zz)`, and the per-layer shifts
/// `v_k` minimise the energy (docs/theory.md §6b). Returns `[E_m, E_b, ν_m, ν_b]`.
pub fn plate_moduli(m: f64, g: &[f64]) -> [f64; 4] {
    let n = g.len();
    let c = 12.0 / (std::f64::consts::PI * m.powi(4)) / lattice_modulus_ratio(m);
    let zc = 0.5 * (n as f64 - 1.0);
    let nd = 3 * n;
    // energy = ½ vᵀK v + vᵀB e + ½ eᵀC e over the shifts v (3 per layer) and macro fields e (4)
    let (mut kk, mut bb, mut cc) = (vec![0.0; nd * nd], vec![0.0; nd * 4], [[0.0f64; 4]; 4]);
    for k in 0..n {
        for &([a, b, d], xi, beta) in &offsets(m) {
            let l = k as i64 + a;
            if l < 0 || l >= n as i64 {
                continue;
            }
            let l = l as usize;
            let nv = [a as f64 / xi, b as f64 / xi, d as f64 / xi];
            // ½ · ½ c s² |ξ| β per bond end (V = 1); the factor 2 of the quadratic form cancels one ½
            let w = 0.5 * c * beta * xi * g[k] * g[l];
            let zm = 0.5 * (k + l) as f64 - zc;
            let (yy, zz) = (nv[1] * nv[1], nv[2] * nv[2]);
            let sm = [yy, zz, -zm * yy, -zm * zz];
            let mut t = [0.0f64; 6]; // d s / d v over layer l's then layer k's three shifts
            let mut idx = [0usize; 6];
            for q in 0..3 {
                t[q] = nv[q] / xi;
                idx[q] = 3 * l + q;
                t[3 + q] = -nv[q] / xi;
                idx[3 + q] = 3 * k + q;
            }
            for p in 0..6 {
                for q in 0..6 {
                    kk[idx[p] * nd + idx[q]] += w * t[p] * t[q];
                }
                for e in 0..4 {
                    bb[idx[p] * 4 + e] += w * t[p] * sm[e];
                }
            }
            for e in 0..4 {
                for f in 0..4 {
                    cc[e][f] += w * sm[e] * sm[f];
                }
            }
        }
    }
    // layer 0's shift is fixed (rigid translation); the Schur complement C − Bᵀ K⁻¹ B is the plate's
    let r = nd - 3;
    let mut kr: Vec<f64> = (0..r * r).map(|i| kk[(3 + i / r) * nd + 3 + i % r]).collect();
    let mut x: Vec<f64> = (0..r * 4).map(|i| bb[(3 + i / 4) * 4 + i % 4]).collect();
    let br = x.clone();
    if r > 0 {
        solve_dense(&mut kr, &mut x, r, 4);
    }
    let mut ce = cc;
    for (e, row) in ce.iter_mut().enumerate() {
        for (f, v) in row.iter_mut().enumerate() {
            *v -= (0..r).map(|i| br[i * 4 + e] * x[i * 4 + f]).sum::<f64>();
        }
    }
    let h = n as f64;
    let em = (ce[0][0] - ce[0][1] * ce[0][1] / ce[1][1]) / h;
    let eb = (ce[2][2] - ce[2][3] * ce[2][3] / ce[3][3]) * 12.0 / h.powi(3);
    [em, eb, ce[0][1] / ce[1][1], ce[2][3] / ce[3][3]]
}

/// `a (1 + b ζ_k²)` over n layers.
fn profile(n: usize, a: f64, b: f64) -> Vec<f64> {
    let zc = 0.5 * (n as f64 - 1.0);
    (0..n)
        .map(|k| {
            let z = (k as f64 - zc) / zc;
            a * (1.0 + b * z * z)
        })
        .collect()
}

/// Layer weights of an n-layer run (1 ≤ n ≤ `MAX_LAYERS`): from 3 layers on they give the plate the
/// continuum's membrane and bending moduli (Newton on the logarithms of both, `plate_moduli`); at 1
/// and 2 layers one weight can set the membrane modulus only, and the bending the bonds lack is made
/// up by the bending pairs (material/bending_pairs.rs, docs/theory.md §6c).
pub fn layer_weights(m: f64, n: usize) -> Vec<f64> {
    assert!((1..=MAX_LAYERS).contains(&n), "layer weights are solved for 1..={MAX_LAYERS} layers");
    if n <= PAIR_LAYERS {
        return vec![1.0 / plate_moduli(m, &vec![1.0; n])[0].sqrt(); n];
    }
    let res = |p: [f64; 2]| {
        let r = plate_moduli(m, &profile(n, p[0], p[1]));
        [r[0].ln(), r[1].ln()]
    };
    let mut p = [1.0, 0.5];
    for _ in 0..50 {
        let r = res(p);
        if r[0].abs().max(r[1].abs()) < 1e-12 {
            break;
        }
        let h = 1e-7;
        let ra = res([p[0] + h, p[1]]);
        let rb = res([p[0], p[1] + h]);
        let j = [[(ra[0] - r[0]) / h, (rb[0] - r[0]) / h], [(ra[1] - r[1]) / h, (rb[1] - r[1]) / h]];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let step = [(j[1][1] * r[0] - j[0][1] * r[1]) / det, (j[0][0] * r[1] - j[1][0] * r[0]) / det];
        let mut lam = 1.0;
        let mut q = [p[0] - step[0], p[1] - step[1]];
        while q[0] <= 0.0 || profile(n, q[0], q[1]).iter().any(|&w| w <= 0.0) {
            lam *= 0.5;
            q = [p[0] - lam * step[0], p[1] - lam * step[1]];
        }
        p = q;
    }
    profile(n, p[0], p[1])
}

/// `S = Σ |ξ| β V` of layer k of an ideal n-layer plate (spacing 1), the in-plane reference of the
/// edge factor.
pub fn plate_moment(m: f64, n: usize, k: usize) -> f64 {
    offsets(m)
        .iter()
        .filter(|(o, _, _)| (0..n as i64).contains(&(k as i64 + o[0])))
        .map(|&(_, xi, beta)| xi * beta)
        .sum()
}

/// Per particle of one body: the length of the shortest straight run of particles through it along
/// a lattice axis (capped at `MAX_LAYERS + 1`, "thick") and its place in that run. Points must lie
/// on the body's lattice; `None` if one is off it by more than 1% of the spacing, or if they fill
/// less than 1/64 of their lattice box.
pub fn runs(points: &[[f64; 3]], spacing: f64) -> Option<Vec<(u8, u8)>> {
    Some(runs_every(points, spacing, 1)?.0.into_iter().map(|(n, k, _)| (n, k)).collect())
}

/// A particle's run: its layer count, its place in the run and the lattice axis the run lies along.
pub type Run = (u8, u8, u8);

/// The body's lattice keys (integer coordinates from its lowest corner) and, per particle, its run
/// as in `runs` with the axis the run lies along.
pub fn runs_with_axis(points: &[[f64; 3]], spacing: f64) -> Option<(Vec<[i64; 3]>, Vec<Run>)> {
    let (runs, keys) = runs_every(points, spacing, 1)?;
    Some((keys, runs))
}

/// `runs` of every `stride`-th particle (all particles still make up the lattice), with each run's
/// axis, and the lattice keys of all particles.
fn runs_every(points: &[[f64; 3]], spacing: f64, stride: usize) -> Option<(Vec<Run>, Vec<[i64; 3]>)> {
    let mut lo = [f64::INFINITY; 3];
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
        }
    }
    let mut keys = Vec::with_capacity(points.len());
    for p in points {
        let mut k = [0i64; 3];
        for a in 0..3 {
            let f = (p[a] - lo[a]) / spacing;
            k[a] = f.round() as i64;
            if (f - k[a] as f64).abs() > 0.01 {
                return None;
            }
        }
        keys.push(k);
    }
    let set = Occupancy::new(&keys)?;
    let cap = MAX_LAYERS + 1;
    let walk = |k: [i64; 3], axis: usize, dir: i64| {
        let mut q = k;
        let mut s = 0;
        while s < cap {
            q[axis] += dir;
            if !set.contains(q) {
                break;
            }
            s += 1;
        }
        s
    };
    let runs = keys
        .iter()
        .step_by(stride)
        .map(|&k| {
            let mut best = (cap, 0, 0);
            for axis in 0..3 {
                let back = walk(k, axis, -1);
                let run = (back + 1 + walk(k, axis, 1)).min(cap);
                if run < best.0 {
                    best = (run, back, axis);
                }
            }
            (best.0 as u8, best.1.min(best.0 - 1) as u8, best.2 as u8)
        })
        .collect();
    Some((runs, keys))
}

/// Which cells of a body's lattice box hold a particle: one bit per cell (a box of a few million
/// cells is a few hundred kB, where a hash set of the particles' keys would be tens of MB).
struct Occupancy {
    dims: [i64; 3],
    bits: Vec<u64>,
}

impl Occupancy {
    /// `None` for a lattice box more than 64 times as many cells as particles (not a filled shape).
    fn new(keys: &[[i64; 3]]) -> Option<Self> {
        let mut dims = [0i64; 3];
        for k in keys {
            for a in 0..3 {
                dims[a] = dims[a].max(k[a] + 1);
            }
        }
        let cells = dims.iter().try_fold(1u64, |n, &d| n.checked_mul(d as u64))?;
        if cells > 64 * keys.len().max(1) as u64 {
            return None;
        }
        let mut o = Occupancy { dims, bits: vec![0u64; cells.div_ceil(64) as usize] };
        for &k in keys {
            let c = o.cell(k);
            o.bits[c / 64] |= 1 << (c % 64);
        }
        Some(o)
    }

    fn cell(&self, k: [i64; 3]) -> usize {
        ((k[0] * self.dims[1] + k[1]) * self.dims[2] + k[2]) as usize
    }

    fn contains(&self, k: [i64; 3]) -> bool {
        if (0..3).any(|a| k[a] < 0 || k[a] >= self.dims[a]) {
            return false;
        }
        let c = self.cell(k);
        self.bits[c / 64] >> (c % 64) & 1 == 1
    }
}

/// Whether a thin body's particles in runs of 1-2 layers bend through bending pairs
/// (material/bending_pairs.rs): where the body itself is that thin (`layers`, from the layer count
/// of each particle's run, as `runs` gives them). In a thicker body such runs are the stair steps of
/// a curved or cut edge, and keep the surface correction.
pub fn paired(counts: &[u8]) -> bool {
    let stride = sample_stride(counts.len());
    (1..=PAIR_LAYERS).contains(&median_layers(counts.iter().step_by(stride).copied()))
}

/// Every how many particles `layers` takes one: at most 200,000 of them.
fn sample_stride(n: usize) -> usize {
    n.div_ceil(200_000).max(1)
}

/// The median of layer counts (0 for none).
fn median_layers(counts: impl Iterator<Item = u8>) -> usize {
    let mut n: Vec<u8> = counts.collect();
    n.sort_unstable();
    n.get(n.len() / 2).map_or(0, |&k| k as usize)
}

/// The layers through a body's thinnest dimension: the median over its particles (at most 200,000
/// of them, evenly strided) of the shortest run through each; `MAX_LAYERS + 1` means thicker, 0
/// that the body is not on a lattice.
pub fn layers(points: &[[f64; 3]], spacing: f64) -> usize {
    match runs_every(points, spacing, sample_stride(points.len())) {
        Some((r, _)) => median_layers(r.iter().map(|&(n, _, _)| n)),
        None => 0,
    }
}

/// Membrane and bending moduli (relative to the continuum's, `plate_moduli`) of an n-layer plate
/// with the weights a body's settings give it: none, the surface correction's `sqrt(S_bulk/S)` per
/// layer, or the thin correction's layer weights; `None` for n outside 1..=`MAX_LAYERS`.
pub fn corrected_moduli(m: f64, n: usize, surface_correction: bool, thin: bool) -> Option<[f64; 2]> {
    if !(1..=MAX_LAYERS).contains(&n) {
        return None;
    }
    // the interior of an ideal plate, weighted as the build weights a particle (`Tables`)
    let mut tables = Tables::new(m, 1.0);
    let g: Vec<f64> = (0..n)
        .map(|k| {
            let run = thin.then_some((n as u8, k as u8));
            if thin || surface_correction {
                tables.particle_weight(run, plate_moment(m, n, k))
            } else {
                1.0
            }
        })
        .collect();
    let e = plate_moduli(m, &g);
    let bonds = if n == 1 { 0.0 } else { e[1] };
    // the bending pairs add what the bonds lack, in this uniaxial measure (bending_pairs.rs)
    let pairs = if thin && n <= PAIR_LAYERS { bending_pairs::UNIAXIAL * (1.0 - bonds) } else { 0.0 };
    Some([e[0], bonds + pairs])
}

/// The share of the continuum's bending stiffness that the bonds of an n-layer run with the thin
/// weights lack (`plate_moduli`, uniaxial stress): what the bending pairs make up (1 at one layer).
pub fn missing_bending(m: f64, n: usize) -> f64 {
    if n == 1 {
        return 1.0;
    }
    (1.0 - plate_moduli(m, &layer_weights(m, n))[1]).max(0.0)
}

/// A corrected body's weights: the thin correction's layer weights and plate moments for
/// 1..=`MAX_LAYERS` layers, and the surface correction's bulk moment for the rest.
pub struct Tables {
    m: f64,
    /// Spacing⁴ and the bulk moment `S_bulk` on the body's spacing (surface.rs).
    h4: f64,
    bulk: f64,
    weights: HashMap<usize, Vec<f64>>,
    moments: HashMap<usize, Vec<f64>>,
}

impl Tables {
    /// For a horizon of `m` spacings of `spacing`.
    pub fn new(m: f64, spacing: f64) -> Self {
        let bulk = surface::bulk_moment(m, spacing);
        Tables { m, h4: spacing.powi(4), bulk, weights: HashMap::new(), moments: HashMap::new() }
    }

    /// The weight `sqrt(λ_i)` of a particle with moment `moment` (`S_i`, surface.rs) and, for a thin
    /// body, `run` (its layer count and place, `runs`): the thin correction's where the run has
    /// 1..=`MAX_LAYERS` layers, the surface correction's otherwise.
    pub fn particle_weight(&mut self, run: Option<(u8, u8)>, moment: f64) -> f64 {
        let h4 = self.h4;
        run.and_then(|(n, k)| self.weight(n as usize, k as usize, moment / h4))
            .unwrap_or_else(|| surface::root_factor(self.bulk, moment))
    }

    /// The weight `g_k (S_plate/S_i)^(1/4)` of a particle in an n-layer run at place k with moment
    /// `moment` (spacing⁴ units divided out), or `None` where the run is outside 1..=`MAX_LAYERS`.
    pub fn weight(&mut self, n: usize, k: usize, moment: f64) -> Option<f64> {
        if !(1..=MAX_LAYERS).contains(&n) || moment <= 0.0 {
            return None;
        }
        let m = self.m;
        let g = self.weights.entry(n).or_insert_with(|| layer_weights(m, n))[k];
        let s = self.moments.entry(n).or_insert_with(|| (0..n).map(|k| plate_moment(m, n, k)).collect())[k];
        Some(g * (s / moment).sqrt().sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thick_plate_tends_to_bulk_and_thin_plate_is_soft() {
        // an uncorrected plate's moduli rise toward the bulk's with the layer count (the surface
        // effect is O(1/n)); at 3 layers it bends at half the continuum's stiffness
        let m = 3.015;
        let e3 = plate_moduli(m, &[1.0; 3]);
        let e30 = plate_moduli(m, &[1.0; 30]);
        assert!(e3[1] > 0.45 && e3[1] < 0.55, "{e3:?}");
        assert!(e30[0] > 0.97 && e30[1] > 0.93 && e30[1] < e30[0], "{e30:?}");
    }

    #[test]
    fn layer_weights_restore_both_moduli() {
        for n in [3, 4, 7, MAX_LAYERS] {
            let g = layer_weights(3.015, n);
            let e = plate_moduli(3.015, &g);
            assert!((e[0] - 1.0).abs() < 1e-9 && (e[1] - 1.0).abs() < 1e-9, "{n}: {e:?}");
            assert!(g[0] > g[n / 2], "outer layers carry more: {g:?}");
        }
        // the same solve in an independent numpy implementation: [1.5163, 0.4190, 1.5163]
        let g = layer_weights(3.015, 3);
        assert!((g[0] - 1.5163).abs() < 1e-4 && (g[1] - 0.4190).abs() < 1e-4, "{g:?}");
    }

    #[test]
    fn runs_find_the_thickness() {
        // a 3-thick, 5-wide, 20-long plate: every particle's shortest run is the 3 through x
        let mut pts = Vec::new();
        for i in 0..3 {
            for j in 0..5 {
                for k in 0..20 {
                    pts.push([0.1 + i as f64 * 0.5, j as f64 * 0.5, k as f64 * 0.5]);
                }
            }
        }
        let r = runs(&pts, 0.5).unwrap();
        assert!(r.iter().all(|&(n, _)| n == 3));
        assert_eq!(r[0].1, 0);
        assert_eq!(r[5 * 20].1, 1);
        pts[0][0] += 0.1;
        assert!(runs(&pts, 0.5).is_none());
        // two particles 100 spacings apart do not fill a lattice box
        assert!(runs(&[[0.0; 3], [50.0, 50.0, 0.0]], 0.5).is_none());
        assert_eq!(layers(&[[0.0; 3], [50.0, 50.0, 0.0]], 0.5), 0);
    }
}
