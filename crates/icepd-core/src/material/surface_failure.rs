//! A flexural strength held at the face of a thin body (docs/theory.md §6b,
//! `flexural_failure = "surface"`): every bond's critical stretch is `σ_f/E`, so the body's tensile
//! strength is σ_f at any layer count, and a bond of the outermost layer that lies in the layer
//! breaks on its stretch extrapolated to the face, `s + (s − s')/2`, s' that of the parallel bond
//! one layer in (the layers' centres are Δx apart and the face is Δx/2 beyond the outer one). Under
//! a membrane strain `s = s'` and the rule is the plain one; under a curvature the extrapolation is
//! the outer fibre's strain `κ h/2`, so the first bond breaks at the moment of σ_f at any layer count.
//!
//! The kernels test every bond against `(1 − 1/n) σ_f/E` (their `s0`), the least stretch at which
//! one of these bonds can break in bending; this pass then restores, in the same step, the bonds they
//! broke in tension that the rule still holds, as crushing.rs does for its rate law. The rule is
//! symmetric in the bond's ends, so both slots decide alike, and no state is kept between steps.

use super::BondParams;
use crate::discretization::neighbors::{restore_broken, Families};
use crate::discretization::record::Rec;
use crate::discretization::thin;
use std::collections::HashMap;
use std::ops::Range;

/// No inward partner: the particle is not in an outermost layer (or its partner is missing).
const NONE: u32 = u32::MAX;

/// Per particle: the particle one layer in from it if it lies in an outermost layer of a thin
/// body held at the face, and which face (axis and side) that layer is.
pub struct Faces {
    inward: Vec<u32>,
    face: Vec<u8>,
}

/// Whether any body holds its flexural strength at the face (then `hold` runs after each force pass).
pub fn any(params: &[BondParams]) -> bool {
    params.iter().any(|p| p.failure.surface.is_finite())
}

impl Faces {
    /// The faces of the bodies (by `ranges`, in the model's particle order) whose criterion is held
    /// at the face; their particles must lie on their lattice.
    pub fn build(x0: &[[f64; 3]], ranges: &[Range<usize>], params: &[BondParams]) -> Result<Faces, String> {
        let mut inward = vec![NONE; x0.len()];
        let mut face = vec![0u8; x0.len()];
        for (r, p) in ranges.iter().zip(params).filter(|(_, p)| p.failure.surface.is_finite()) {
            let pts = &x0[r.clone()];
            let (keys, runs) = thin::runs_with_axis(pts, p.spacing).ok_or(
                "flexural_failure = \"surface\" needs particles on the body's lattice (a body built from a shape)",
            )?;
            let at: HashMap<[i64; 3], u32> = keys.iter().enumerate().map(|(k, &key)| (key, k as u32)).collect();
            for (k, (&(n, place, axis), key)) in runs.iter().zip(&keys).enumerate() {
                let n = n as usize;
                if !(2..=thin::MAX_LAYERS).contains(&n) || (place != 0 && place as usize != n - 1) {
                    continue;
                }
                let side = if place == 0 { 1 } else { -1 };
                let mut q = *key;
                q[axis as usize] += side;
                if let Some(&j) = at.get(&q) {
                    inward[r.start + k] = r.start as u32 + j;
                    face[r.start + k] = 2 * axis + (place != 0) as u8;
                }
            }
        }
        Ok(Faces { inward, face })
    }

    /// The partners one layer in of bond (i, j) if it lies in an outermost layer: both ends on the
    /// same face, at the same height along its axis.
    #[inline]
    fn inner_bond(&self, x0: &[[f64; 3]], i: usize, j: usize, spacing: f64) -> Option<(usize, usize)> {
        let (a, b) = (self.inward[i], self.inward[j]);
        if a == NONE || b == NONE || self.face[i] != self.face[j] {
            return None;
        }
        let axis = (self.face[i] / 2) as usize;
        ((x0[i][axis] - x0[j][axis]).abs() < 0.01 * spacing).then_some((a as usize, b as usize))
    }
}

/// Restore the bonds of bodies held at the face that broke in tension since `before` (the alive
/// bits before the force pass) and that the rule holds: `s + (s − s')/2 ≤ surface` for a bond in an
/// outermost layer, `s ≤ surface` for every other.
pub fn hold(
    x0: &[[f64; 3]],
    cur: &[Rec],
    faces: &Faces,
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    before: &[u8],
) {
    if before == &fam.alive[..] {
        return;
    }
    let held = |i: usize| params[body[i] as usize].failure.surface.is_finite();
    let dist = |a: usize, b: usize| {
        let d = [cur[b][0] - cur[a][0], cur[b][1] - cur[a][1], cur[b][2] - cur[a][2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    };
    restore_broken(fam, cur, before, held, |i, j, r, l| {
        let p = &params[body[i] as usize];
        if r <= l {
            return false; // broken in compression: final
        }
        let s = (r - l) / l;
        let at_face = match faces.inner_bond(x0, i, j, p.spacing) {
            Some((a, b)) => s + 0.5 * (s - (dist(a, b) - l) / l),
            None => s,
        };
        at_face <= p.failure.surface
    });
}

#[cfg(test)]
mod tests {
    use super::Faces;
    use crate::material::failure::Criterion;
    use crate::material::{BondParams, Model};

    fn params(surface: f64) -> BondParams {
        BondParams {
            model: Model::Pmb,
            c: 1.0,
            bulk: 1.0,
            shear: 1.0,
            inverse_length: false,
            horizon: 3.015,
            spacing: 1.0,
            failure: Criterion { s0: 1e-3, surface, ..Criterion::NEVER },
        }
    }

    /// A plate `layers` thick along z, 6 x 6 in plane, spacing 1.
    fn plate(layers: i64) -> Vec<[f64; 3]> {
        let mut v = Vec::new();
        for z in 0..layers {
            for y in 0..6 {
                for x in 0..6 {
                    v.push([x as f64, y as f64, z as f64]);
                }
            }
        }
        v
    }

    #[test]
    fn outer_layers_point_one_layer_in() {
        for layers in [2, 3, 4] {
            let x0 = plate(layers);
            let f = Faces::build(&x0, &[0..x0.len()], &[params(1e-3)]).unwrap();
            for (i, p) in x0.iter().enumerate() {
                let z = p[2] as i64;
                if z == 0 || z == layers - 1 {
                    let j = f.inward[i] as usize;
                    let dz = if z == 0 { 1.0 } else { -1.0 };
                    assert_eq!(x0[j], [p[0], p[1], p[2] + dz], "{layers} layers, particle {i}");
                    assert_eq!(f.face[i], 4 + (z != 0) as u8);
                } else {
                    assert_eq!(f.inward[i], super::NONE);
                }
            }
            // an in-plane bond of the bottom layer has its partner above; one across layers has none
            assert_eq!(f.inner_bond(&x0, 0, 1, 1.0), Some((36, 37)));
            assert_eq!(f.inner_bond(&x0, 0, 36, 1.0), None);
        }
        // a body not held at the face gets no faces
        let x0 = plate(3);
        let f = Faces::build(&x0, &[0..x0.len()], &[params(f64::INFINITY)]).unwrap();
        assert!(f.inward.iter().all(|&j| j == super::NONE));
    }
}
