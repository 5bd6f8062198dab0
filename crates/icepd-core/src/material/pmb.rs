//! Bond-based prototype microelastic brittle model (docs/physics.md §2, Silling & Askari 2005).

use super::{BondParams, Inputs};
use crate::discretization::neighbors::{partial_volume, Families, GROUP};
use crate::discretization::record::Rec;
use std::f64::consts::PI;

/// Bulk modulus from E and ν.
pub fn bulk_modulus(youngs: f64, poisson: f64) -> f64 {
    youngs / (3.0 * (1.0 - 2.0 * poisson))
}

/// 3-D micromodulus `c = 18k/(πδ⁴)` (docs/physics.md §2).
pub fn bond_constant(bulk: f64, horizon: f64) -> f64 {
    18.0 * bulk / (PI * horizon.powi(4))
}

/// 3-D critical stretch from fracture energy, `s0 = sqrt(5G0/(9kδ))` (docs/physics.md §2).
pub fn critical_stretch(fracture_energy: f64, bulk: f64, horizon: f64) -> f64 {
    (5.0 * fracture_energy / (9.0 * bulk * horizon)).sqrt()
}

/// Young's modulus along a lattice axis that a bulk particle of a simple cubic lattice gives, per unit
/// input E, with the continuum micromodulus `c = 12E/(πδ⁴)` and the partial-volume factor β, for a
/// horizon of `m` spacings (docs/theory.md "Lattice-calibrated micromodulus"). The family's moduli
/// are `C_ijkl = ½ c Σ_j β V |ξ| n_i n_j n_k n_l`; the axial modulus of a cubic solid is
/// `(C11 − C12)(C11 + 2 C12)/(C11 + C12)`.
pub fn lattice_modulus_ratio(m: f64) -> f64 {
    let c = 12.0 / (PI * m.powi(4));
    let r = m.ceil() as i64;
    let (mut c11, mut c12) = (0.0, 0.0);
    for a in -r..=r {
        for b in -r..=r {
            for d in -r..=r {
                let xi = ((a * a + b * b + d * d) as f64).sqrt();
                if xi == 0.0 || xi > m {
                    continue;
                }
                let w = 0.5 * c * xi * partial_volume(xi, m, 1.0);
                let (nx, ny) = (a as f64 / xi, b as f64 / xi);
                c11 += w * nx.powi(4);
                c12 += w * nx * nx * ny * ny;
            }
        }
    }
    (c11 - c12) * (c11 + 2.0 * c12) / (c11 + c12)
}

/// The pair-force coefficient `w` of a bond of reference length `l` now `r` long, to a neighbour
/// whose record carries `vq = V_j sqrt(λ_j)`: the force density on its owner is `w d` along the
/// current bond `d` (before the owner's `sqrt(λ_i)`; docs/physics.md §2, s = (r − l)/l).
#[inline(always)]
pub fn pair_coefficient(p: &BondParams, l: f64, r: f64, vq: f64) -> f64 {
    p.c * partial_volume(l, p.horizon, p.spacing) * vq * (r - l) / (l * r)
}

/// The portable row kernel over one block of particles starting at `first`; `alive` holds the
/// block's groups. Pair force `c β V_j (r − l)/(l r) · Y` (docs/physics.md §2, with s = (r − l)/l).
pub(super) fn block_portable(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
    let gs = inp.group_start;
    let base = gs[first] as usize;
    for (k, f_out) in fblk.iter_mut().enumerate() {
        let i = first + k;
        let p = &inp.params[inp.body[i] as usize];
        let xi = inp.cur[i];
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
                let q = inp.cur[inp.nbr[slot] as usize];
                let d = [q[0] - xi[0], q[1] - xi[1], q[2] - xi[2]];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let l = inp.length(slot);
                let e = r - l;
                let w = pair_coefficient(p, l, r, q[3]);
                f[0] += w * d[0];
                f[1] += w * d[1];
                f[2] += w * d[2];
                if p.failure.broken(e, l, || 0.5 * p.c * e * e / l) {
                    broke |= 1 << lane;
                }
            }
            alive[g - base] = m & !broke;
        }
        let a = inp.scale[i];
        *f_out = [a * f[0], a * f[1], a * f[2]];
    }
}

/// Strain energy density of particle i, `W_i = ½ Σ_j ½ c s² |ξ| β V_j sqrt(λ_i λ_j)` over living
/// bonds (`scale` = sqrt(λ_i)).
pub fn energy_row(i: usize, cur: &[Rec], scale: f64, fam: &Families, p: &BondParams) -> f64 {
    let mut w = 0.0;
    super::each_living_bond(i, cur, fam, |q, r, l| {
        let s = (r - l) / l;
        w += 0.25 * p.c * s * s * l * partial_volume(l, p.horizon, p.spacing) * q[3];
    });
    w * scale
}

/// Peridynamic stress of particle i, `σ_i = ½ Σ_j f_ij ⊗ d_ij` over living bonds with the kernel's
/// pair force `f_ij = c β V_j s Y/|Y|` (docs/theory.md §17).
pub fn stress_row(i: usize, cur: &[Rec], scale: f64, fam: &Families, p: &BondParams) -> [f64; 6] {
    let xi = cur[i];
    let mut s = [0.0; 6];
    super::each_living_bond(i, cur, fam, |q, r, l| {
        let w = pair_coefficient(p, l, r, q[3]);
        super::add_pair_stress(&mut s, w, [q[0] - xi[0], q[1] - xi[1], q[2] - xi[2]]);
    });
    s.map(|x| x * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_ratio_matches_independent_sum() {
        // δ = 3.015 Δx: 122 neighbours; the axial modulus is 0.8219 E (checked by a separate numpy sum)
        let r = lattice_modulus_ratio(3.015);
        assert!((r - 0.821865).abs() < 1e-5, "{r}");
        // a larger horizon approaches the continuum (slowly: the β shell deficit is O(Δx/δ))
        let big = lattice_modulus_ratio(12.015);
        assert!(big > lattice_modulus_ratio(6.015) && big > 0.94 && big < 1.0, "{big}");
    }

    #[test]
    fn seed_001_critical_stretch() {
        // docs/physics.md §2 test vector: E = 7 GPa, ν = 0.25, G0 = 30 J/m², δ = 3 × 4 mm -> 5.455e-4
        let k = bulk_modulus(7e9, 0.25);
        let s0 = critical_stretch(30.0, k, 0.012);
        assert!((s0 - 5.455e-4).abs() < 0.0005e-4, "{s0}");
        // the two forms of docs/physics.md §2 agree
        let c = bond_constant(k, 0.012);
        let alt = (10.0 * 30.0 / (PI * c * 0.012f64.powi(5))).sqrt();
        assert!((alt / s0 - 1.0).abs() < 1e-12);
        assert!((c - 12.0 * 7e9 / (PI * 0.012f64.powi(4))).abs() / c < 1e-12);
    }
}
