//! AVX2 building blocks of the AVX2 kernels (for processors without AVX-512): four neighbour
//! records gathered by contiguous 32-byte loads and an in-register 4 × 4 transpose
//! (docs/performance.md, "Design notes" item 2), and the lane masks of half an alive byte.

#![cfg(target_arch = "x86_64")]

use crate::discretization::neighbors::BondLengths;
use std::arch::x86_64::*;

/// The records `[x, y, z, w]` of the four neighbours `idx[0..4]` of `cur` (f64 x 4 per particle),
/// transposed into four vectors (x, y, z, w).
///
/// # Safety
/// AVX2; `idx` points at 4 valid particle indices of `cur`.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn gather4(cur: *const f64, idx: *const u32) -> (__m256d, __m256d, __m256d, __m256d) {
    let rec = |lane: usize| _mm256_loadu_pd(cur.add(4 * *idx.add(lane) as usize));
    let (r0, r1, r2, r3) = (rec(0), rec(1), rec(2), rec(3));
    let t0 = _mm256_unpacklo_pd(r0, r1); // x0 x1 z0 z1
    let t1 = _mm256_unpackhi_pd(r0, r1); // y0 y1 w0 w1
    let t2 = _mm256_unpacklo_pd(r2, r3); // x2 x3 z2 z3
    let t3 = _mm256_unpackhi_pd(r2, r3); // y2 y3 w2 w3
    (
        _mm256_permute2f128_pd::<0x20>(t0, t2),
        _mm256_permute2f128_pd::<0x20>(t1, t3),
        _mm256_permute2f128_pd::<0x31>(t0, t2),
        _mm256_permute2f128_pd::<0x31>(t1, t3),
    )
}

/// The four bits `bits & 15` as lane masks (all ones where set).
///
/// # Safety
/// AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn lane_mask(bits: u8) -> __m256d {
    let lanes = _mm256_setr_epi64x(1, 2, 4, 8);
    let b = _mm256_and_si256(_mm256_set1_epi64x(bits as i64), lanes);
    _mm256_castsi256_pd(_mm256_cmpeq_epi64(b, lanes))
}

/// The four lanes of `mask` as the low bits of a byte.
///
/// # Safety
/// AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn bits(mask: __m256d) -> u8 {
    _mm256_movemask_pd(mask) as u8
}

/// The sum of the four lanes.
///
/// # Safety
/// AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn reduce_add(v: __m256d) -> f64 {
    let s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
    _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
}

/// The pairs `[a, b]` of the four particles `idx[0..4]` of `pairs` (f64 x 2 per particle) as two
/// vectors (a, b).
///
/// # Safety
/// AVX2; `idx` points at 4 valid particle indices of `pairs`.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn gather4_pairs(pairs: *const f64, idx: *const u32) -> (__m256d, __m256d) {
    let p = |lane: usize| _mm_loadu_pd(pairs.add(2 * *idx.add(lane) as usize));
    // [a0 b0 | a2 b2] and [a1 b1 | a3 b3]: unpacking within the 128-bit halves keeps lane order
    let even = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p(0)), p(2));
    let odd = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(p(1)), p(3));
    (_mm256_unpacklo_pd(even, odd), _mm256_unpackhi_pd(even, odd))
}

/// The differences `y_j − y_i`, the current length and `V_j` of the four bonds whose neighbours
/// start at `nbr`, from particle i at `(px, py, pz)`.
///
/// # Safety
/// AVX2; `nbr` points at 4 valid particle indices of `cur`.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn bonds4(
    cur: *const f64,
    nbr: *const u32,
    (px, py, pz): (__m256d, __m256d, __m256d),
) -> ([__m256d; 3], __m256d, __m256d) {
    let (qx, qy, qz, vj) = gather4(cur, nbr);
    let (dx, dy, dz) = (_mm256_sub_pd(qx, px), _mm256_sub_pd(qy, py), _mm256_sub_pd(qz, pz));
    // no fused multiply-add: the portable kernel's r, e and broken bonds exactly
    let r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    ([dx, dy, dz], _mm256_sqrt_pd(r2), vj)
}

/// The reference lengths of the four bonds from `slot`: their classes' lengths gathered from the
/// table where the row's body is `coded` (neighbors.rs), else the per-bond f32 lengths.
///
/// # Safety
/// AVX2; `slot` is 4 slots into or at the start of a group of `lens`.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn lengths4(lens: &BondLengths, slot: usize, coded: bool) -> __m256d {
    if coded {
        let c = _mm_cvtepu8_epi32(_mm_cvtsi32_si128((lens.class.as_ptr().add(slot) as *const i32).read_unaligned()));
        _mm256_i32gather_pd::<8>(lens.table.as_ptr(), c)
    } else {
        _mm256_cvtps_pd(_mm_loadu_ps(lens.len.as_ptr().add(slot)))
    }
}

/// The lanes whose bond extension `e` passes the tensile (`e > s0 l`) or, if `compressive`, the
/// compressive (`e < −s0c l`, with `neg_s0c` = −s0c) critical stretch.
///
/// # Safety
/// AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn stretch_broken(e: __m256d, l: __m256d, s0: __m256d, neg_s0c: __m256d, compressive: bool) -> __m256d {
    let b = _mm256_cmp_pd::<_CMP_GT_OQ>(e, _mm256_mul_pd(s0, l));
    if compressive {
        _mm256_or_pd(b, _mm256_cmp_pd::<_CMP_LT_OQ>(e, _mm256_mul_pd(neg_s0c, l)))
    } else {
        b
    }
}
