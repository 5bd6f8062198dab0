//! Where the bodies in `[water]` float at rest (docs/theory.md §13b), for `icepd check`: each
//! particle a cube of its body's spacing, submerged by the engine's own fraction
//! (forces/water.rs `submerged_fraction`).

use super::case::CaseSpec;
use super::points::{pairwise_sum, Points};
use crate::forces::water::submerged_fraction;
use serde::Serialize;

/// A body in the water as placed and at rest.
#[derive(Clone, Debug, Serialize)]
pub struct Rest {
    pub name: String,
    /// kg.
    pub mass: f64,
    /// Submerged volume as placed, m³.
    pub submerged_volume: f64,
    /// Submerged volume at rest (its mass over the water's density; all of it if it sinks), m³.
    pub submerged_volume_at_rest: f64,
    /// The vertical shift that puts it at rest, m (up positive); `None` for a body denser than water.
    pub rest_shift: Option<f64>,
    /// m.
    pub spacing: f64,
}

fn submerged(z: &[f64], shift: f64, level: f64, a: f64, vol: &[f64]) -> f64 {
    let v: Vec<f64> = z.iter().zip(vol).map(|(&z, &v)| submerged_fraction(z + shift, level, a) * v).collect();
    pairwise_sum(&v)
}

/// Each body in the water at rest (none without water), by bisection of the shift over 100 halvings.
pub fn rest(case: &CaseSpec, pts: &Points) -> Vec<Rest> {
    let Some(w) = &case.water else { return Vec::new() };
    let mut out = Vec::new();
    for name in &w.bodies {
        let Some(k) = case.body_index(name) else { continue };
        let b = &case.bodies[k];
        let sel: Vec<usize> = (0..pts.x.len()).filter(|&i| pts.body[i] as usize == k).collect();
        let z: Vec<f64> = sel.iter().map(|&i| pts.x[i][2]).collect();
        let vol: Vec<f64> = sel.iter().map(|&i| pts.volume[i]).collect();
        let a = b.model.body.spacing;
        let total = pairwise_sum(&vol);
        let mass = b.model.material.density * total;
        let need = mass / w.density;
        let placed = submerged(&z, 0.0, w.level, a, &vol);
        let rest_shift = (need < total).then(|| {
            let top = z.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let bottom = z.iter().cloned().fold(f64::INFINITY, f64::min);
            let (mut lo, mut hi) = (w.level - top - a, w.level - bottom + a); // fully wet .. dry
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if submerged(&z, mid, w.level, a, &vol) > need {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        });
        out.push(Rest {
            name: name.clone(),
            mass,
            submerged_volume: placed,
            submerged_volume_at_rest: need.min(total),
            rest_shift,
            spacing: a,
        });
    }
    out
}
