//! The whole case as the engine builds it: each section's spec with the regions, bodies and lattice
//! shapes that place it (docs/case-format.md). The binding reads it by field name from the parsed
//! case (`icepd/case/spec.py` `case_spec`).

use crate::geometry::shape::Shape;
use crate::geometry::vec3::V3;
use crate::spec::{BodyModel, BoundarySpec, ContactSpec, InterfaceSpec, LoadSpec, SolverSpec, StructureSpec};
use serde::Deserialize;

#[derive(Clone, Debug, Deserialize)]
pub struct CaseSpec {
    /// `[bodies.NAME]` in case order (their engine indices).
    pub bodies: Vec<BodyCase>,
    #[serde(default)]
    pub boundaries: Vec<BoundaryCase>,
    #[serde(default)]
    pub loads: Vec<LoadCase>,
    #[serde(default)]
    pub structures: Vec<StructureSpec>,
    #[serde(default)]
    pub interfaces: Vec<InterfaceCase>,
    pub contact: ContactSpec,
    /// `[gravity]`, m/s²; none by default.
    #[serde(default)]
    pub gravity: V3,
    #[serde(default)]
    pub water: Option<WaterCase>,
    pub solver: SolverSpec,
    pub time: TimeSpec,
    /// What the start limits need of `[output]`; nothing written by default.
    #[serde(default)]
    pub output: OutputSpec,
}

/// `[output]` as far as the start checks go: the history rows a run holds in memory until it ends
/// (for the plots and the summary), and the regions whose largest displacement is watched.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct OutputSpec {
    /// Seconds between history rows; `None` for the package's default stride.
    #[serde(default)]
    pub history_every: Option<f64>,
    /// Columns of history.csv (the package's column list, outputs/history.py).
    #[serde(default)]
    pub history_columns: usize,
    /// `output.max_displacement` entries.
    #[serde(default)]
    pub watches: Vec<WatchCase>,
}

/// An `output.max_displacement` entry: the body and, if given, the region watched.
#[derive(Clone, Debug, Deserialize)]
pub struct WatchCase {
    /// Its case key.
    pub key: String,
    pub body: String,
    #[serde(default)]
    pub region: Option<Shape>,
}

/// `[time]`.
#[derive(Clone, Copy, Debug, Deserialize)]
pub struct TimeSpec {
    /// Simulated time, s (pseudo-time under dynamic relaxation).
    pub end: f64,
    /// The step, s; `None` for `safety` times the stable estimate.
    pub dt: Option<f64>,
    /// Share of the stable estimate used when `dt` is not given.
    pub safety: f64,
}

/// `[bodies.NAME]`: what it is made of, where its particles are, and how it starts.
#[derive(Clone, Debug, Deserialize)]
pub struct BodyCase {
    pub name: String,
    pub model: BodyModel,
    pub shape: BodyShape,
    /// Shapes whose particles are removed (notches, voids).
    #[serde(default)]
    pub holes: Vec<Shape>,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity: V3,
    /// `(water density kg/m³, gravity m/s²)`: weight and buoyancy on still water (buoyancy.rs).
    #[serde(default)]
    pub floating: Option<(f64, f64)>,
}

/// A body's particles: a lattice over a shape, or given points with their volumes.
#[derive(Clone, Debug, Deserialize)]
#[serde(try_from = "BodyShapeRecord")]
pub enum BodyShape {
    Lattice(Shape),
    /// `x, y, z, volume` per particle.
    Points(Vec<[f64; 4]>),
}

#[derive(Deserialize)]
struct BodyShapeRecord {
    kind: String,
    #[serde(default)]
    params: Vec<f64>,
    #[serde(default)]
    points: Option<Vec<[f64; 4]>>,
}

impl TryFrom<BodyShapeRecord> for BodyShape {
    type Error = String;
    fn try_from(r: BodyShapeRecord) -> Result<BodyShape, String> {
        if r.kind == "points" {
            return r.points.map(BodyShape::Points).ok_or_else(|| "a points body needs its points".into());
        }
        let kind = r.kind.clone();
        let shape = Shape::try_from(crate::spec::records::ShapeRecord::primitive(r.kind, r.params))?;
        if !shape.is_primitive_solid() {
            return Err(format!("a body's shape is a box, cylinder, sphere or points, not a {kind}"));
        }
        if let Shape::Cylinder { axis, .. } = shape {
            crate::geometry::shape::unit(axis).ok_or("cylinder axis is zero")?;
        }
        Ok(BodyShape::Lattice(shape))
    }
}

/// `[[boundaries]]` with the body and region it acts on.
#[derive(Clone, Debug, Deserialize)]
pub struct BoundaryCase {
    #[serde(flatten)]
    pub spec: BoundarySpec,
    pub body: String,
    pub region: Shape,
}

/// `[[loads]]` with the body and region it acts on.
#[derive(Clone, Debug, Deserialize)]
pub struct LoadCase {
    #[serde(flatten)]
    pub spec: LoadSpec,
    pub body: String,
    pub region: Shape,
}

/// `[[interfaces]]` with the names of its two bodies (adhered first).
#[derive(Clone, Debug, Deserialize)]
pub struct InterfaceCase {
    #[serde(flatten)]
    pub spec: InterfaceSpec,
    pub bodies: [String; 2],
}

/// `[water]` with the names of the bodies in it.
#[derive(Clone, Debug, Deserialize)]
pub struct WaterCase {
    pub level: f64,
    pub density: f64,
    pub drag_coefficient: f64,
    pub added_mass: f64,
    pub current: V3,
    pub bodies: Vec<String>,
}

impl CaseSpec {
    /// Body `name`'s engine index.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// Whether the case's time is the pseudo-time of dynamic relaxation.
    pub fn relaxation(&self) -> bool {
        self.solver.kind == crate::spec::SolverKind::DynamicRelaxation
    }
}
