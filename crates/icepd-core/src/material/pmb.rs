//! Bond-based prototype microelastic brittle model (physics.md §2, Silling & Askari 2005).

use crate::neighbors::{partial_volume, split_mut, Families, BLOCK, GROUP};
use crate::record::Rec;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Bulk modulus from E and ν.
pub fn bulk_modulus(youngs: f64, poisson: f64) -> f64 {
    youngs / (3.0 * (1.0 - 2.0 * poisson))
}

/// 3-D micromodulus `c = 18k/(πδ⁴)` (physics.md §2).
pub fn bond_constant(bulk: f64, horizon: f64) -> f64 {
    18.0 * bulk / (PI * horizon.powi(4))
}

/// 3-D critical stretch from fracture energy, `s0 = sqrt(5G0/(9kδ))` (physics.md §2).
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

/// Per-body constants the PMB kernel needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondParams {
    pub c: f64,
    pub horizon: f64,
    pub spacing: f64,
    /// Tensile critical stretch; bonds break when s > s0.
    pub s0: f64,
    /// Compressive critical stretch (positive); bonds break when s < −s0c. Infinity for none.
    pub s0c: f64,
}

/// The read-only inputs of one force evaluation.
pub struct Inputs<'a> {
    /// `[x, y, z, V sqrt(λ)]` per particle.
    pub cur: &'a [Rec],
    /// `sqrt(λ_i)` per particle, applied to the row sum (surface.rs).
    pub scale: &'a [f64],
    pub group_start: &'a [u32],
    pub nbr: &'a [u32],
    pub len: &'a [f32],
    pub body: &'a [u16],
    pub params: &'a [BondParams],
}

/// Internal force density of every particle (physics.md §1–2), writing `force[i]`; bonds whose
/// stretch passes a critical value still act in this call and are dead from the next call on.
/// Each particle sums its own row in a fixed order, so results do not depend on the thread count.
/// Uses the AVX-512 kernel where the processor has it (detected at run time), else the portable one.
pub fn forces(
    cur: &[Rec],
    scale: &[f64],
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    force: &mut [[f64; 3]],
) {
    forces_with(cur, scale, fam, body, params, force, Kernel::detect())
}

/// Which implementation of the PMB row kernel to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Portable,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Kernel {
    pub fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        {
            if std::env::var_os("ICEPD_PORTABLE").is_none() && std::is_x86_feature_detected!("avx512f") {
                return Kernel::Avx512;
            }
        }
        Kernel::Portable
    }
}

pub fn forces_with(
    cur: &[Rec],
    scale: &[f64],
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    force: &mut [[f64; 3]],
    kernel: Kernel,
) {
    let n = cur.len();
    let inp = Inputs { cur, scale, group_start: &fam.group_start, nbr: &fam.nbr, len: &fam.len, body, params };
    let gs = inp.group_start;
    let nblocks = n.div_ceil(BLOCK);
    let alive_blocks = split_mut(
        &mut fam.alive,
        (0..nblocks).map(|b| (gs[((b + 1) * BLOCK).min(n)] - gs[b * BLOCK]) as usize),
    );
    alive_blocks.into_par_iter().zip(force.par_chunks_mut(BLOCK)).enumerate().for_each(|(blk, (alive, fblk))| {
        match kernel {
            Kernel::Portable => block_portable(&inp, blk * BLOCK, alive, fblk),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: Avx512 is only chosen when the processor reports avx512f.
            Kernel::Avx512 => unsafe { super::pmb_simd::block_avx512(&inp, blk * BLOCK, alive, fblk) },
        }
    });
}

/// The portable row kernel over one block of particles starting at `first`; `alive` holds the
/// block's groups. Pair force `c β V_j (r − l)/(l r) · Y` (physics.md §2, with s = (r − l)/l).
fn block_portable(inp: &Inputs, first: usize, alive: &mut [u8], fblk: &mut [[f64; 3]]) {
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
                let l = inp.len[slot] as f64;
                let e = r - l;
                let w = p.c * partial_volume(l, p.horizon, p.spacing) * q[3] * e / (l * r);
                f[0] += w * d[0];
                f[1] += w * d[1];
                f[2] += w * d[2];
                if e > p.s0 * l || e < -p.s0c * l {
                    broke |= 1 << lane;
                }
            }
            alive[g - base] = m & !broke;
        }
        let a = inp.scale[i];
        *f_out = [a * f[0], a * f[1], a * f[2]];
    }
}

/// Strain energy density of every particle, `W_i = ½ Σ_j ½ c s² |ξ| β V_j sqrt(λ_i λ_j)` over
/// living bonds.
pub fn energy_density(cur: &[Rec], scale: &[f64], fam: &Families, body: &[u16], params: &[BondParams]) -> Vec<f64> {
    (0..cur.len())
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| {
            let p = &params[body[i] as usize];
            let xi = cur[i];
            let mut w = 0.0;
            for g in fam.groups(i) {
                let m = fam.alive[g];
                for lane in 0..GROUP {
                    if m >> lane & 1 == 0 {
                        continue;
                    }
                    let slot = g * GROUP + lane;
                    let q = cur[fam.nbr[slot] as usize];
                    let r = ((q[0] - xi[0]).powi(2) + (q[1] - xi[1]).powi(2) + (q[2] - xi[2]).powi(2)).sqrt();
                    let l = fam.len[slot] as f64;
                    let s = (r - l) / l;
                    w += 0.25 * p.c * s * s * l * partial_volume(l, p.horizon, p.spacing) * q[3];
                }
            }
            w * scale[i]
        })
        .collect()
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
        // physics.md §2 test vector: E = 7 GPa, ν = 0.25, G0 = 30 J/m², δ = 3 × 4 mm -> 5.455e-4
        let k = bulk_modulus(7e9, 0.25);
        let s0 = critical_stretch(30.0, k, 0.012);
        assert!((s0 - 5.455e-4).abs() < 0.0005e-4, "{s0}");
        // the two forms of physics.md §2 agree
        let c = bond_constant(k, 0.012);
        let alt = (10.0 * 30.0 / (PI * c * 0.012f64.powi(5))).sqrt();
        assert!((alt / s0 - 1.0).abs() < 1e-12);
        assert!((c - 12.0 * 7e9 / (PI * 0.012f64.powi(4))).abs() / c < 1e-12);
    }
}
