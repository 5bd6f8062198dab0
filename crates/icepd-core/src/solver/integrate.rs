//! Velocity Verlet and the stable time step (docs/physics.md §1, §3).

use crate::material::BondParams;

/// Stable time step of one particle, `sqrt(2ρ / Σ_j V_j β c/|ξ|)`; `stiffness` is `Σ_j β V_j/|ξ|`.
pub fn stable_dt(density: f64, params: &BondParams, stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        (2.0 * density / (params.c * stiffness)).sqrt()
    } else {
        f64::INFINITY
    }
}

/// Stable time step of a particle that also carries a contact penalty spring `k` (N/m):
/// `sqrt(2ρ / (c Σ β V_j/|ξ| + k/V))` (docs/physics.md §3 with the spring added to the bond stiffness).
pub fn stable_dt_with_contact(density: f64, params: &BondParams, stiffness: f64, volume: f64, k: f64) -> f64 {
    let denom = params.c * stiffness + k / volume;
    if denom > 0.0 {
        (2.0 * density / denom).sqrt()
    } else {
        f64::INFINITY
    }
}

/// The default penalty stiffness (N/m): a share of the particle's own bond stiffness `c V Σ β V_j/|ξ|`.
pub fn auto_contact_stiffness(params: &BondParams, stiffness: f64, volume: f64) -> f64 {
    AUTO_CONTACT_SHARE * params.c * stiffness * volume
}

/// Share of the bond stiffness taken as the default contact stiffness.
pub const AUTO_CONTACT_SHARE: f64 = 0.5;

/// The kick-drift half of a step for one particle: `v += dt/2 a; y += dt v`.
#[inline(always)]
pub fn kick_drift(cur: &mut [f64; 4], vel: &mut [f64; 3], force: &[f64; 3], inv_rho: f64, dt: f64) {
    for k in 0..3 {
        vel[k] += 0.5 * dt * force[k] * inv_rho;
        cur[k] += dt * vel[k];
    }
}

/// The closing kick: `v += dt/2 a`.
#[inline(always)]
pub fn kick(vel: &mut [f64; 3], force: &[f64; 3], inv_rho: f64, dt: f64) {
    for k in 0..3 {
        vel[k] += 0.5 * dt * force[k] * inv_rho;
    }
}
