//! The AVX-512 PMB row kernel (performance-notes.md items 2–3): eight neighbours per group, their
//! `[x, y, z, V]` records loaded contiguously and transposed in registers, the alive byte of the
//! group used directly as the lane mask. Same formulas as the portable kernel in `pmb.rs`.

#![cfg(target_arch = "x86_64")]

use super::Inputs;
use crate::neighbors::GROUP;
use std::arch::x86_64::*;

/// # Safety
/// The processor must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn block_avx512(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    let cur = inp.cur.as_ptr() as *const f64;
    let lo_idx = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    let hi_idx = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    for (k, f_out) in fblk.iter_mut().enumerate() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let xi = inp.cur[i];
        let (px, py, pz) = (_mm512_set1_pd(xi[0]), _mm512_set1_pd(xi[1]), _mm512_set1_pd(xi[2]));
        let c = _mm512_set1_pd(p.c);
        let inv_dx = _mm512_set1_pd(1.0 / p.spacing);
        let outer = _mm512_set1_pd(p.horizon + 0.5 * p.spacing);
        let (s0, s0c) = (_mm512_set1_pd(p.s0), _mm512_set1_pd(-p.s0c));
        let compressive = p.s0c.is_finite();
        let (zero, one) = (_mm512_setzero_pd(), _mm512_set1_pd(1.0));
        let (half, three_half, two) = (_mm512_set1_pd(0.5), _mm512_set1_pd(1.5), _mm512_set1_pd(2.0));
        let (mut fx, mut fy, mut fz) = (zero, zero, zero);
        for g in gs[i] as usize..gs[i + 1] as usize {
            let m = alive[g - base];
            if m == 0 {
                continue;
            }
            let slot = g * GROUP;
            let idx = inp.nbr.as_ptr().add(slot);
            let rec = |lane: usize| _mm256_loadu_pd(cur.add(4 * *idx.add(lane) as usize));
            let z0 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(0)), rec(4));
            let z1 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(1)), rec(5));
            let z2 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(2)), rec(6));
            let z3 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(rec(3)), rec(7));
            let t0 = _mm512_unpacklo_pd(z0, z1); // x0 x1 z0 z1 x4 x5 z4 z5
            let t1 = _mm512_unpackhi_pd(z0, z1); // y0 y1 v0 v1 y4 y5 v4 v5
            let t2 = _mm512_unpacklo_pd(z2, z3);
            let t3 = _mm512_unpackhi_pd(z2, z3);
            let dx = _mm512_sub_pd(_mm512_permutex2var_pd(t0, lo_idx, t2), px);
            let dz = _mm512_sub_pd(_mm512_permutex2var_pd(t0, hi_idx, t2), pz);
            let dy = _mm512_sub_pd(_mm512_permutex2var_pd(t1, lo_idx, t3), py);
            let vj = _mm512_permutex2var_pd(t1, hi_idx, t3);
            let r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
            // 1/r from rsqrt14 and two Newton steps (relative error ~1e-16), 1/l likewise from rcp14
            let mut y = _mm512_rsqrt14_pd(r2);
            y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(half, r2), _mm512_mul_pd(y, y), three_half));
            y = _mm512_mul_pd(y, _mm512_fnmadd_pd(_mm512_mul_pd(half, r2), _mm512_mul_pd(y, y), three_half));
            let r = _mm512_mul_pd(r2, y);
            let l = _mm512_cvtps_pd(_mm256_loadu_ps(inp.len.as_ptr().add(slot)));
            let mut il = _mm512_rcp14_pd(l);
            il = _mm512_mul_pd(il, _mm512_fnmadd_pd(l, il, two));
            il = _mm512_mul_pd(il, _mm512_fnmadd_pd(l, il, two));
            let e = _mm512_sub_pd(r, l);
            let beta = _mm512_min_pd(_mm512_max_pd(_mm512_mul_pd(_mm512_sub_pd(outer, l), inv_dx), zero), one);
            let num = _mm512_mul_pd(_mm512_mul_pd(c, beta), _mm512_mul_pd(vj, e));
            let w = _mm512_maskz_mul_pd(m, num, _mm512_mul_pd(il, y));
            fx = _mm512_fmadd_pd(w, dx, fx);
            fy = _mm512_fmadd_pd(w, dy, fy);
            fz = _mm512_fmadd_pd(w, dz, fz);
            let mut broke = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(m, e, _mm512_mul_pd(s0, l));
            if compressive {
                broke |= _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(m, e, _mm512_mul_pd(s0c, l));
            }
            alive[g - base] = m & !broke;
        }
        let a = inp.scale[i];
        *f_out = [a * _mm512_reduce_add_pd(fx), a * _mm512_reduce_add_pd(fy), a * _mm512_reduce_add_pd(fz)];
    }
}
