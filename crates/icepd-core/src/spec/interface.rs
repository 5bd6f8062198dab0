//! `[[interfaces]]`: two bodies bonded across their shared surface (docs/case-format.md, the bonds
//! and their calibration in interface.rs).

use serde::Deserialize;

/// An interfacial strength: a fracture energy (J/m²) to calibrate from, or a critical stretch.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(try_from = "(String, f64)")]
pub enum Strength {
    Energy(f64),
    Stretch(f64),
}

impl TryFrom<(String, f64)> for Strength {
    type Error = String;
    fn try_from((kind, x): (String, f64)) -> Result<Strength, String> {
        match kind.as_str() {
            "energy" => Ok(Strength::Energy(x)),
            "stretch" => Ok(Strength::Stretch(x)),
            _ => Err(format!("unknown interface strength {kind}")),
        }
    }
}

/// Which shear bonds the shear fracture energy is spread over (`shear_calibration`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShearCalibration {
    /// All shear bonds (the EIDI study, the default): a shear-off test releases only the slip share of `G_S`.
    All,
    /// The shear bonds a slip along the interface stretches (those leaning along the slip): a
    /// shear-off test releases `G_S`; needs `G_T` above `G_S` over the slip share.
    Slip,
}

/// `[[interfaces]]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct InterfaceSpec {
    pub name: String,
    /// The case key, `interfaces[k]`.
    #[serde(default)]
    pub key: String,
    /// Engine indices of the adhered body first (its particles define the stripping rate), then the
    /// substrate; the case names them, the binding sets these.
    #[serde(skip)]
    pub bodies: [u16; 2],
    /// Unit normal from the adhered body to the substrate (the case parser finds it if not given).
    pub normal: [f64; 3],
    /// Tensile strength: `("energy", G_T in J/m²)` or `("stretch", s_T)`.
    pub tensile: Strength,
    /// Shear strength: `("energy", G_S in J/m²)` or `("stretch", s_S)`.
    pub shear: Strength,
    /// `all` by default.
    #[serde(default = "all")]
    pub shear_calibration: ShearCalibration,
}

fn all() -> ShearCalibration {
    ShearCalibration::All
}
