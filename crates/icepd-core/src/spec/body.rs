//! `[materials.NAME]` and `[bodies.NAME]`: what a body is made of and how it is discretised
//! (docs/case-format.md). The constants the kernels need follow from them in one place,
//! `material::calibrate`.

use crate::material::Model;
use serde::Deserialize;

/// The LPS influence function ω(|ξ|).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Influence {
    /// ω = 1 (the default).
    Constant,
    /// ω = δ/|ξ|.
    InverseLength,
}

/// When a bond breaks (docs/physics.md §2, §5; docs/theory.md §9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Failure {
    /// At a critical stretch, given or calibrated from the fracture energy (the default).
    Stretch,
    /// At a critical bond energy calibrated from the fracture energy on the actual lattice.
    Energy,
}

/// Where a flexural strength is held (docs/theory.md §6b).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlexuralFailure {
    /// Every bond at `(σ_f/E)(1 − 1/n)`: the outermost layer breaks when the outer fibre reaches σ_f,
    /// and the tensile strength is `(1 − 1/n) σ_f` (the default).
    #[default]
    OuterLayer,
    /// Every bond at `σ_f/E`, the outermost layer's in-plane bonds on their stretch extrapolated
    /// to the face (material/surface_failure.rs).
    Surface,
}

/// How the micromodulus is set (docs/theory.md "Lattice-calibrated micromodulus").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BondConstant {
    /// Scaled so that the discrete lattice has the continuum's moduli (the default).
    Calibrated,
    /// The continuum value `18K/(πδ⁴)` exactly, as the LAMMPS examples use.
    Analytical,
}

/// `[materials.NAME]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct MaterialSpec {
    pub name: String,
    /// `pmb` or `lps`; required.
    pub model: Model,
    /// kg/m³; required.
    pub density: f64,
    /// Young's modulus E, Pa; required.
    pub youngs_modulus: f64,
    /// ν; 0.25 for PMB (the only value bond-based PD admits in 3-D), required for LPS.
    pub poissons_ratio: f64,
    /// Critical energy release rate G0, J/m²; exactly one of it and `critical_stretch`.
    pub fracture_energy: Option<f64>,
    /// Tensile critical stretch s0 (dimensionless).
    pub critical_stretch: Option<f64>,
    /// Flexural strength σ_f, Pa: s0 such that a body's outermost bonds break when the continuum's
    /// outer fibre reaches σ_f/E (docs/theory.md §6b); instead of the two above.
    #[serde(default)]
    pub flexural_strength: Option<f64>,
    /// Where the flexural strength is held; `outer_layer` by default.
    #[serde(default)]
    pub flexural_failure: FlexuralFailure,
    /// Compressive critical stretch (positive, dimensionless); none by default.
    pub compressive_critical_stretch: Option<f64>,
    /// Compressive strength σ_c, Pa: bonds break at `s < −σ_c/E` (docs/theory.md §15); instead of
    /// the one above.
    #[serde(default)]
    pub compressive_strength: Option<f64>,
    /// How σ_c rises with strain rate; rate-independent without it.
    #[serde(default)]
    pub compressive_strength_rate: Option<RateSpec>,
    /// α of the confined critical stretch `s0 + α max(0, −θ)` (docs/theory.md §15d); 0 (off) by
    /// default.
    #[serde(default)]
    pub pressure_hardening: f64,
    /// LPS only; `constant` by default.
    #[serde(default = "constant")]
    pub influence: Influence,
    /// `stretch` by default.
    #[serde(default = "stretch")]
    pub failure: Failure,
}

/// `compressive_strength_rate`: `σ_c(ε̇) = σ_c (ε̇/ε̇_0)^m` on `[lowest, highest]` (docs/theory.md §15).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub struct RateSpec {
    /// m.
    pub exponent: f64,
    /// ε̇_0, 1/s; 1 by default.
    #[serde(default = "unit_rate")]
    pub reference_rate: f64,
    /// The range of rates the law holds over, 1/s (held at its ends beyond); 1e-3 to 1e3 by default.
    #[serde(default = "slowest")]
    pub lowest_rate: f64,
    #[serde(default = "fastest")]
    pub highest_rate: f64,
}

fn unit_rate() -> f64 {
    1.0
}
fn slowest() -> f64 {
    1e-3
}
fn fastest() -> f64 {
    1e3
}

fn constant() -> Influence {
    Influence::Constant
}
fn stretch() -> Failure {
    Failure::Stretch
}
fn calibrated() -> BondConstant {
    BondConstant::Calibrated
}

impl MaterialSpec {
    pub fn key(&self) -> String {
        format!("materials.{}", self.name)
    }

    /// Bar wave speed `sqrt(E/ρ)`, m/s.
    pub fn wave_speed(&self) -> f64 {
        (self.youngs_modulus / self.density).sqrt()
    }
}

/// `[bodies.NAME]`: the discretisation of one body (its shape and placement are the lattice's, made
/// before the engine sees the points).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct BodySpec {
    pub name: String,
    /// Lattice spacing Δx, m; required.
    pub spacing: f64,
    /// Horizon δ in multiples of the spacing (3.015 by default in the case file).
    pub horizon: f64,
    /// `calibrated` by default.
    #[serde(default = "calibrated")]
    pub bond_constant: BondConstant,
    /// Scale bonds near free surfaces (surface.rs, docs/theory.md §6); off by default.
    #[serde(default)]
    pub surface_correction: bool,
    /// Correct bending where the body is 1 to 16 layers thick (thin.rs, docs/theory.md §6b; bending
    /// pairs at 1-2, §6c); off by default. Elsewhere in the body it acts as the surface correction.
    #[serde(default)]
    pub thin: bool,
}

impl BodySpec {
    pub fn key(&self) -> String {
        format!("bodies.{}", self.name)
    }

    /// The horizon δ in metres.
    pub fn horizon_length(&self) -> f64 {
        self.horizon * self.spacing
    }
}

/// A body with its material: what the engine builds a body's constants from.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct BodyModel {
    pub material: MaterialSpec,
    pub body: BodySpec,
}
