//! Where things start (docs/case-format.md): bodies placed apart, regions that select particles,
//! boundaries that do not prescribe one component twice differently, and no particle inside a
//! structure. Each refusal names the case key.

use super::case::{BodyShape, CaseSpec};
use super::points::Points;
use super::text::{g, quoted};
use crate::contact::cell_pairs::closest_across_bodies;
use crate::contact::structure::Structure;
use crate::discretization::record::Rec;
use crate::error::Error;
use crate::geometry::shape::Shape;
use crate::geometry::vec3::V3;

/// Particles of two bodies placed closer than this share of `r_i + r_j` (touching: 1) overlap: the
/// contact distance of a pair follows where it was placed (docs/physics.md §4), so overlapping
/// bodies would sit inside each other, pushed apart by nothing.
pub const OVERLAP: f64 = 0.5;

/// Each body's contact radius, half its spacing.
pub fn contact_radius(case: &CaseSpec) -> Vec<f64> {
    case.bodies.iter().map(|b| 0.5 * b.model.body.spacing).collect()
}

fn at(p: V3) -> String {
    format!("({}, {}, {}) m", g(p[0], 4), g(p[1], 4), g(p[2], 4))
}

/// Refuse bodies placed overlapping: a particle inside another body's shape (and none of its
/// holes), or particles of two bodies nearer than `OVERLAP (r_i + r_j)`.
pub fn overlap(case: &CaseSpec, pts: &Points) -> Result<(), Error> {
    if case.bodies.len() < 2 {
        return Ok(());
    }
    for (index, b) in case.bodies.iter().enumerate() {
        let BodyShape::Lattice(shape) = &b.shape else { continue };
        let hit = (0..pts.x.len()).find(|&k| {
            let p = pts.x[k];
            pts.body[k] as usize != index && shape.contains(p) && !b.holes.iter().any(|h| h.contains(p))
        });
        if let Some(k) = hit {
            return Err(Error::invalid(
                format!("bodies.{}.shape", b.name),
                format!(
                    "overlaps body {}: its particle at {} lies inside this shape; place the bodies touching or apart",
                    quoted(&case.bodies[pts.body[k] as usize].name),
                    at(pts.x[k])
                ),
            ));
        }
    }
    let radius = contact_radius(case);
    let cur: Vec<Rec> = pts.x.iter().map(|p| Rec([p[0], p[1], p[2], 0.0])).collect();
    let most = OVERLAP * radius.iter().cloned().fold(0.0, f64::max);
    if let Some((i, j, d)) = closest_across_bodies(&cur, &pts.body, |i| OVERLAP * radius[pts.body[i] as usize], most) {
        let (a, b) = (pts.body[i] as usize, pts.body[j] as usize);
        return Err(Error::invalid(
            format!("bodies.{}", case.bodies[b].name),
            format!(
                "overlaps body {}: a particle of each {} m apart near {}, under half the {} m of particles placed touching; place the bodies touching or apart",
                quoted(&case.bodies[a].name),
                g(d, 3),
                at(pts.x[i]),
                g(radius[a] + radius[b], 3)
            ),
        ));
    }
    Ok(())
}

/// The particles of body `body` (of ids `ids`, at `x`) inside `region`; refused naming `key.region`
/// if none.
pub fn select(
    case: &CaseSpec,
    region: &Shape,
    body: &str,
    key: &str,
    x: &[V3],
    ids: &[u16],
) -> Result<Vec<u32>, Error> {
    let index = case.body_index(body).ok_or_else(|| Error::invalid(key, format!("no body {}", quoted(body))))?;
    let sel: Vec<u32> =
        (0..x.len()).filter(|&i| ids[i] as usize == index && region.contains(x[i])).map(|i| i as u32).collect();
    if sel.is_empty() {
        return Err(Error::invalid(format!("{key}.region"), format!("selects no particle of body {}", quoted(body))));
    }
    Ok(sel)
}

/// Each boundary's particles (`select`), refusing a particle whose component two boundaries
/// prescribe differently (a fixed component and a prescribed velocity, or two velocities or time
/// functions): only one of them could act. Two that agree (fixed edges meeting at a corner) may
/// overlap; each reports the reaction of all its particles.
pub fn boundary_selections(case: &CaseSpec, x: &[V3], ids: &[u16]) -> Result<Vec<Vec<u32>>, Error> {
    let bcs = &case.boundaries;
    let sels =
        bcs.iter().map(|bc| select(case, &bc.region, &bc.body, &bc.spec.key, x, ids)).collect::<Result<Vec<_>, _>>()?;
    for (c, axis) in ["x", "y", "z"].iter().enumerate() {
        let mut owner: Vec<i64> = vec![-1; x.len()];
        for (k, (bc, sel)) in bcs.iter().zip(&sels).enumerate() {
            if !bc.spec.mask[c] {
                continue;
            }
            let mut others: Vec<i64> = sel.iter().map(|&i| owner[i as usize]).filter(|&o| o >= 0).collect();
            others.sort_unstable();
            others.dedup();
            for o in others {
                let a = &bcs[o as usize].spec;
                let b = &bc.spec;
                // both fixed, or the same velocity under the same time function
                let same = a.velocity[c] == b.velocity[c] && (b.velocity[c] == 0.0 || a.time == b.time);
                if !same {
                    let n = sel.iter().filter(|&&i| owner[i as usize] == o).count();
                    let what = match a.name.as_deref().filter(|n| !n.is_empty()) {
                        Some(name) => format!("{} ({})", a.key, quoted(name)),
                        None => a.key.clone(),
                    };
                    return Err(Error::invalid(
                        &b.key,
                        format!(
                            "prescribes {axis} on {n} particles that {what} also prescribes, differently; a particle's component can follow one prescription (make the regions disjoint)"
                        ),
                    ));
                }
            }
            for &i in sel {
                owner[i as usize] = k as i64;
            }
        }
    }
    Ok(sels)
}

/// Refuse a structure that particles start inside of, or pressed into (`StartOverlap::refusal`),
/// without building the model (`icepd check`).
pub fn structures_start(case: &CaseSpec, pts: &Points) -> Result<(), Error> {
    let radius = contact_radius(case);
    for spec in &case.structures {
        let key = format!("{}.shape", spec.key);
        let name = spec.name.clone();
        let s = Structure::new(spec.clone(), vec![1.0]).map_err(|why| Error::invalid(&key, why))?;
        let r = |i: usize| radius[pts.body[i] as usize];
        if let Some(why) = s.start_overlap(0.0, pts.x.len(), |i| pts.x[i], r).refusal(&name, &pts.x) {
            return Err(Error::invalid(key, why));
        }
    }
    Ok(())
}
