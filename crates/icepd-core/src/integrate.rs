//! Velocity Verlet and the stable time step (physics.md §1, §3).

use crate::material::BondParams;

/// Stable time step of one particle, `sqrt(2ρ / Σ_j V_j β c/|ξ|)`; `stiffness` is `Σ_j β V_j/|ξ|`.
pub fn stable_dt(density: f64, params: &BondParams, stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        (2.0 * density / (params.c * stiffness)).sqrt()
    } else {
        f64::INFINITY
    }
}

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
