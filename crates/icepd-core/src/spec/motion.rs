//! `[[boundaries]]` and `[[loads]]`: prescribed motion and external forces on a region of a body
//! (docs/case-format.md). The region's particles are chosen before the engine sees them.

use crate::forces::time_fn::TimeFn;
use serde::Deserialize;

/// `[[boundaries]]`: the masked velocity components of a region follow `velocity` times `time`.
#[derive(Clone, Debug, Deserialize)]
pub struct BoundarySpec {
    /// The case key, `boundaries[k]`.
    pub key: String,
    /// Named boundaries report their reaction force in history.csv; none by default.
    #[serde(default)]
    pub name: Option<String>,
    /// Which components (x, y, z) are prescribed.
    pub mask: [bool; 3],
    /// m/s (0 for a fixed component).
    pub velocity: [f64; 3],
    /// Factor on the velocity over time; constant by default.
    #[serde(default = "constant")]
    pub time: TimeFn,
    /// A far-field spring and dashpot instead of prescribed motion (then `mask` is all false).
    #[serde(default)]
    pub spring: Option<SpringSpec>,
    /// Hold the body at the region's face rather than at its particles' centres (face_clamp.rs);
    /// every component must be prescribed.
    #[serde(default)]
    pub at_face: bool,
}

/// `spring = { stiffness, damping }` on a boundary: per component, the force density
/// `−k u − c v` on each particle of the region (docs/theory.md §13b).
#[derive(Clone, Copy, Debug, Deserialize)]
pub struct SpringSpec {
    /// N/m⁴ (force density per metre of displacement), per component.
    pub stiffness: [f64; 3],
    /// N s/m⁴ (force density per m/s of velocity), per component.
    pub damping: [f64; 3],
}

/// `[[loads]]`: a total force spread over a region's volume, times `time`.
#[derive(Clone, Debug, Deserialize)]
pub struct LoadSpec {
    /// The case key, `loads[k]`.
    pub key: String,
    /// Total force on the region, N.
    pub force: [f64; 3],
    /// Factor on the force over time; constant by default.
    #[serde(default = "constant")]
    pub time: TimeFn,
}

fn constant() -> TimeFn {
    TimeFn::Constant
}
