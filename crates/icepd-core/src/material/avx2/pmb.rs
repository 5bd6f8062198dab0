//! The AVX2 PMB row kernel, for processors without AVX-512: each group of eight neighbours as two
//! halves of four, records gathered and transposed (avx2/lanes.rs), the bond length from an exact
//! square root and the force factor from an exact division, so its stretches and broken bonds are
//! the portable kernel's (`pmb.rs`, same formulas; only the sums' order differs).

#![cfg(target_arch = "x86_64")]

use super::lanes::{bits, bonds4, lane_mask, lengths4, reduce_add, stretch_broken};
use crate::discretization::neighbors::GROUP;
use crate::material::Inputs;
use std::arch::x86_64::*;

/// # Safety
/// The processor must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn block_avx2(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    let cur = inp.cur.as_ptr() as *const f64;
    for (k, f_out) in fblk.iter_mut().enumerate() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let xi = inp.cur[i];
        let pos = (_mm256_set1_pd(xi[0]), _mm256_set1_pd(xi[1]), _mm256_set1_pd(xi[2]));
        let c = _mm256_set1_pd(p.c);
        let (inv_dx, outer) = (_mm256_set1_pd(1.0 / p.spacing), _mm256_set1_pd(p.horizon + 0.5 * p.spacing));
        let (s0, s0c) = (_mm256_set1_pd(p.failure.s0), _mm256_set1_pd(-p.failure.s0c));
        let compressive = p.failure.compressive();
        let energy = p.failure.energy();
        let (half_c, wc) = (_mm256_set1_pd(0.5 * p.c), _mm256_set1_pd(p.failure.wc));
        let (zero, one) = (_mm256_setzero_pd(), _mm256_set1_pd(1.0));
        let (mut fx, mut fy, mut fz) = (zero, zero, zero);
        let coded = inp.lengths.window(gs[i] as usize..gs[i + 1] as usize).is_some();
        for g in gs[i] as usize..gs[i + 1] as usize {
            let m = alive[g - base];
            if m == 0 {
                continue;
            }
            let mut broke = 0u8;
            for h in 0..GROUP / 4 {
                let mh = m >> (4 * h) & 15;
                if mh == 0 {
                    continue;
                }
                let slot = g * GROUP + 4 * h;
                let live = lane_mask(mh);
                let ([dx, dy, dz], r, vj) = bonds4(cur, inp.nbr.as_ptr().add(slot), pos);
                let l = lengths4(&inp.lengths, slot, coded);
                let e = _mm256_sub_pd(r, l);
                let beta = _mm256_min_pd(_mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(outer, l), inv_dx), zero), one);
                let num = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(c, beta), vj), e);
                // dead lanes (padding self-bonds have r = 0) contribute nothing
                let w = _mm256_and_pd(live, _mm256_div_pd(num, _mm256_mul_pd(l, r)));
                fx = _mm256_fmadd_pd(w, dx, fx);
                fy = _mm256_fmadd_pd(w, dy, fy);
                fz = _mm256_fmadd_pd(w, dz, fz);
                let mut b = stretch_broken(e, l, s0, s0c, compressive);
                if energy {
                    // ½ c e²/l > w_c, for stretched bonds
                    let big =
                        _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(half_c, e), e), l), wc);
                    b = _mm256_or_pd(b, _mm256_and_pd(big, _mm256_cmp_pd::<_CMP_GT_OQ>(e, zero)));
                }
                broke |= (bits(_mm256_and_pd(b, live)) & mh) << (4 * h);
            }
            alive[g - base] = m & !broke;
        }
        let a = inp.scale[i];
        *f_out = [a * reduce_add(fx), a * reduce_add(fy), a * reduce_add(fz)];
    }
}
