//! The AVX-512 PMB row kernel (docs/performance.md, "Design notes" items 2–3): eight neighbours per group, their
//! records gathered and transposed (lanes.rs), those of a later group prefetched when the records
//! outgrow the cache, the alive byte of the group used directly as the lane mask. Same formulas as
//! the portable kernel in `pmb.rs`. A coded row (neighbors.rs) finds each bond's length and force
//! factor `c β/|ξ|` by one permute each from its sixteen classes, set up once per row.

#![cfg(target_arch = "x86_64")]

use super::lanes::{
    gather8, inv_sqrt, lengths8, prefetch_group, recip, stretch_broken, transpose_indices, window16, Classes,
    PREFETCH_ABOVE,
};
use crate::discretization::neighbors::{BondLengths, GROUP};
use crate::material::Inputs;
use std::arch::x86_64::*;

/// The force factor `c β / l` of bonds of reference length `l` (`outer` = δ + Δx/2).
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn factor(c: __m512d, outer: __m512d, inv_dx: __m512d, l: __m512d) -> __m512d {
    let beta = _mm512_min_pd(
        _mm512_max_pd(_mm512_mul_pd(_mm512_sub_pd(outer, l), inv_dx), _mm512_setzero_pd()),
        _mm512_set1_pd(1.0),
    );
    _mm512_mul_pd(_mm512_mul_pd(c, beta), recip(l))
}

/// A row's classes where its body is coded: lengths and force factors.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn classes(
    lens: &BondLengths,
    groups: std::ops::Range<usize>,
    c: __m512d,
    outer: __m512d,
    inv_dx: __m512d,
) -> Option<Classes> {
    let (lo, hi) = window16(lens, groups)?;
    Some(Classes { l: (lo, hi), k: (factor(c, outer, inv_dx, lo), factor(c, outer, inv_dx, hi)) })
}

/// # Safety
/// The processor must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn block_avx512(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    let cur = inp.cur.as_ptr() as *const f64;
    let tr = transpose_indices();
    let fetch = std::mem::size_of_val(inp.cur) > PREFETCH_ABOVE;
    for (k, f_out) in fblk.iter_mut().enumerate() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let xi = inp.cur[i];
        let (px, py, pz) = (_mm512_set1_pd(xi[0]), _mm512_set1_pd(xi[1]), _mm512_set1_pd(xi[2]));
        let c = _mm512_set1_pd(p.c);
        let inv_dx = _mm512_set1_pd(1.0 / p.spacing);
        let outer = _mm512_set1_pd(p.horizon + 0.5 * p.spacing);
        let (s0, s0c) = (_mm512_set1_pd(p.failure.s0), _mm512_set1_pd(-p.failure.s0c));
        let compressive = p.failure.compressive();
        let energy = p.failure.energy();
        let wc2 = _mm512_set1_pd(2.0 * p.failure.wc / p.c);
        let zero = _mm512_setzero_pd();
        let (mut fx, mut fy, mut fz) = (zero, zero, zero);
        let classes = classes(&inp.lengths, gs[i] as usize..gs[i + 1] as usize, c, outer, inv_dx);
        for g in gs[i] as usize..gs[i + 1] as usize {
            let m = alive[g - base];
            if m == 0 {
                continue;
            }
            let slot = g * GROUP;
            if fetch {
                prefetch_group(cur, 4, inp.nbr, g);
            }
            let (qx, qy, qz, vj) = gather8(cur, inp.nbr.as_ptr().add(slot), tr);
            let (dx, dy, dz) = (_mm512_sub_pd(qx, px), _mm512_sub_pd(qy, py), _mm512_sub_pd(qz, pz));
            let r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
            let y = inv_sqrt(r2);
            let r = _mm512_mul_pd(r2, y);
            let (l, k) = match &classes {
                Some(cl) => cl.at(&inp.lengths, slot),
                None => {
                    let l = lengths8(&inp.lengths, slot);
                    (l, factor(c, outer, inv_dx, l))
                }
            };
            let e = _mm512_sub_pd(r, l);
            let w = _mm512_maskz_mul_pd(m, _mm512_mul_pd(k, vj), _mm512_mul_pd(e, y));
            fx = _mm512_fmadd_pd(w, dx, fx);
            fy = _mm512_fmadd_pd(w, dy, fy);
            fz = _mm512_fmadd_pd(w, dz, fz);
            let mut broke = stretch_broken(m, e, l, s0, s0c, compressive);
            if energy {
                // ½ c e²/l > w_c  ⇔  e² > (2 w_c/c) l, for stretched bonds
                let pos = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(m, e, zero);
                broke |= _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(pos, _mm512_mul_pd(e, e), _mm512_mul_pd(wc2, l));
            }
            alive[g - base] = m & !broke;
        }
        let a = inp.scale[i];
        *f_out = [a * _mm512_reduce_add_pd(fx), a * _mm512_reduce_add_pd(fy), a * _mm512_reduce_add_pd(fz)];
    }
}
