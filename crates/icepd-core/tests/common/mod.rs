//! Shared test fixtures.

use icepd_core::material::{pmb, BondParams, Model};
use icepd_core::simulation::BodyParams;

/// A PMB body (ν = 0.25, δ = 3.015 Δx) of modulus `e`, density `density`, spacing `dx` and critical
/// stretch `s0`, without surface correction.
pub fn pmb_body(e: f64, density: f64, dx: f64, s0: f64) -> BodyParams {
    let k = pmb::bulk_modulus(e, 0.25);
    let d = 3.015 * dx;
    let bond = BondParams {
        model: Model::Pmb,
        c: pmb::bond_constant(k, d),
        bulk: k,
        shear: 0.6 * k,
        inverse_length: false,
        horizon: d,
        spacing: dx,
        s0,
        s0c: f64::INFINITY,
        wc: f64::INFINITY,
    };
    BodyParams { density, bond, surface_correction: false }
}

/// LPS bond parameters (E = 7 GPa, ν = 0.33, δ = 3.015 Δx) of spacing `dx`, critical stretch `s0`,
/// influence ω = δ/|ξ| if `inverse_length` else 1; the stable-step micromodulus from the P-wave
/// modulus.
#[allow(dead_code)]
pub fn lps_bond(dx: f64, s0: f64, inverse_length: bool) -> BondParams {
    let (e, nu) = (7e9, 0.33);
    let (k, g) = (e / (3.0 * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)));
    let d = 3.015 * dx;
    BondParams {
        model: Model::Lps,
        c: pmb::bond_constant((k + 4.0 * g / 3.0) / 1.8, d),
        bulk: k,
        shear: g,
        inverse_length,
        horizon: d,
        spacing: dx,
        s0,
        s0c: f64::INFINITY,
        wc: f64::INFINITY,
    }
}
