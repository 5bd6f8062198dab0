//! Shared test fixtures: bodies built the way a case builds them, from a material and a lattice
//! (spec/body.rs, material/calibrate.rs).

use icepd_core::material::calibrate::body_params;
use icepd_core::material::{BondParams, Model};
use icepd_core::solver::simulation::BodyParams;
use icepd_core::spec::{BodyModel, BodySpec, BondConstant, Failure, Influence, MaterialSpec};

/// A material of modulus `e`, ratio `nu` and density `density` breaking at critical stretch `s0`.
#[allow(dead_code)]
pub fn material(model: Model, e: f64, nu: f64, density: f64, s0: f64) -> MaterialSpec {
    MaterialSpec {
        name: "ice".into(),
        model,
        density,
        youngs_modulus: e,
        poissons_ratio: nu,
        fracture_energy: None,
        critical_stretch: Some(s0),
        flexural_strength: None,
        flexural_failure: Default::default(),
        compressive_critical_stretch: None,
        compressive_strength: None,
        compressive_strength_rate: None,
        pressure_hardening: 0.0,
        influence: Influence::Constant,
        failure: Failure::Stretch,
    }
}

/// A body of spacing `dx`, δ = 3.015 Δx, with the analytical micromodulus (as the LAMMPS examples).
#[allow(dead_code)]
pub fn lattice_body(dx: f64) -> BodySpec {
    BodySpec {
        name: "block".into(),
        spacing: dx,
        horizon: 3.015,
        bond_constant: BondConstant::Analytical,
        surface_correction: false,
        thin: false,
    }
}

/// A PMB body (ν = 0.25, δ = 3.015 Δx, analytical micromodulus) of modulus `e`, density `density`,
/// spacing `dx` and critical stretch `s0`, without surface correction.
#[allow(dead_code)]
pub fn pmb_body(e: f64, density: f64, dx: f64, s0: f64) -> BodyParams {
    let m = BodyModel { material: material(Model::Pmb, e, 0.25, density, s0), body: lattice_body(dx) };
    body_params(&m).unwrap()
}

/// LPS bond parameters (E = 7 GPa, ν = 0.33, δ = 3.015 Δx, analytical) of spacing `dx`, critical
/// stretch `s0`, influence ω = δ/|ξ| if `inverse_length` else 1.
#[allow(dead_code)]
pub fn lps_bond(dx: f64, s0: f64, inverse_length: bool) -> BondParams {
    let mut mat = material(Model::Lps, 7e9, 0.33, 900.0, s0);
    if inverse_length {
        mat.influence = Influence::InverseLength;
    }
    body_params(&BodyModel { material: mat, body: lattice_body(dx) }).unwrap().bond
}
