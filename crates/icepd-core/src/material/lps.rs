//! Ordinary state-based linear peridynamic solid (docs/physics.md §5, Silling et al. 2007).
//!
//! Per step: a dilatation pass gives θ_i and two per-particle factors, `P_i = θ_i (3K − 5G)/m_i`
//! and `B_i = 15G/m_i`, so that the scalar force states of a bond add up to
//! `t_ij + t_ji = ω (|ξ| (P_i + P_j) + e (B_i + B_j))` (with `e^d = e − θ|ξ|/3` expanded); the force
//! pass then gathers `[P_j, B_j]` beside the neighbour's position.

use super::{BondParams, Inputs, Model};
use crate::discretization::neighbors::{partial_volume, Families, BLOCK, GROUP};
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// Influence function ω(|ξ|): 1, or δ/|ξ|.
#[inline(always)]
pub fn influence(p: &BondParams, l: f64) -> f64 {
    if p.inverse_length {
        p.horizon / l
    } else {
        1.0
    }
}

/// 3-D critical stretch from fracture energy (docs/physics.md §5, Madenci & Oterkus 2014):
/// `s_c = sqrt(G0 / ((3G + (3/4)⁴ (K − 5G/3)) δ))`; equal to PMB's `sqrt(5G0/(9Kδ))` at ν = 1/4.
pub fn critical_stretch(fracture_energy: f64, bulk: f64, shear: f64, horizon: f64) -> f64 {
    (fracture_energy / ((3.0 * shear + 0.75f64.powi(4) * (bulk - 5.0 * shear / 3.0)) * horizon)).sqrt()
}

/// Shear modulus, per unit input G, that the deviatoric term of a bulk particle of a simple cubic
/// lattice gives for deviatoric strains along the lattice axes (docs/theory.md §8): with
/// `M4 = ⟨n_x⁴⟩` and `M22 = ⟨n_x² n_y²⟩` weighted by `ω |ξ|² β V`, it is `(M4 − M22)/(2/15)`
/// (1 for an isotropic family; the orientation average over all shears is exactly 1).
pub fn lattice_shear_ratio(m: f64, inverse_length: bool) -> f64 {
    let r = m.ceil() as i64;
    let (mut w, mut m4, mut m22) = (0.0, 0.0, 0.0);
    for a in -r..=r {
        for b in -r..=r {
            for c in -r..=r {
                let xi = ((a * a + b * b + c * c) as f64).sqrt();
                if xi == 0.0 || xi > m {
                    continue;
                }
                let om = if inverse_length { m / xi } else { 1.0 };
                let wt = om * xi * xi * partial_volume(xi, m, 1.0);
                let (nx, ny) = (a as f64 / xi, b as f64 / xi);
                w += wt;
                m4 += wt * nx.powi(4);
                m22 += wt * nx * nx * ny * ny;
            }
        }
    }
    (m4 - m22) / w / (2.0 / 15.0)
}

/// Weighted volume `m_i = Σ_j ω |ξ|² β V_j` over the full initial family (0 for PMB particles).
pub fn weighted_volume(vol: &[f64], fam: &Families, body: &[u16], params: &[BondParams]) -> Vec<f64> {
    (0..vol.len())
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| {
            let p = &params[body[i] as usize];
            if p.model != Model::Lps {
                return 0.0;
            }
            let mut m = 0.0;
            fam.each_bond(i, |slot, j| {
                let l = fam.length(slot);
                m += influence(p, l) * l * l * partial_volume(l, p.horizon, p.spacing) * vol[j];
            });
            m
        })
        .collect()
}

/// Dilatation `θ_i = (3/m_i) Σ_j ω |ξ| e β V_j` of particle i over its living bonds.
#[inline]
pub(crate) fn theta_row(i: usize, cur: &[Rec], fam: &Families, p: &BondParams, m: f64) -> f64 {
    if m <= 0.0 {
        return 0.0;
    }
    let mut t = 0.0;
    super::each_living_bond(i, cur, fam, |q, r, l| {
        t += influence(p, l) * l * (r - l) * partial_volume(l, p.horizon, p.spacing) * q[3];
    });
    3.0 * t / m
}

/// The dilatation pass: per-particle factors `[P_i, B_i]` (zero for PMB particles).
pub fn dilatation(cur: &[Rec], fam: &Families, body: &[u16], params: &[BondParams], m: &[f64], pb: &mut [[f64; 2]]) {
    dilatation_with(cur, fam, body, params, m, pb, super::Kernel::detect())
}

pub fn dilatation_with(
    cur: &[Rec],
    fam: &Families,
    body: &[u16],
    params: &[BondParams],
    m: &[f64],
    pb: &mut [[f64; 2]],
    kernel: super::Kernel,
) {
    pb.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, out)| {
        let p = &params[body[i] as usize];
        *out = if p.model == Model::Lps && m[i] > 0.0 {
            let th = match kernel {
                super::Kernel::Portable => theta_row(i, cur, fam, p, m[i]),
                #[cfg(target_arch = "x86_64")]
                // SAFETY: Avx2 is only chosen when the processor reports avx2 and fma.
                super::Kernel::Avx2 => 3.0 * unsafe { super::avx2::lps::theta_sum(i, cur, fam, p) } / m[i],
                // SAFETY: Avx512 is only chosen when the processor reports avx512f.
                #[cfg(target_arch = "x86_64")]
                super::Kernel::Avx512 => 3.0 * unsafe { super::avx512::lps::theta_sum(i, cur, fam, p) } / m[i],
            };
            [th * (3.0 * p.bulk - 5.0 * p.shear) / m[i], 15.0 * p.shear / m[i]]
        } else {
            [0.0, 0.0]
        };
    });
}

/// The LPS row kernel over one block of particles starting at `first` (PMB rows of a block that
/// straddles two bodies go to the PMB kernel). Pair force density on i from bond ij:
/// `(t_ij + t_ji) β V_j Y/|Y|`; bonds break on the stretch criterion as in PMB.
pub(super) fn block_portable(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    let pb = inp.lps.expect("LPS factors");
    for k in 0..fblk.len() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let (g0, g1) = (gs[i] as usize - base, gs[i + 1] as usize - base);
        if p.model != Model::Lps {
            super::pmb::block_portable(inp, i, &mut alive[g0..g1], &mut fblk[k..=k]);
            continue;
        }
        let xi = inp.cur[i];
        let [pi, bi] = pb[i];
        let mut f = [0.0f64; 3];
        for g in gs[i] as usize..gs[i + 1] as usize {
            let m = alive[g - base];
            if m == 0 {
                continue;
            }
            let mut broke = 0u8;
            for lane in 0..GROUP {
                if m >> lane & 1 == 0 {
                    continue;
                }
                let slot = g * GROUP + lane;
                let j = inp.nbr[slot] as usize;
                let q = inp.cur[j];
                let d = [q[0] - xi[0], q[1] - xi[1], q[2] - xi[2]];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let l = inp.length(slot);
                let e = r - l;
                let [pj, bj] = pb[j];
                let t = influence(p, l) * (l * (pi + pj) + e * (bi + bj));
                let w = t * partial_volume(l, p.horizon, p.spacing) * q[3] / r;
                f[0] += w * d[0];
                f[1] += w * d[1];
                f[2] += w * d[2];
                if p.failure.broken(e, l, || 0.5 * t * e) {
                    broke |= 1 << lane;
                }
            }
            alive[g - base] = m & !broke;
        }
        fblk[k] = f;
    }
}

/// Strain energy density of an LPS particle,
/// `W_i = (K/2) θ_i² + (15G/(2 m_i)) Σ_j ω (e^d)² β V_j` over living bonds.
pub fn energy_row(i: usize, cur: &[Rec], fam: &Families, p: &BondParams, m: f64) -> f64 {
    if m <= 0.0 {
        return 0.0;
    }
    let th = theta_row(i, cur, fam, p, m);
    let mut dev = 0.0;
    super::each_living_bond(i, cur, fam, |q, r, l| {
        let ed = (r - l) - th * l / 3.0;
        dev += influence(p, l) * ed * ed * partial_volume(l, p.horizon, p.spacing) * q[3];
    });
    0.5 * p.bulk * th * th + 7.5 * p.shear / m * dev
}

/// Peridynamic stress of an LPS particle, `σ_i = ½ Σ_j f_ij ⊗ d_ij` with the kernel's pair force
/// `(t_ij + t_ji) β V_j Y/|Y|` (docs/theory.md §17); `pb` holds every particle's `[P, B]`.
pub fn stress_row(i: usize, cur: &[Rec], fam: &Families, p: &BondParams, pb: &[[f64; 2]]) -> [f64; 6] {
    let xi = cur[i];
    let [pi, bi] = pb[i];
    let mut s = [0.0; 6];
    super::each_living_neighbour(i, cur, fam, |j, q, r, l| {
        let [pj, bj] = pb[j];
        let t = influence(p, l) * (l * (pi + pj) + (r - l) * (bi + bj));
        let w = t * partial_volume(l, p.horizon, p.spacing) * q[3] / r;
        super::add_pair_stress(&mut s, w, [q[0] - xi[0], q[1] - xi[1], q[2] - xi[2]]);
    });
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_shear_ratio_matches_independent_sum() {
        // numpy sums over the 122 offsets of δ = 3.015 Δx give 0.873224 (ω = 1) and 0.910019 (ω = δ/|ξ|)
        assert!((lattice_shear_ratio(3.015, false) - 0.873224).abs() < 1e-6);
        assert!((lattice_shear_ratio(3.015, true) - 0.910019).abs() < 1e-6);
    }

    #[test]
    fn critical_stretch_reduces_to_pmb_at_quarter() {
        let (e, nu) = (7e9, 0.25);
        let k = e / (3.0 * (1.0 - 2.0 * nu));
        let g = e / (2.0 * (1.0 + nu));
        let a = critical_stretch(30.0, k, g, 0.012);
        let b = super::super::pmb::critical_stretch(30.0, k, 0.012);
        assert!((a / b - 1.0).abs() < 1e-12, "{a} {b}");
    }
}
