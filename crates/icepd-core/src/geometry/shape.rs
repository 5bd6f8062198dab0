//! The one shape type (case-format.md "Shapes"): primitives, a half-space and closed triangle meshes.
//! Bodies (the lattice) and regions use the solids, asking whether a reference point lies inside;
//! structures use every kind as a contact surface (contact/structure.rs builds its shells).

use crate::geometry::vec3::{cross, dot, sub, V3};

/// A closed solid or surface. Points on the boundary count as inside.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(try_from = "crate::spec::records::ShapeRecord")]
pub enum Shape {
    Box {
        min: V3,
        max: V3,
    },
    /// A right circular cylinder from `base` along `axis` (any length; its direction counts) for
    /// `length`.
    Cylinder {
        base: V3,
        axis: V3,
        radius: f64,
        length: f64,
    },
    Sphere {
        center: V3,
        radius: f64,
    },
    /// The half-space behind the plane through `point` with outward normal `normal`.
    Plane {
        point: V3,
        normal: V3,
    },
    /// A closed, outward-oriented triangle mesh.
    Mesh {
        vertices: Vec<V3>,
        triangles: Vec<[u32; 3]>,
    },
}

/// `a` over its length (division, as the case's axes have always been normalised); `None` for zero.
pub fn unit(a: V3) -> Option<V3> {
    let n = dot(a, a).sqrt();
    (n > 0.0).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

impl Shape {
    pub fn contains(&self, p: V3) -> bool {
        match self {
            Shape::Box { min, max } => (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k]),
            Shape::Sphere { center, radius } => {
                let d = sub(p, *center);
                dot(d, d) <= radius * radius
            }
            Shape::Cylinder { base, axis, radius, length } => {
                let Some(axis) = unit(*axis) else { return false };
                let d = sub(p, *base);
                let h = dot(d, axis);
                if h < 0.0 || h > *length {
                    return false;
                }
                let r2 = dot(d, d) - h * h;
                r2 <= radius * radius
            }
            Shape::Plane { point, normal } => dot(sub(p, *point), *normal) <= 0.0,
            Shape::Mesh { vertices, triangles } => mesh_contains(vertices, triangles, p),
        }
    }

    /// Axis-aligned bounding box `(min, max)` (infinite for a plane).
    pub fn bounds(&self) -> (V3, V3) {
        match self {
            Shape::Box { min, max } => (*min, *max),
            Shape::Sphere { center, radius } => (
                [center[0] - radius, center[1] - radius, center[2] - radius],
                [center[0] + radius, center[1] + radius, center[2] + radius],
            ),
            Shape::Cylinder { base, axis, radius, length } => {
                let axis = unit(*axis).unwrap_or([0.0; 3]);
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
            Shape::Plane { .. } => ([f64::NEG_INFINITY; 3], [f64::INFINITY; 3]),
            Shape::Mesh { vertices, .. } => {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for v in vertices {
                    for k in 0..3 {
                        lo[k] = lo[k].min(v[k]);
                        hi[k] = hi[k].max(v[k]);
                    }
                }
                (lo, hi)
            }
        }
    }

    /// Whether it is a bounded primitive a lattice can fill (box, cylinder, sphere).
    pub fn is_primitive_solid(&self) -> bool {
        matches!(self, Shape::Box { .. } | Shape::Cylinder { .. } | Shape::Sphere { .. })
    }
}

/// Whether `p` lies inside a closed mesh: the parity of the triangles a ray from `p` along a fixed
/// skew direction crosses (Möller–Trumbore).
fn mesh_contains(vertices: &[V3], triangles: &[[u32; 3]], p: V3) -> bool {
    const DIR: V3 = [0.577_215_664_9, 0.367_879_441_2, 0.729_513_109_6];
    let mut crossings = 0usize;
    for t in triangles {
        let [a, b, c] = t.map(|k| vertices[k as usize]);
        let (e1, e2) = (sub(b, a), sub(c, a));
        let h = cross(DIR, e2);
        let det = dot(e1, h);
        if det.abs() < 1e-300 {
            continue;
        }
        let s = sub(p, a);
        let u = dot(s, h) / det;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = cross(s, e1);
        let v = dot(DIR, q) / det;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        if dot(e2, q) / det > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The unit cube as 12 outward triangles.
    pub(crate) fn unit_cube() -> Shape {
        let v: Vec<V3> = (0..8).map(|k| [(k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64]).collect();
        let t = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        Shape::Mesh { vertices: v, triangles: t }
    }

    #[test]
    fn box_sphere_cylinder_membership() {
        let b = Shape::Box { min: [0.0; 3], max: [1.0, 2.0, 3.0] };
        assert!(b.contains([0.5, 1.9, 0.0]));
        assert!(!b.contains([0.5, 2.1, 0.0]));
        let s = Shape::Sphere { center: [1.0, 1.0, 1.0], radius: 0.5 };
        assert!(s.contains([1.4, 1.0, 1.0]));
        assert!(!s.contains([1.4, 1.4, 1.0]));
        let c = Shape::Cylinder { base: [0.0; 3], axis: [0.0, 0.0, 2.0], radius: 1.0, length: 3.0 };
        assert!(c.contains([0.7, 0.7, 2.9]));
        assert!(!c.contains([0.8, 0.8, 1.0]));
        assert!(!c.contains([0.0, 0.0, 3.1]));
        let (lo, hi) = c.bounds();
        assert_eq!(lo, [-1.0, -1.0, 0.0]);
        assert_eq!(hi, [1.0, 1.0, 3.0]);
        assert!(unit([0.0; 3]).is_none());
    }

    #[test]
    fn plane_and_mesh_membership() {
        let p = Shape::Plane { point: [0.0, 0.0, 1.0], normal: [0.0, 0.0, 2.0] };
        assert!(p.contains([5.0, -3.0, 0.5]));
        assert!(!p.contains([0.0, 0.0, 1.5]));
        let m = unit_cube();
        assert!(m.contains([0.5, 0.5, 0.5]));
        assert!(m.contains([0.1, 0.9, 0.2]));
        assert!(!m.contains([1.5, 0.5, 0.5]));
        assert!(!m.contains([0.5, -0.2, 0.5]));
        assert_eq!(m.bounds(), ([0.0; 3], [1.0; 3]));
    }
}
