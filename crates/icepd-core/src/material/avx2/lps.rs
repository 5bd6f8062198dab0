//! The AVX2 LPS kernels, for processors without AVX-512: the dilatation row and the force rows,
//! each group of eight neighbours as two halves of four, gathering `[P_j, B_j]` beside the
//! neighbour's record. Exact square roots and divisions, so stretches and broken bonds are those of
//! `lps.rs` (same formulas; only the sums' order differs).

#![cfg(target_arch = "x86_64")]

use super::lanes::{bits, bonds4, gather4_pairs, lane_mask, lengths4, reduce_add, stretch_broken};
use crate::discretization::neighbors::{Families, GROUP};
use crate::discretization::record::Rec;
use crate::material::{BondParams, Inputs, Model};
use std::arch::x86_64::*;

/// Per-particle constants broadcast into registers.
struct Consts {
    inv_dx: __m256d,
    outer: __m256d,
    horizon: __m256d,
    inverse_length: bool,
}

#[inline]
#[target_feature(enable = "avx2")]
unsafe fn consts(p: &BondParams) -> Consts {
    Consts {
        inv_dx: _mm256_set1_pd(1.0 / p.spacing),
        outer: _mm256_set1_pd(p.horizon + 0.5 * p.spacing),
        horizon: _mm256_set1_pd(p.horizon),
        inverse_length: p.inverse_length,
    }
}

/// β and ω for four bond lengths (ω = 1 or δ/|ξ|).
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn beta_omega(k: &Consts, l: __m256d) -> (__m256d, __m256d) {
    let beta = _mm256_min_pd(
        _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(k.outer, l), k.inv_dx), _mm256_setzero_pd()),
        _mm256_set1_pd(1.0),
    );
    let omega = if k.inverse_length { _mm256_div_pd(k.horizon, l) } else { _mm256_set1_pd(1.0) };
    (beta, omega)
}

/// `Σ_j ω |ξ| e β V_j` of particle i over its living bonds (θ_i = 3 · this / m_i).
///
/// # Safety
/// AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn theta_sum(i: usize, cur: &[Rec], fam: &Families, p: &BondParams) -> f64 {
    let k = consts(p);
    let c = cur.as_ptr() as *const f64;
    let xi = cur[i];
    let pos = (_mm256_set1_pd(xi[0]), _mm256_set1_pd(xi[1]), _mm256_set1_pd(xi[2]));
    let mut acc = _mm256_setzero_pd();
    let lens = fam.bond_lengths();
    let coded = lens.window(fam.groups(i)).is_some();
    for g in fam.groups(i) {
        let m = fam.alive[g];
        for h in 0..GROUP / 4 {
            let mh = m >> (4 * h) & 15;
            if mh == 0 {
                continue;
            }
            let slot = g * GROUP + 4 * h;
            let (_, r, vj) = bonds4(c, fam.nbr.as_ptr().add(slot), pos);
            let l = lengths4(&lens, slot, coded);
            let (beta, omega) = beta_omega(&k, l);
            let term =
                _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(omega, l), _mm256_sub_pd(r, l)), _mm256_mul_pd(beta, vj));
            acc = _mm256_add_pd(acc, _mm256_and_pd(lane_mask(mh), term));
        }
    }
    reduce_add(acc)
}

/// LPS force rows over one block (PMB rows of a straddling block go to the AVX2 PMB kernel).
///
/// # Safety
/// AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn block_avx2(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    let pb = inp.lps.expect("LPS factors");
    let pbp = pb.as_ptr() as *const f64;
    let cur = inp.cur.as_ptr() as *const f64;
    for k in 0..fblk.len() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let (g0, g1) = (gs[i] as usize - base, gs[i + 1] as usize - base);
        if p.model != Model::Lps {
            super::pmb::block_avx2(inp, i, &mut alive[g0..g1], &mut fblk[k..=k]);
            continue;
        }
        let kc = consts(p);
        let xi = inp.cur[i];
        let pos = (_mm256_set1_pd(xi[0]), _mm256_set1_pd(xi[1]), _mm256_set1_pd(xi[2]));
        let (pi, bi) = (_mm256_set1_pd(pb[i][0]), _mm256_set1_pd(pb[i][1]));
        let (s0, s0c) = (_mm256_set1_pd(p.failure.s0), _mm256_set1_pd(-p.failure.s0c));
        let compressive = p.failure.compressive();
        let energy = p.failure.energy();
        let (half, wc, zero) = (_mm256_set1_pd(0.5), _mm256_set1_pd(p.failure.wc), _mm256_setzero_pd());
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
                let idx = inp.nbr.as_ptr().add(slot);
                let ([dx, dy, dz], r, vj) = bonds4(cur, idx, pos);
                let l = lengths4(&inp.lengths, slot, coded);
                let (pj, bj) = gather4_pairs(pbp, idx);
                let e = _mm256_sub_pd(r, l);
                let (beta, omega) = beta_omega(&kc, l);
                // t = ω (|ξ| (P_i + P_j) + e (B_i + B_j)), unfused as in lps.rs
                let sum =
                    _mm256_add_pd(_mm256_mul_pd(l, _mm256_add_pd(pi, pj)), _mm256_mul_pd(e, _mm256_add_pd(bi, bj)));
                let t = _mm256_mul_pd(omega, sum);
                let w = _mm256_and_pd(live, _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(t, beta), vj), r));
                fx = _mm256_fmadd_pd(w, dx, fx);
                fy = _mm256_fmadd_pd(w, dy, fy);
                fz = _mm256_fmadd_pd(w, dz, fz);
                let mut b = stretch_broken(e, l, s0, s0c, compressive);
                if energy {
                    // ½ (t_ij + t_ji) e > w_c, for stretched bonds
                    let big = _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_mul_pd(_mm256_mul_pd(half, t), e), wc);
                    b = _mm256_or_pd(b, _mm256_and_pd(big, _mm256_cmp_pd::<_CMP_GT_OQ>(e, zero)));
                }
                broke |= (bits(_mm256_and_pd(b, live)) & mh) << (4 * h);
            }
            alive[g - base] = m & !broke;
        }
        fblk[k] = [reduce_add(fx), reduce_add(fy), reduce_add(fz)];
    }
}
