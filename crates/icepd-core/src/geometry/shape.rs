//! Geometric primitives used for body shapes and for regions (case-format.md "Lattice").
//! A shape answers one question: does a reference point lie inside it.

use crate::geometry::vec3::{dot, sub};

/// A closed solid. Points on the boundary count as inside.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(try_from = "crate::spec::records::ShapeRecord")]
pub enum Shape {
    Box {
        min: [f64; 3],
        max: [f64; 3],
    },
    /// A right circular cylinder from `base` along the unit vector `axis` for `length`.
    Cylinder {
        base: [f64; 3],
        axis: [f64; 3],
        radius: f64,
        length: f64,
    },
    Sphere {
        center: [f64; 3],
        radius: f64,
    },
}

impl Shape {
    /// A cylinder with its axis normalised; `None` if the axis is zero.
    pub fn cylinder(base: [f64; 3], axis: [f64; 3], radius: f64, length: f64) -> Option<Shape> {
        let n = dot(axis, axis).sqrt();
        if !(n > 0.0) {
            return None;
        }
        Some(Shape::Cylinder { base, axis: [axis[0] / n, axis[1] / n, axis[2] / n], radius, length })
    }

    pub fn contains(&self, p: [f64; 3]) -> bool {
        match *self {
            Shape::Box { min, max } => (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k]),
            Shape::Sphere { center, radius } => {
                let d = sub(p, center);
                dot(d, d) <= radius * radius
            }
            Shape::Cylinder { base, axis, radius, length } => {
                let d = sub(p, base);
                let h = dot(d, axis);
                if h < 0.0 || h > length {
                    return false;
                }
                let r2 = dot(d, d) - h * h;
                r2 <= radius * radius
            }
        }
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match *self {
            Shape::Box { min, max } => (min, max),
            Shape::Sphere { center, radius } => (
                [center[0] - radius, center[1] - radius, center[2] - radius],
                [center[0] + radius, center[1] + radius, center[2] + radius],
            ),
            Shape::Cylinder { base, axis, radius, length } => {
                let top = [base[0] + axis[0] * length, base[1] + axis[1] * length, base[2] + axis[2] * length];
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                for k in 0..3 {
                    // extent of a disc of radius r with normal `axis` along coordinate k
                    let e = radius * (1.0 - axis[k] * axis[k]).max(0.0).sqrt();
                    lo[k] = base[k].min(top[k]) - e;
                    hi[k] = base[k].max(top[k]) + e;
                }
                (lo, hi)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_sphere_cylinder_membership() {
        let b = Shape::Box { min: [0.0; 3], max: [1.0, 2.0, 3.0] };
        assert!(b.contains([0.5, 1.9, 0.0]));
        assert!(!b.contains([0.5, 2.1, 0.0]));
        let s = Shape::Sphere { center: [1.0, 1.0, 1.0], radius: 0.5 };
        assert!(s.contains([1.4, 1.0, 1.0]));
        assert!(!s.contains([1.4, 1.4, 1.0]));
        let c = Shape::cylinder([0.0; 3], [0.0, 0.0, 2.0], 1.0, 3.0).unwrap();
        assert!(c.contains([0.7, 0.7, 2.9]));
        assert!(!c.contains([0.8, 0.8, 1.0]));
        assert!(!c.contains([0.0, 0.0, 3.1]));
        let (lo, hi) = c.bounds();
        assert_eq!(lo, [-1.0, -1.0, 0.0]);
        assert_eq!(hi, [1.0, 1.0, 3.0]);
        assert!(Shape::cylinder([0.0; 3], [0.0; 3], 1.0, 1.0).is_none());
    }
}
