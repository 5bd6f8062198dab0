//! `[structures.NAME]`: a rigid structure, its prescribed motion and its contact surface
//! (docs/case-format.md `[structures]`; the motion and the contact force are contact/structure.rs).

use crate::forces::time_fn::TimeFn;
use crate::geometry::shape::Shape;
use crate::geometry::vec3::V3;
use serde::Deserialize;

#[derive(Clone, Debug, Deserialize)]
pub struct StructureSpec {
    pub name: String,
    /// The case key, `structures.NAME`.
    pub key: String,
    /// Its surface at the reference placement: plane, box, cylinder, sphere or a closed mesh; required.
    pub shape: Shape,
    /// Translation velocity, m/s, scaled by `time`; none by default.
    #[serde(default)]
    pub velocity: V3,
    /// Angular velocity about `pivot`, rad/s, scaled by `time`; none by default.
    #[serde(default)]
    pub angular_velocity: V3,
    /// Centre of rotation, m (the case parser defaults it to the shape's centre).
    #[serde(default)]
    pub pivot: V3,
    /// Coulomb friction coefficient μ against the particles (sliding); 0 by default.
    #[serde(default)]
    pub friction: f64,
    /// Static friction coefficient μ_s ≥ μ: a particle sticks while holding it takes at most
    /// μ_s F_n; `None` for μ_s = μ.
    #[serde(default)]
    pub static_friction: Option<f64>,
    /// Factor on the velocities over time; constant by default.
    #[serde(default = "constant")]
    pub time: TimeFn,
    /// Penalty stiffness per particle, N/m; `None` ("auto") for a share of each body's bond stiffness.
    #[serde(default)]
    pub stiffness: Option<f64>,
    /// No penalty: the normal force is the one that puts a particle back on the surface within the
    /// step, given the other forces on it (`contact_stiffness = "constraint"`, docs/theory.md §10).
    #[serde(default)]
    pub constraint: bool,
}

fn constant() -> TimeFn {
    TimeFn::Constant
}

impl StructureSpec {
    /// A fixed structure of this surface with every other field at its default (tests, tools).
    pub fn fixed(name: &str, shape: Shape) -> StructureSpec {
        StructureSpec {
            name: name.into(),
            key: format!("structures.{name}"),
            shape,
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            pivot: [0.0; 3],
            friction: 0.0,
            static_friction: None,
            time: TimeFn::Constant,
            stiffness: None,
            constraint: false,
        }
    }
}
