//! Bond failure criteria (docs/physics.md §2, §5): critical stretch, and the energy criterion of
//! Foster, Silling & Chen 2011 calibrated on the actual lattice.

use super::crushing::RateLaw;
use crate::discretization::neighbors::partial_volume;

/// When a bond breaks: the one criterion every kernel applies (the portable ones through `broken`,
/// the vector ones lane-wise with the same comparisons). Infinite limits are off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criterion {
    /// Tensile critical stretch: a bond breaks when `s > s0`.
    pub s0: f64,
    /// Compressive critical stretch (positive): a bond breaks when `s < −s0c`.
    pub s0c: f64,
    /// Critical bond energy (docs/theory.md §9): a stretched bond breaks when its energy measure
    /// (`½ c e²/l` for PMB, `½ t e` for LPS, per unit volume squared) exceeds this.
    pub wc: f64,
    /// A compressive strength that rises with strain rate (crushing.rs); `s0c` is then its least.
    pub rate: Option<RateLaw>,
    /// α: a bond whose ends are compressed breaks in tension only past `s0 + α max(0, −θ)`, θ the
    /// volumetric strain of the less compressed end (confinement.rs); `s0` is then its least.
    pub alpha: f64,
    /// The critical stretch at the face of a thin body whose flexural strength is held there
    /// (surface_failure.rs); `s0` is then `(1 − 1/n)` of it. Infinite: off.
    pub surface: f64,
}

impl Criterion {
    /// No limit at all: the bonds never break.
    pub const NEVER: Criterion = Criterion {
        s0: f64::INFINITY,
        s0c: f64::INFINITY,
        wc: f64::INFINITY,
        rate: None,
        alpha: 0.0,
        surface: f64::INFINITY,
    };

    /// Whether a bond of elongation `e = r − l` and reference length `l` breaks; `energy` gives
    /// its energy measure, asked only for a stretched bond under an energy criterion.
    #[inline(always)]
    pub fn broken(&self, e: f64, l: f64, energy: impl FnOnce() -> f64) -> bool {
        e > self.s0 * l || e < -self.s0c * l || (e > 0.0 && energy() > self.wc)
    }

    /// Whether a compressive limit is set.
    pub fn compressive(&self) -> bool {
        self.s0c.is_finite()
    }

    /// Whether the energy criterion is on.
    pub fn energy(&self) -> bool {
        self.wc.is_finite()
    }
}

/// `Σ_{n: n_z > 0} n_z β(|n|)` over the lattice offsets of a horizon of `m` spacings: the bonds
/// (both ends' volumes Δx³) that cross a unit area of a lattice plane number `Δx⁴ ·` this
/// (continuum: πδ⁴/4 in units of Δx⁴).
pub fn crossing_moment(m: f64) -> f64 {
    let r = m.ceil() as i64;
    let mut s = 0.0;
    for a in -r..=r {
        for b in -r..=r {
            for c in 1..=r {
                let xi = ((a * a + b * b + c * c) as f64).sqrt();
                if xi <= m {
                    s += c as f64 * partial_volume(xi, m, 1.0);
                }
            }
        }
    }
    s
}

/// The critical bond energy `w_c = G0 / Σ_cross β V_i V_j` per unit crack area, so that breaking
/// every bond across a lattice plane releases exactly G0 (docs/physics.md §5, discrete version).
pub fn critical_bond_energy(fracture_energy: f64, m: f64, spacing: f64) -> f64 {
    fracture_energy / (crossing_moment(m) * spacing.powi(4))
}

/// The uniaxial strains (tension; compression by the shortened axial bonds; compression by the
/// stretched lateral bonds, splitting; all positive, infinite for none) at which the first bond of a
/// bulk particle breaks under a uniform uniaxial stress along a lattice axis, with lateral strain
/// `−ν ε` (docs/theory.md §9b). Offset `n` of the family stretches `s_n ε` with
/// `s_n = (n_x² − ν (n_y² + n_z²))/|n|²`; under compression the lateral bonds are the stretched
/// ones. The criterion is `p.failure` as the kernels apply it, the energy measure that of the
/// body's model (PMB `½ c s² l`; LPS `½ t e` with the uniform state's dilatation summed on the
/// lattice).
pub fn uniaxial_failure_strain(p: &super::BondParams, poisson: f64) -> [f64; 3] {
    let m = p.horizon / p.spacing;
    let r = m.ceil() as i64;
    let mut offsets = Vec::new();
    for a in -r..=r {
        for b in -r..=r {
            for c in -r..=r {
                let n2 = (a * a + b * b + c * c) as f64;
                if n2 > 0.0 && n2.sqrt() <= m {
                    let sn = ((a * a) as f64 - poisson * ((b * b + c * c) as f64)) / n2;
                    offsets.push((n2.sqrt() * p.spacing, sn));
                }
            }
        }
    }
    let vol = p.spacing.powi(3);
    // LPS: the weighted volume and the dilatation per unit strain of a bulk particle (lps.rs)
    let w = |l: f64| super::lps::influence(p, l) * partial_volume(l, p.horizon, p.spacing) * vol;
    let mass: f64 = offsets.iter().map(|&(l, _)| w(l) * l * l).sum();
    let theta = 3.0 * offsets.iter().map(|&(l, sn)| w(l) * l * l * sn).sum::<f64>() / mass;
    let energy = |l: f64, sn: f64| match p.model {
        super::Model::Pmb => 0.5 * p.c * l * sn * sn,
        super::Model::Lps => {
            let (pf, bf) = (theta * (3.0 * p.bulk - 5.0 * p.shear) / mass, 15.0 * p.shear / mass);
            let t = super::lps::influence(p, l) * 2.0 * l * (pf + sn * bf);
            0.5 * t * l * sn
        }
    };
    let f = &p.failure;
    let (mut tension, mut axial, mut lateral) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for &(l, sn) in &offsets {
        if sn == 0.0 {
            continue;
        }
        let e = energy(l, sn);
        let energy_limit = if f.energy() && e > 0.0 { (f.wc / e).sqrt() } else { f64::INFINITY };
        let a = sn.abs();
        if sn > 0.0 {
            // tension stretches it; compression shortens it
            tension = tension.min(f.s0 / a).min(energy_limit);
            axial = axial.min(f.s0c / a);
        } else {
            // tension shortens it; compression stretches it (splitting), against a critical stretch
            // raised by α (1 − 2ν) ε where α is set (confinement.rs)
            tension = tension.min(f.s0c / a);
            let room = a - f.alpha * (1.0 - 2.0 * poisson);
            let split = if room > 0.0 { f.s0 / room } else { f64::INFINITY };
            lateral = lateral.min(split).min(energy_limit);
        }
    }
    [tension, axial, lateral]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A PMB body's constants (Δx = 1 mm, δ = 3.015 Δx) with the criterion `failure`.
    pub(crate) fn pmb(failure: Criterion) -> super::super::BondParams {
        super::super::BondParams {
            model: super::super::Model::Pmb,
            c: 1e20,
            bulk: 1e9,
            shear: 1e9,
            inverse_length: false,
            horizon: 3.015e-3,
            spacing: 1e-3,
            failure,
        }
    }

    #[test]
    fn uniaxial_strengths_of_the_stretch_criterion() {
        // the axial bond is stretched ε; under compression the lateral ones stretch ν ε
        let s = uniaxial_failure_strain(&pmb(Criterion { s0: 1e-3, ..Criterion::NEVER }), 0.25);
        assert!((s[0] - 1e-3).abs() < 1e-15 && s[1].is_infinite() && (s[2] - 4e-3).abs() < 1e-15, "{s:?}");
        let s = uniaxial_failure_strain(&pmb(Criterion { s0: 1e-3, s0c: 2e-3, ..Criterion::NEVER }), 0.25);
        assert!((s[1] - 2e-3).abs() < 1e-15 && (s[2] - 4e-3).abs() < 1e-15, "{s:?}");
        assert_eq!(uniaxial_failure_strain(&pmb(Criterion::NEVER), 0.25), [f64::INFINITY; 3]);
        // α raises the splitting strain to s0/(ν − α(1 − 2ν)), and from α = ½ it never comes;
        // tension keeps s0
        let s = uniaxial_failure_strain(&pmb(Criterion { s0: 1e-3, alpha: 0.25, ..Criterion::NEVER }), 0.25);
        assert!((s[0] - 1e-3).abs() < 1e-15 && (s[2] - 8e-3).abs() < 1e-15, "{s:?}");
        let s = uniaxial_failure_strain(&pmb(Criterion { s0: 1e-3, alpha: 0.5, ..Criterion::NEVER }), 0.25);
        assert!((s[0] - 1e-3).abs() < 1e-15 && s[2].is_infinite(), "{s:?}");
    }

    #[test]
    fn uniaxial_strength_of_the_energy_criterion() {
        // PMB: ½ c s² l = w_c first for the longest axial bond, l = 3 Δx: ε = sqrt(2 w_c/(3 c Δx))
        let p = pmb(Criterion { wc: 5e8, ..Criterion::NEVER });
        let s = uniaxial_failure_strain(&p, 0.25);
        let want = (2.0 * 5e8 / (p.c * 3e-3)).sqrt();
        assert!((s[0] / want - 1.0).abs() < 1e-12, "{} {want}", s[0]);
        // under compression the lateral bonds stretch a quarter as much: four times the strain
        assert!(s[1].is_infinite() && (s[2] / (4.0 * want) - 1.0).abs() < 1e-12, "{:?}", s);
    }

    #[test]
    fn crossing_moment_approaches_the_continuum() {
        // an independent numpy sum over the offsets gives 56.337583 at δ = 3.015 Δx (πδ⁴/4 = 64.89)
        assert!((crossing_moment(3.015) - 56.337583).abs() < 1e-5, "{}", crossing_moment(3.015));
        let big = 12.015f64;
        // and 0.9491 of the continuum at 12.015 Δx (the β shell deficit is O(Δx/δ))
        assert!((crossing_moment(big) / (std::f64::consts::PI * big.powi(4) / 4.0) - 0.94913).abs() < 1e-4);
    }
}
