//! What a build or a survey found per body, for `icepd check`, the limits and the summary: its
//! constants (material/calibrate.rs), particles, bonds and layers.

use crate::error::Error;
use crate::material::calibrate::body_params;
use crate::material::failure::uniaxial_failure_strain;
use crate::material::Model;
use crate::solver::simulation::BodyParams;
use crate::spec::{BodyModel, Influence};
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct BodyReport {
    pub name: String,
    pub index: usize,
    pub particles: usize,
    /// m.
    pub spacing: f64,
    /// m.
    pub horizon: f64,
    /// The micromodulus c.
    pub bond_constant: f64,
    /// Tensile critical stretch as built (a flexural strength scaled to the body's layers).
    pub critical_stretch: f64,
    /// `None` for no compressive limit.
    pub compressive_critical_stretch: Option<f64>,
    /// kg/m³.
    pub density: f64,
    /// Bar wave speed `sqrt(E/ρ)`, m/s.
    pub wave_speed: f64,
    pub surface_correction: bool,
    /// Directed bonds.
    pub bonds: u64,
    /// Particle layers through the thinnest lattice dimension (thin.rs `layers`).
    pub layers: usize,
    /// Membrane and bending moduli of a plate that thick over the continuum's (survey only).
    pub plate: Option<[f64; 2]>,
    /// `pmb` or `lps`.
    pub model: &'static str,
    /// Pa.
    pub bulk: f64,
    /// Pa.
    pub shear: f64,
    /// `constant` or `inverse_length`.
    pub influence: &'static str,
    /// Critical bond energy (infinite when the energy criterion is off).
    pub wc: f64,
    /// Uniaxial strains at the first bond to break: tension, axial compression, lateral splitting
    /// (material/failure.rs `uniaxial_failure_strain`).
    pub failure_strain: [f64; 3],
}

impl BodyReport {
    /// A body's constants before it is built (particles, bonds and layers zero); its parameters.
    pub fn new(name: &str, index: usize, m: &BodyModel) -> Result<(BodyReport, BodyParams), Error> {
        let b = body_params(m)?;
        // PMB's Poisson's ratio is 1/4 whatever the material says
        let nu = if b.bond.model == Model::Pmb { 0.25 } else { m.material.poissons_ratio };
        let s0c = b.bond.failure.s0c;
        let r = BodyReport {
            name: name.into(),
            index,
            particles: 0,
            spacing: m.body.spacing,
            horizon: b.bond.horizon,
            bond_constant: b.bond.c,
            critical_stretch: b.bond.failure.s0,
            compressive_critical_stretch: s0c.is_finite().then_some(s0c),
            density: b.density,
            wave_speed: m.material.wave_speed(),
            surface_correction: m.body.surface_correction,
            bonds: 0,
            layers: 0,
            plate: None,
            model: match m.material.model {
                Model::Pmb => "pmb",
                Model::Lps => "lps",
            },
            bulk: b.bond.bulk,
            shear: b.bond.shear,
            influence: match m.material.influence {
                Influence::Constant => "constant",
                Influence::InverseLength => "inverse_length",
            },
            wc: b.bond.failure.wc,
            failure_strain: uniaxial_failure_strain(&b.bond, nu),
        };
        Ok((r, b))
    }
}
