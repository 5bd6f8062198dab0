//! AVX-512 building blocks shared by the SIMD kernels: eight neighbour records gathered by
//! contiguous 32-byte loads and an in-register transpose (docs/performance.md, "Design notes" item 2), and
//! reciprocals refined by Newton steps.

#![cfg(target_arch = "x86_64")]

use crate::discretization::neighbors::BondLengths;
use std::arch::x86_64::*;

/// The sixteen lengths of a row's class window (neighbors.rs) in two registers, or `None` where the
/// row's body keeps per-bond lengths.
///
/// # Safety
/// AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn window16(lens: &BondLengths, groups: std::ops::Range<usize>) -> Option<(__m512d, __m512d)> {
    let t = lens.table.as_ptr();
    lens.window(groups).map(|w| (_mm512_loadu_pd(t.add(w)), _mm512_loadu_pd(t.add(w + 8))))
}

/// A coded row's sixteen length classes (neighbors.rs): their lengths and the model's force factor
/// of each (a function of the length alone), two registers each, set up once per row.
pub struct Classes {
    pub l: (__m512d, __m512d),
    pub k: (__m512d, __m512d),
}

impl Classes {
    /// The lengths and force factors of the eight bonds from `slot`, one permute each.
    ///
    /// # Safety
    /// AVX-512F; `slot` starts a group of `lens`.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn at(&self, lens: &BondLengths, slot: usize) -> (__m512d, __m512d) {
        let idx = class_indices(lens, slot);
        (_mm512_permutex2var_pd(self.l.0, idx, self.l.1), _mm512_permutex2var_pd(self.k.0, idx, self.k.1))
    }
}

/// The length classes of the eight bonds from `slot`, as permute indices into a row's window (the
/// low four bits count).
///
/// # Safety
/// AVX-512F; `slot` starts a group of `lens`.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn class_indices(lens: &BondLengths, slot: usize) -> __m512i {
    _mm512_cvtepu8_epi64(_mm_loadl_epi64(lens.class.as_ptr().add(slot) as *const __m128i))
}

/// The per-bond f32 reference lengths of the eight bonds from `slot`, for a row of a body that
/// is not coded (a coded row takes its lengths from `Classes::at`).
///
/// # Safety
/// AVX-512F; `slot` starts a group of `lens`, whose `len` is kept.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn lengths8(lens: &BondLengths, slot: usize) -> __m512d {
    _mm512_cvtps_pd(_mm256_loadu_ps(lens.len.as_ptr().add(slot)))
}

/// The two lane-index vectors of the transpose in `gather8`, made once per kernel call.
///
/// # Safety
/// AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn transpose_indices() -> (__m512i, __m512i) {
    (_mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15))
}

/// The records `[x, y, z, w]` of the eight neighbours `idx[0..8]` of `cur` (f64 x 4 per particle),
/// transposed into four vectors (x, y, z, w); `(lo, hi)` from `transpose_indices`.
///
/// # Safety
/// AVX-512F; `idx` points at 8 valid particle indices of `cur`.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn gather8(
    cur: *const f64,
    idx: *const u32,
    (lo, hi): (__m512i, __m512i),
) -> (__m512d, __m512d, __m512d, __m512d) {
    let rec = |lane: usize| _mm256_loadu_pd(cur.add(4 * *idx.add(lane) as usize));
    let z0 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(0)), rec(4));
    let z1 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(1)), rec(5));
    let z2 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(2)), rec(6));
    let z3 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(3)), rec(7));
    let t0 = _mm512_unpacklo_pd(z0, z1); // x0 x1 z0 z1 x4 x5 z4 z5
    let t1 = _mm512_unpackhi_pd(z0, z1); // y0 y1 w0 w1 y4 y5 w4 w5
    let t2 = _mm512_unpacklo_pd(z2, z3);
    let t3 = _mm512_unpackhi_pd(z2, z3);
    (
        _mm512_permutex2var_pd(t0, lo, t2),
        _mm512_permutex2var_pd(t1, lo, t3),
        _mm512_permutex2var_pd(t0, hi, t2),
        _mm512_permutex2var_pd(t1, hi, t3),
    )
}

/// How many groups ahead `prefetch_group` reaches.
pub const AHEAD: usize = 4;

/// The PMB kernel prefetches only when the particle records exceed this (bytes). Measured side by
/// side, 2 threads: +10–18% on the 195k and 804k blocks (6 and 26 MB of records), −8% on the 51k
/// block (1.6 MB, within L2); the LPS kernels were slower with it on all blocks and do not use it.
pub const PREFETCH_ABOVE: usize = 4 << 20;

/// Prefetches into L1 the per-particle data (`stride` f64 per particle from `base`) of the eight
/// neighbours in group `g + AHEAD` of `nbr`, where there is one: the gathers of a row wait on these
/// scattered loads, not on arithmetic.
///
/// # Safety
/// AVX-512F; `nbr` holds valid particle indices of `base`.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn prefetch_group(base: *const f64, stride: usize, nbr: &[u32], g: usize) {
    let first = (g + AHEAD) * 8;
    if first + 8 <= nbr.len() {
        for &j in nbr.get_unchecked(first..first + 8) {
            _mm_prefetch::<_MM_HINT_T0>(base.add(stride * j as usize) as *const i8);
        }
    }
}

/// The pairs `[a, b]` of the eight particles `idx[0..8]` of `pairs` (f64 x 2 per particle) as two
/// vectors (a, b).
///
/// # Safety
/// AVX-512F; `idx` points at 8 valid particle indices of `pairs`.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn gather8_pairs(pairs: *const f64, idx: *const u32) -> (__m512d, __m512d) {
    // AVX and AVX-512F only (insertf64x2 is AVX-512DQ, which would not inline into these kernels)
    let p = |lane: usize| _mm_loadu_pd(pairs.add(2 * *idx.add(lane) as usize));
    let two = |a: usize| _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p(a)), p(a + 1));
    let lo4 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(two(0)), two(2));
    let hi4 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(two(4)), two(6));
    let ev = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14);
    let od = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
    (_mm512_permutex2var_pd(lo4, ev, hi4), _mm512_permutex2var_pd(lo4, od, hi4))
}

/// The lanes of `m` whose bond extension `e` passes the tensile (`e > s0 l`) or, if `compressive`,
/// the compressive (`e < −s0c l`, with `neg_s0c` = −s0c) critical stretch.
///
/// # Safety
/// AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn stretch_broken(
    m: __mmask8,
    e: __m512d,
    l: __m512d,
    s0: __m512d,
    neg_s0c: __m512d,
    compressive: bool,
) -> __mmask8 {
    let mut broke = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(m, e, _mm512_mul_pd(s0, l));
    if compressive {
        broke |= _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(m, e, _mm512_mul_pd(neg_s0c, l));
    }
    broke
}

/// `1/sqrt(x)` from rsqrt14 and two Newton steps (relative error ~1e-16).
///
/// # Safety
/// AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn inv_sqrt(x: __m512d) -> __m512d {
    let (half, three_half) = (_mm512_set1_pd(0.5), _mm512_set1_pd(1.5));
    let hx = _mm512_mul_pd(half, x);
    let mut y = _mm512_rsqrt14_pd(x);
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(hx, _mm512_mul_pd(y, y), three_half));
    _mm512_mul_pd(y, _mm512_fnmadd_pd(hx, _mm512_mul_pd(y, y), three_half))
}

/// `1/x` from rcp14 and two Newton steps.
///
/// # Safety
/// AVX-512F.
#[inline]
#[target_feature(enable = "avx512f")]
pub unsafe fn recip(x: __m512d) -> __m512d {
    let two = _mm512_set1_pd(2.0);
    let mut y = _mm512_rcp14_pd(x);
    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(x, y, two));
    _mm512_mul_pd(y, _mm512_fnmadd_pd(x, y, two))
}
