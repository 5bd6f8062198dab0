//! A structure's surface as one or several closed shells, read as the union of their solids: a
//! primitive is one shell; a triangle mesh is split into its connected parts (a propeller's hub and
//! blades, two boxes that intersect), since one mesh's inside test follows the nearest triangle's
//! normal and so misreads a point inside one part near another part's surface.
//!
//! A point inside any shell is inside the structure and leaves by the nearest surface of the shells
//! that hold it; a point outside all of them is as far as the nearest shell. (Where shells
//! intersect, the nearest surface may lie inside another shell: the contact normal there is that
//! shell's, an approximation confined to the seams.)

use crate::contact::structure::vec;
use crate::geometry::vec3::{norm, sub, V3};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};

pub struct Shells {
    /// Each shell with the box around it (infinite for a primitive), in the shape's local frame.
    parts: Vec<(SharedShape, V3, V3)>,
}

impl Shells {
    pub fn one(shape: SharedShape) -> Shells {
        Shells { parts: vec![(shape, [f64::NEG_INFINITY; 3], [f64::INFINITY; 3])] }
    }

    /// The connected parts of a closed, outward-oriented mesh (vertices in the local frame); a part
    /// enclosing a negative volume (a cavity, or a part wound inward) is refused.
    pub fn mesh(vertices: &[V3], triangles: &[[u32; 3]]) -> Result<Shells, String> {
        let parts = components(vertices, triangles);
        let several = parts.len() > 1;
        let mut out = Vec::with_capacity(parts.len());
        for (k, tris) in parts.iter().enumerate() {
            // the part's own vertices, renumbered
            let mut index = std::collections::HashMap::new();
            let mut verts = Vec::new();
            let local: Vec<[u32; 3]> = tris
                .iter()
                .map(|t| {
                    t.map(|v| {
                        *index.entry(v).or_insert_with(|| {
                            verts.push(vertices[v as usize]);
                            (verts.len() - 1) as u32
                        })
                    })
                })
                .collect();
            let volume: f64 = local
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|v| verts[v as usize]);
                    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                        + a[2] * (b[0] * c[1] - b[1] * c[0]))
                        / 6.0
                })
                .sum();
            if !(volume > 0.0) && several {
                return Err(format!(
                    "mesh part {} of {} encloses a negative volume ({volume:.3e} m³): each closed part must face \
                     outward (cavities are not supported)",
                    k + 1,
                    parts.len()
                ));
            }
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for v in &verts {
                for c in 0..3 {
                    lo[c] = lo[c].min(v[c]);
                    hi[c] = hi[c].max(v[c]);
                }
            }
            let flags = TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES;
            let s = SharedShape::trimesh_with_flags(verts.iter().map(|&v| vec(v)).collect(), local, flags)
                .map_err(|e| format!("mesh rejected: {e:?}"))?;
            out.push((s, lo, hi));
        }
        Ok(Shells { parts: out })
    }

    pub fn count(&self) -> usize {
        self.parts.len()
    }

    /// The closest point of the union's surface to the local point `l` and whether `l` lies inside,
    /// when within `max_dist` of a shell (or inside one, when `max_dist` is infinite). `None` further
    /// away.
    pub fn project(&self, l: V3, max_dist: f64) -> Option<(V3, bool)> {
        // the nearest surface point found so far of the shells holding `l`, and of the others
        let mut inside: Option<(f64, V3)> = None;
        let mut outside: Option<(f64, V3)> = None;
        // shells whose box holds `l` but whose surface is farther than max_dist: `l` may lie deep
        // inside one of them
        let mut unresolved = Vec::new();
        for (shape, lo, hi) in &self.parts {
            // a shell whose box is farther than max_dist cannot be nearer, nor hold the point
            let gap2: f64 = (0..3).map(|c| (lo[c] - l[c]).max(l[c] - hi[c]).max(0.0).powi(2)).sum();
            if max_dist.is_finite() && gap2 > max_dist * max_dist {
                continue;
            }
            let proj = if max_dist.is_finite() {
                match shape.project_local_point_with_max_dist(vec(l), false, max_dist) {
                    Some(p) => p,
                    None => {
                        if gap2 == 0.0 {
                            unresolved.push(shape);
                        }
                        continue;
                    }
                }
            } else {
                shape.project_local_point(vec(l), false)
            };
            let mut p = [proj.point.x, proj.point.y, proj.point.z];
            if !p.iter().all(|c| c.is_finite()) {
                // a point where the closest surface point is not unique (a sphere's centre): any of them
                let nudged = [l[0] + 1e-9 * (1.0 + l[0].abs()), l[1], l[2]];
                let q = shape.project_local_point(vec(nudged), false);
                p = [q.point.x, q.point.y, q.point.z];
            }
            let d = norm(sub(l, p));
            let best = if proj.is_inside { &mut inside } else { &mut outside };
            if best.is_none_or(|b| d < b.0) {
                *best = Some((d, p));
            }
        }
        if inside.is_none() && outside.is_some() && unresolved.iter().any(|s| s.contains_local_point(vec(l))) {
            // deeper than max_dist inside a shell: as for one shell, nothing within reach
            return None;
        }
        inside.map(|(_, p)| (p, true)).or(outside.map(|(_, p)| (p, false)))
    }
}

/// The triangles of each connected part (triangles sharing a vertex position), in order of their
/// first triangle.
fn components(vertices: &[V3], triangles: &[[u32; 3]]) -> Vec<Vec<[u32; 3]>> {
    // vertices at one position are one vertex (files often repeat them per triangle)
    let mut at = std::collections::HashMap::new();
    let id: Vec<usize> =
        vertices.iter().enumerate().map(|(k, v)| *at.entry(v.map(f64::to_bits)).or_insert(k)).collect();
    let mut parent: Vec<usize> = (0..vertices.len()).collect();
    fn root(parent: &mut [usize], mut a: usize) -> usize {
        while parent[a] != a {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        a
    }
    for t in triangles {
        let a = root(&mut parent, id[t[0] as usize]);
        for &v in &t[1..] {
            let b = root(&mut parent, id[v as usize]);
            if a != b {
                parent[b] = a;
            }
        }
    }
    let mut group = std::collections::HashMap::new();
    let mut parts: Vec<Vec<[u32; 3]>> = Vec::new();
    for t in triangles {
        let r = root(&mut parent, id[t[0] as usize]);
        let k = *group.entry(r).or_insert_with(|| {
            parts.push(Vec::new());
            parts.len() - 1
        });
        parts[k].push(*t);
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed cube of side 2h about `c`, outward (or inward when `flip`).
    fn cube(c: V3, h: f64, flip: bool, base: u32) -> (Vec<V3>, Vec<[u32; 3]>) {
        let v: Vec<V3> = (0..8)
            .map(|k| {
                [
                    c[0] + if k & 1 == 1 { h } else { -h },
                    c[1] + if k & 2 == 2 { h } else { -h },
                    c[2] + if k & 4 == 4 { h } else { -h },
                ]
            })
            .collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut t = Vec::new();
        for q in quads {
            let (a, b) = ([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
            for mut tri in [a, b] {
                if flip {
                    tri.swap(1, 2);
                }
                t.push(tri.map(|k: u32| k + base));
            }
        }
        (v, t)
    }

    #[test]
    fn splits_parts_and_reads_the_union() {
        // two intersecting cubes, side 2, centres 1.5 apart along x
        let (mut v, mut t) = cube([0.0; 3], 1.0, false, 0);
        let (v2, t2) = cube([1.5, 0.0, 0.0], 1.0, false, 8);
        v.extend(v2);
        t.extend(t2);
        assert_eq!(components(&v, &t).len(), 2);
        let s = Shells::mesh(&v, &t).unwrap();
        assert_eq!(s.count(), 2);
        // inside the first cube beside the second's buried face at x = 0.5: inside, leaving by the
        // nearest face of the cubes that hold it
        let (p, inside) = s.project([0.45, 0.0, 0.0], f64::INFINITY).unwrap();
        assert!(inside);
        assert!((norm(sub(p, [0.45, 0.0, 0.0])) - 0.55).abs() < 1e-12, "{p:?}");
        // outside both: the nearest
        let (p, inside) = s.project([3.0, 0.0, 0.0], f64::INFINITY).unwrap();
        assert!(!inside && (p[0] - 2.5).abs() < 1e-12);
        assert!(s.project([3.0, 0.0, 0.0], 0.4).is_none());
        // with a reach: inside within it, outside within it, and deep inside one cube beside the
        // other's buried face (nothing within reach, as for a single shell)
        let (p, inside) = s.project([0.45, 0.0, 0.0], 0.6).unwrap();
        assert!(inside && (p[0] - 1.0).abs() < 1e-12, "{p:?}");
        let (p, inside) = s.project([2.7, 0.0, 0.0], 0.4).unwrap();
        assert!(!inside && (p[0] - 2.5).abs() < 1e-12, "{p:?}");
        assert!(s.project([0.3, 0.0, 0.0], 0.5).is_none());
        // nested: a small cube inside a big one; a point between them is inside
        let (mut v, mut t) = cube([0.0; 3], 2.0, false, 0);
        let (v2, t2) = cube([0.0; 3], 0.5, false, 8);
        v.extend(v2);
        t.extend(t2);
        let s = Shells::mesh(&v, &t).unwrap();
        assert!(s.project([1.0, 0.2, 0.1], f64::INFINITY).unwrap().1);
        // a part wound inward (a cavity) is refused
        let (mut v, mut t) = cube([0.0; 3], 2.0, false, 0);
        let (v2, t2) = cube([0.0; 3], 0.5, true, 8);
        v.extend(v2);
        t.extend(t2);
        assert!(Shells::mesh(&v, &t).err().unwrap().contains("negative volume"));
    }
}
