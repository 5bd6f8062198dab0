//! The AVX-512 LPS kernels: the dilatation row and the force rows, eight neighbours at a time,
//! gathering `[P_j, B_j]` beside the neighbour's record. Same formulas as `lps.rs`; a coded row's
//! lengths and `β ω` by length class as in `pmb.rs`.

#![cfg(target_arch = "x86_64")]

use super::lanes::{
    gather8, gather8_pairs, inv_sqrt, lengths8, recip, stretch_broken, transpose_indices, window16, Classes,
};
use crate::discretization::neighbors::{BondLengths, Families, GROUP};
use crate::discretization::record::Rec;
use crate::material::{BondParams, Inputs, Model};
use std::arch::x86_64::*;

/// Per-particle constants broadcast into registers.
struct Consts {
    inv_dx: __m512d,
    outer: __m512d,
    horizon: __m512d,
    inverse_length: bool,
}

#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn consts(p: &BondParams) -> Consts {
    Consts {
        inv_dx: _mm512_set1_pd(1.0 / p.spacing),
        outer: _mm512_set1_pd(p.horizon + 0.5 * p.spacing),
        horizon: _mm512_set1_pd(p.horizon),
        inverse_length: p.inverse_length,
    }
}

/// β ω for eight bond lengths (ω = 1 or δ/|ξ|, with `il` = 1/|ξ|).
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn beta_omega(k: &Consts, l: __m512d, il: __m512d) -> __m512d {
    let beta = _mm512_min_pd(
        _mm512_max_pd(_mm512_mul_pd(_mm512_sub_pd(k.outer, l), k.inv_dx), _mm512_setzero_pd()),
        _mm512_set1_pd(1.0),
    );
    if k.inverse_length {
        _mm512_mul_pd(beta, _mm512_mul_pd(k.horizon, il))
    } else {
        beta
    }
}

/// A row's classes where its body is coded: lengths and `β ω`.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn classes(k: &Consts, lens: &BondLengths, groups: std::ops::Range<usize>) -> Option<Classes> {
    let (lo, hi) = window16(lens, groups)?;
    let one = _mm512_set1_pd(1.0);
    let k = (beta_omega(k, lo, _mm512_div_pd(one, lo)), beta_omega(k, hi, _mm512_div_pd(one, hi)));
    Some(Classes { l: (lo, hi), k })
}

/// The lengths and `β ω` of the eight bonds from `slot`.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn bonds(k: &Consts, cl: &Option<Classes>, lens: &BondLengths, slot: usize) -> (__m512d, __m512d) {
    match cl {
        Some(cl) => cl.at(lens, slot),
        None => {
            let l = lengths8(lens, slot);
            (l, beta_omega(k, l, recip(l)))
        }
    }
}

/// `Σ_j ω |ξ| e β V_j` of particle i over its living bonds (θ_i = 3 · this / m_i).
///
/// # Safety
/// AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn theta_sum(i: usize, cur: &[Rec], fam: &Families, p: &BondParams) -> f64 {
    let k = consts(p);
    let c = cur.as_ptr() as *const f64;
    let xi = cur[i];
    let (px, py, pz) = (_mm512_set1_pd(xi[0]), _mm512_set1_pd(xi[1]), _mm512_set1_pd(xi[2]));
    let tr = transpose_indices();
    let mut acc = _mm512_setzero_pd();
    let lens = fam.bond_lengths();
    let cl = classes(&k, &lens, fam.groups(i));
    for g in fam.groups(i) {
        let m = fam.alive[g];
        if m == 0 {
            continue;
        }
        let slot = g * GROUP;
        let (qx, qy, qz, vj) = gather8(c, fam.nbr.as_ptr().add(slot), tr);
        let (dx, dy, dz) = (_mm512_sub_pd(qx, px), _mm512_sub_pd(qy, py), _mm512_sub_pd(qz, pz));
        let r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
        let r = _mm512_mul_pd(r2, inv_sqrt(r2));
        let (l, bo) = bonds(&k, &cl, &lens, slot);
        let term = _mm512_mul_pd(_mm512_mul_pd(bo, vj), _mm512_mul_pd(l, _mm512_sub_pd(r, l)));
        acc = _mm512_mask_add_pd(acc, m, acc, term);
    }
    _mm512_reduce_add_pd(acc)
}

/// LPS force rows over one block (PMB rows of a straddling block go to the PMB kernel).
///
/// # Safety
/// AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn block_avx512(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    let pb = inp.lps.expect("LPS factors");
    let pbp = pb.as_ptr() as *const f64;
    let cur = inp.cur.as_ptr() as *const f64;
    let tr = transpose_indices();
    for k in 0..fblk.len() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let (g0, g1) = (gs[i] as usize - base, gs[i + 1] as usize - base);
        if p.model != Model::Lps {
            super::pmb::block_avx512(inp, i, &mut alive[g0..g1], &mut fblk[k..=k]);
            continue;
        }
        let kc = consts(p);
        let xi = inp.cur[i];
        let (px, py, pz) = (_mm512_set1_pd(xi[0]), _mm512_set1_pd(xi[1]), _mm512_set1_pd(xi[2]));
        let (pi, bi) = (_mm512_set1_pd(pb[i][0]), _mm512_set1_pd(pb[i][1]));
        let (s0, s0c) = (_mm512_set1_pd(p.failure.s0), _mm512_set1_pd(-p.failure.s0c));
        let compressive = p.failure.compressive();
        let energy = p.failure.energy();
        let wc2 = _mm512_set1_pd(2.0 * p.failure.wc);
        let zero = _mm512_setzero_pd();
        let (mut fx, mut fy, mut fz) = (zero, zero, zero);
        let cl = classes(&kc, &inp.lengths, gs[i] as usize..gs[i + 1] as usize);
        for g in gs[i] as usize..gs[i + 1] as usize {
            let m = alive[g - base];
            if m == 0 {
                continue;
            }
            let slot = g * GROUP;
            let idx = inp.nbr.as_ptr().add(slot);
            let (qx, qy, qz, vj) = gather8(cur, idx, tr);
            let (pj, bj) = gather8_pairs(pbp, idx);
            let (dx, dy, dz) = (_mm512_sub_pd(qx, px), _mm512_sub_pd(qy, py), _mm512_sub_pd(qz, pz));
            let r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
            let y = inv_sqrt(r2);
            let r = _mm512_mul_pd(r2, y);
            let (l, bo) = bonds(&kc, &cl, &inp.lengths, slot);
            let e = _mm512_sub_pd(r, l);
            let t = _mm512_fmadd_pd(e, _mm512_add_pd(bi, bj), _mm512_mul_pd(l, _mm512_add_pd(pi, pj)));
            let w = _mm512_maskz_mul_pd(m, _mm512_mul_pd(t, _mm512_mul_pd(bo, vj)), y);
            fx = _mm512_fmadd_pd(w, dx, fx);
            fy = _mm512_fmadd_pd(w, dy, fy);
            fz = _mm512_fmadd_pd(w, dz, fz);
            let mut broke = stretch_broken(m, e, l, s0, s0c, compressive);
            if energy {
                // ½ ω (t_ij + t_ji) e > w_c, for stretched bonds (t here is without ω, which `bo` holds)
                let omega = if kc.inverse_length { _mm512_div_pd(kc.horizon, l) } else { _mm512_set1_pd(1.0) };
                let pos = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(m, e, zero);
                broke |= _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(pos, _mm512_mul_pd(_mm512_mul_pd(omega, t), e), wc2);
            }
            alive[g - base] = m & !broke;
        }
        fblk[k] = [_mm512_reduce_add_pd(fx), _mm512_reduce_add_pd(fy), _mm512_reduce_add_pd(fz)];
    }
}
