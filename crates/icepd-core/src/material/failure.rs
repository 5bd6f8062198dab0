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
}

impl Criterion {
    /// No limit at all: the bonds never break.
    pub const NEVER: Criterion = Criterion { s0: f64::INFINITY, s0c: f64::INFINITY, wc: f64::INFINITY, rate: None };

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_moment_approaches_the_continuum() {
        // an independent numpy sum over the offsets gives 56.337583 at δ = 3.015 Δx (πδ⁴/4 = 64.89)
        assert!((crossing_moment(3.015) - 56.337583).abs() < 1e-5, "{}", crossing_moment(3.015));
        let big = 12.015f64;
        // and 0.9491 of the continuum at 12.015 Δx (the β shell deficit is O(Δx/δ))
        assert!((crossing_moment(big) / (std::f64::consts::PI * big.powi(4) / 4.0) - 0.94913).abs() < 1e-4);
    }
}
