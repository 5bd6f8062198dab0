//! Surface correction (docs/physics.md §6, energy method with a scalar factor per particle).
//!
//! A particle near a free surface misses part of its family and is too soft. Under an isotropic
//! expansion its PMB energy density is proportional to its moment `S_i = Σ_j |ξ| β V_j`; the factor
//! `λ_i = S_bulk / S_i` would restore the bulk value. Each bond is scaled by the geometric mean
//! `sqrt(λ_i λ_j)` of its end factors (symmetric, so momentum is conserved), which lets the kernel
//! carry `sqrt(λ_j)` in the neighbour's record and apply `sqrt(λ_i)` once per row.

use crate::discretization::neighbors::partial_volume;

/// `S = Σ |ξ| β V` of a full family on a simple cubic lattice of `spacing` with a horizon of `m`
/// spacings (V = spacing³).
pub fn bulk_moment(m: f64, spacing: f64) -> f64 {
    let r = m.ceil() as i64;
    let mut s = 0.0;
    for a in -r..=r {
        for b in -r..=r {
            for c in -r..=r {
                let xi = ((a * a + b * b + c * c) as f64).sqrt();
                if xi > 0.0 && xi <= m {
                    s += xi * partial_volume(xi, m, 1.0);
                }
            }
        }
    }
    s * spacing.powi(4)
}

/// The factor `sqrt(λ_i)` from a particle's moment; 1 where there is no family at all.
pub fn root_factor(bulk: f64, moment: f64) -> f64 {
    if moment > 0.0 {
        (bulk / moment).sqrt()
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bulk_moment_counts_the_family() {
        // 122 neighbours at δ = 3.015: the β-weighted moment in units of spacing⁴ (an independent
        // numpy sum over the offsets gives 230.93341061761)
        let s = bulk_moment(3.015, 1.0);
        assert!((s - 230.93341061761).abs() < 1e-9, "{s}");
        assert!((bulk_moment(3.015, 2.0) / s - 16.0).abs() < 1e-12);
    }
}
