//! Particle–structure contact (docs/physics.md §9): each structure keeps the particles within its skin as
//! candidates, applies the penalty and friction force of `structure::contact_force` to those touching
//! it, and sums the force and moment the particles exert on it.

use crate::contact::skin::Skin;
use crate::contact::structure::{contact_force, Pose, Structure};
use crate::discretization::record::Rec;
use crate::geometry::vec3::{add, cross, norm, scale, sub, V3};
use rayon::prelude::*;

/// Gaps are tracked up to this many skin widths: particles farther away count as this far.
const MARGIN_CAP: f64 = 16.0;

/// The largest f32 not above `x` (x > 0), so a stored margin never overstates a gap.
fn round_down(x: f64) -> f32 {
    let m = x as f32;
    if m as f64 > x {
        f32::from_bits(m.to_bits() - 1)
    } else {
        m
    }
}

/// The first particle found deeper inside a structure than its allowed depth.
#[derive(Clone, Debug, PartialEq)]
pub struct Penetration {
    pub structure: usize,
    pub particle: usize,
    pub depth: f64,
    pub step: u64,
}

/// What the contact pass needs of each particle and body.
pub struct ParticleView<'a> {
    pub cur: &'a [Rec],
    pub vel: &'a [[f64; 3]],
    pub vol: &'a [f64],
    pub body: &'a [u16],
    /// Contact radius (half the lattice spacing) and density per body.
    pub radius: &'a [f64],
    pub density: &'a [f64],
}

pub struct StructureContact {
    pub structures: Vec<Structure>,
    /// Candidate particles per structure, ascending.
    candidates: Vec<Vec<u32>>,
    /// Per structure and particle, the gap to the surface at the build (rounded down, capped at
    /// `MARGIN_CAP` skins; infinite for candidates), and its smallest value.
    margin: Vec<Vec<f32>>,
    min_margin: Vec<f64>,
    built: Vec<Pose>,
    /// Bound on the particles' distance from each pivot at the build.
    spread: Vec<f64>,
    skin: Skin,
    /// Skin width (m).
    pub width: f64,
    /// Force and moment (about the current pivot) of the particles on each structure, last step.
    pub resultant: Vec<[f64; 6]>,
    /// Time integral of `resultant` since it was last taken (`take_impulses`), N·s and N·m·s.
    pub impulse: Vec<[f64; 6]>,
    pub penetration: Option<Penetration>,
    /// A centre may sink this share of its radius below the surface before the run is stopped.
    pub depth_limit: f64,
    pub rebuilds: u64,
    buf: Vec<(V3, V3)>,
}

impl StructureContact {
    pub fn new(width: f64) -> StructureContact {
        StructureContact {
            structures: Vec::new(),
            candidates: Vec::new(),
            margin: Vec::new(),
            min_margin: Vec::new(),
            built: Vec::new(),
            spread: Vec::new(),
            skin: Skin::new(),
            width,
            resultant: Vec::new(),
            impulse: Vec::new(),
            penetration: None,
            depth_limit: 0.5,
            rebuilds: 0,
            buf: Vec::new(),
        }
    }

    pub fn push(&mut self, s: Structure) {
        self.structures.push(s);
        self.resultant.push([0.0; 6]);
        self.impulse.push([0.0; 6]);
        self.skin.invalidate();
    }

    pub fn is_empty(&self) -> bool {
        self.structures.is_empty()
    }

    /// Forget the candidate lists (after a state restore).
    pub fn invalidate(&mut self) {
        self.skin.invalidate();
    }

    /// The lists stay valid while no particle outside them can have closed its gap: each one's
    /// displacement plus the structure's travel stays below its own margin (one global test first).
    fn valid(&self, cur: &[Rec], poses: &[Pose]) -> bool {
        if self.skin.stale() {
            return false;
        }
        let d = self.skin.max_displacement;
        (0..self.structures.len()).all(|k| {
            let (s, b, p) = (&self.structures[k], &self.built[k], &poses[k]);
            let travel = s.travel_bound(b, p, self.spread[k] + d + norm(sub(p.shift, b.shift)));
            d + travel < self.min_margin[k] || self.skin.fits(cur, &self.margin[k], travel)
        })
    }

    fn rebuild(&mut self, p: &ParticleView, poses: &[Pose]) {
        self.candidates.clear();
        self.built = poses.to_vec();
        self.spread.clear();
        self.margin.clear();
        self.min_margin.clear();
        for (s, pose) in self.structures.iter().zip(poses) {
            let pivot = s.pivot_at(pose);
            let (width, cap) = (self.width, MARGIN_CAP * self.width);
            let margin: Vec<f32> = (0..p.cur.len())
                .into_par_iter()
                .with_min_len(1024)
                .map(|i| {
                    let c = &p.cur[i];
                    let r = p.radius[p.body[i] as usize];
                    let gap = s.proximity(pose, [c[0], c[1], c[2]], r + cap).map_or(cap, |q| (q.distance - r).min(cap));
                    if gap < width {
                        f32::INFINITY
                    } else {
                        round_down(gap)
                    }
                })
                .collect();
            let cand: Vec<u32> = (0..p.cur.len() as u32).filter(|&i| margin[i as usize] == f32::INFINITY).collect();
            let least = margin.par_iter().cloned().reduce(|| f32::INFINITY, f32::min) as f64;
            let rotating = s.spec.angular_velocity.iter().any(|&w| w != 0.0);
            let spread = if rotating {
                p.cur
                    .par_iter()
                    .map(|c| norm(sub([c[0], c[1], c[2]], pivot)))
                    .reduce(|| 0.0, f64::max)
                    .min(s.reach_from_pivot())
            } else {
                0.0
            };
            self.candidates.push(cand);
            self.margin.push(margin);
            self.min_margin.push(least);
            self.spread.push(spread);
        }
        self.skin.reset(p.cur);
        self.rebuilds += 1;
    }

    /// Add `resultant · dt` to each structure's impulse (once per step, after the forces).
    pub fn accumulate(&mut self, dt: f64) {
        for (j, r) in self.impulse.iter_mut().zip(&self.resultant) {
            for a in 0..6 {
                j[a] += r[a] * dt;
            }
        }
    }

    /// The impulses since the last call, reset to zero: divided by the elapsed time they are the
    /// mean force and moment over it, free of the aliasing of sampling `resultant` (contact is
    /// intermittent where ice crushes).
    pub fn take_impulses(&mut self) -> Vec<[f64; 6]> {
        std::mem::replace(&mut self.impulse, vec![[0.0; 6]; self.structures.len()])
    }

    /// Add the contact force densities to `force` and record each structure's resultant.
    pub fn apply(&mut self, p: &ParticleView, t: f64, dt: f64, step: u64, force: &mut [[f64; 3]]) {
        let poses: Vec<Pose> = self.structures.iter().map(|s| s.pose(t)).collect();
        self.skin.measure(p.cur);
        if !self.valid(p.cur, &poses) {
            self.rebuild(p, &poses);
        }
        for (k, s) in self.structures.iter().enumerate() {
            let pose = &poses[k];
            let cand = &self.candidates[k];
            let limit = self.depth_limit;
            let fault = std::sync::Mutex::new(None::<(usize, f64)>);
            let other = &*force;
            cand.par_iter()
                .with_min_len(256)
                .map(|&i| {
                    let i = i as usize;
                    let b = p.body[i] as usize;
                    let c = &p.cur[i];
                    let y = [c[0], c[1], c[2]];
                    let r = p.radius[b];
                    let Some(q) = s.proximity(pose, y, r) else {
                        return ([0.0; 3], y);
                    };
                    if q.distance < -limit * r {
                        let mut f = fault.lock().unwrap();
                        if f.is_none_or(|(j, _)| i < j) {
                            *f = Some((i, -q.distance));
                        }
                    }
                    let v_rel = sub(p.vel[i], s.velocity_at(pose, q.point));
                    let mass = p.density[b] * p.vol[i];
                    let f_other = scale(other[i], p.vol[i]);
                    (contact_force(&q, r, s.stiffness[b], &s.spec, v_rel, mass, dt, f_other), q.point)
                })
                .collect_into_vec(&mut self.buf);
            if let (None, Some((i, depth))) = (&self.penetration, fault.into_inner().unwrap()) {
                self.penetration = Some(Penetration { structure: k, particle: i, depth, step });
            }
            // serial sums in candidate order: zero contributions of idle candidates change nothing
            let pivot = s.pivot_at(pose);
            let mut res = [0.0; 6];
            for (&i, &(f, point)) in cand.iter().zip(&self.buf) {
                if f == [0.0; 3] {
                    continue;
                }
                let i = i as usize;
                let inv_v = 1.0 / p.vol[i];
                force[i] = add(force[i], scale(f, inv_v));
                let m = cross(sub(point, pivot), f);
                for a in 0..3 {
                    res[a] -= f[a];
                    res[3 + a] -= m[a];
                }
            }
            self.resultant[k] = res;
        }
    }

    pub fn candidates(&self) -> usize {
        self.candidates.iter().map(|c| c.len()).sum()
    }

    pub fn bytes(&self) -> usize {
        self.skin.bytes()
            + self.candidates.iter().map(|c| c.capacity() * 4).sum::<usize>()
            + self.margin.iter().map(|m| m.capacity() * 4).sum::<usize>()
            + self.buf.capacity() * 48
    }
}
