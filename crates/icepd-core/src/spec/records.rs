//! How shapes and time functions arrive from a case: `{kind, params}` and `{kind, a, b}` records
//! (docs/case-format.md "Shapes", "Time functions"), checked into the engine's enums.

use crate::forces::time_fn::TimeFn;
use crate::geometry::shape::Shape;
use crate::geometry::vec3::V3;
use serde::Deserialize;

/// A shape as the case parser gives it: its kind, its numbers, and a mesh's vertices and triangles.
#[derive(Deserialize)]
pub(crate) struct ShapeRecord {
    kind: String,
    #[serde(default)]
    params: Vec<f64>,
    #[serde(default)]
    points: Option<(Vec<V3>, Vec<[u32; 3]>)>,
}

impl ShapeRecord {
    /// A primitive's record (no mesh).
    pub(crate) fn primitive(kind: String, params: Vec<f64>) -> ShapeRecord {
        ShapeRecord { kind, params, points: None }
    }

    fn numbers(&self, n: usize) -> Result<&[f64], String> {
        if self.params.len() == n {
            Ok(&self.params)
        } else {
            Err(format!("shape {} takes {n} numbers, got {}", self.kind, self.params.len()))
        }
    }
}

fn v3(p: &[f64], k: usize) -> V3 {
    [p[k], p[k + 1], p[k + 2]]
}

impl TryFrom<ShapeRecord> for Shape {
    type Error = String;
    fn try_from(r: ShapeRecord) -> Result<Shape, String> {
        Ok(match r.kind.as_str() {
            "plane" => r.numbers(6).map(|p| Shape::Plane { point: v3(p, 0), normal: v3(p, 3) })?,
            "box" => r.numbers(6).map(|p| Shape::Box { min: v3(p, 0), max: v3(p, 3) })?,
            // a zero axis is refused where it is used: a body's lattice (model/case.rs) or a
            // structure's surface (contact/structure.rs)
            "cylinder" => {
                r.numbers(8).map(|p| Shape::Cylinder { base: v3(p, 0), axis: v3(p, 3), radius: p[6], length: p[7] })?
            }
            "sphere" => r.numbers(4).map(|p| Shape::Sphere { center: v3(p, 0), radius: p[3] })?,
            "mesh" => {
                let (vertices, triangles) = r.points.ok_or("a mesh structure needs vertices and triangles")?;
                Shape::Mesh { vertices, triangles }
            }
            k => return Err(format!("unknown shape {k}")),
        })
    }
}

/// A time function as the case parser gives it: its kind and two lists (a duration in `a`, or a
/// table's times in `a` and factors in `b`).
#[derive(Deserialize)]
pub(crate) struct TimeRecord {
    kind: String,
    #[serde(default)]
    a: Vec<f64>,
    #[serde(default)]
    b: Vec<f64>,
}

impl TryFrom<TimeRecord> for TimeFn {
    type Error = String;
    fn try_from(r: TimeRecord) -> Result<TimeFn, String> {
        let duration = || r.a.first().copied().ok_or_else(|| format!("time function {} needs a duration", r.kind));
        match r.kind.as_str() {
            "constant" => Ok(TimeFn::Constant),
            "ramp" => Ok(TimeFn::Ramp { duration: duration()? }),
            "half_sine" => Ok(TimeFn::HalfSine { duration: duration()? }),
            "table" if r.a.len() == r.b.len() => Ok(TimeFn::Table { t: r.a, v: r.b }),
            "table" => Err("a time table needs as many factors as times".into()),
            k => Err(format!("unknown time function {k}")),
        }
    }
}
