//! Bond failure criteria (docs/physics.md §2, §5): critical stretch, and the energy criterion of
//! Foster, Silling & Chen 2011 calibrated on the actual lattice.

use crate::neighbors::partial_volume;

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
