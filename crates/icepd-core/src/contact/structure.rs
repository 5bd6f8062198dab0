//! Rigid structures: a surface (primitive or closed triangle mesh, through parry3d) with a prescribed
//! translation and rotation about a pivot, scaled by a time function (case-format.md `[structures]`).
//!
//! A structure's reference placement maps shape-local points `l` to the world as `X = R0 l + c0`; at
//! time t it has moved to `x = R(θ(t)) (X − p) + p + T(t)` with `T = v F(t)`, `θ = ω F(t)` and
//! `F(t) = ∫ f` of its time function (time_fn.rs), so the motion needs no stored state.

use crate::geometry::shape::Shape;
use crate::geometry::shells::Shells;
use crate::spec::StructureSpec;
use parry3d_f64::math::Vector;
use parry3d_f64::shape::SharedShape;
use rayon::prelude::*;

pub use crate::geometry::vec3::V3;
use crate::geometry::vec3::{add, cross, dot, norm, scale, sub};

/// A 3x3 rotation, rows first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rot(pub [V3; 3]);

impl Rot {
    pub const IDENTITY: Rot = Rot([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);

    /// Rotation by the vector `θ` (axis θ/|θ|, angle |θ|), Rodrigues' formula.
    pub fn from_vector(t: V3) -> Rot {
        let a = norm(t);
        if a == 0.0 {
            return Rot::IDENTITY;
        }
        let k = scale(t, 1.0 / a);
        let (s, c) = a.sin_cos();
        let v = 1.0 - c;
        Rot([
            [c + k[0] * k[0] * v, k[0] * k[1] * v - k[2] * s, k[0] * k[2] * v + k[1] * s],
            [k[1] * k[0] * v + k[2] * s, c + k[1] * k[1] * v, k[1] * k[2] * v - k[0] * s],
            [k[2] * k[0] * v - k[1] * s, k[2] * k[1] * v + k[0] * s, c + k[2] * k[2] * v],
        ])
    }

    /// The rotation taking the unit vector `a` onto the unit vector `b`.
    pub fn between(a: V3, b: V3) -> Rot {
        let c = cross(a, b);
        let s = norm(c);
        let d = dot(a, b);
        if s < 1e-15 {
            if d > 0.0 {
                return Rot::IDENTITY;
            }
            // half turn about any axis perpendicular to a
            let p = if a[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
            let q = cross(a, p);
            return Rot::from_vector(scale(q, std::f64::consts::PI / norm(q)));
        }
        Rot::from_vector(scale(c, s.atan2(d) / s))
    }

    pub fn apply(&self, x: V3) -> V3 {
        [dot(self.0[0], x), dot(self.0[1], x), dot(self.0[2], x)]
    }

    /// `Rᵀ x`.
    pub fn apply_inverse(&self, x: V3) -> V3 {
        let m = &self.0;
        [
            m[0][0] * x[0] + m[1][0] * x[1] + m[2][0] * x[2],
            m[0][1] * x[0] + m[1][1] * x[1] + m[2][1] * x[2],
            m[0][2] * x[0] + m[1][2] * x[1] + m[2][2] * x[2],
        ]
    }
}

/// Where a particle's centre lies relative to a structure's surface, in world coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Proximity {
    /// Signed distance from the surface, positive outside.
    pub distance: f64,
    /// Outward unit normal at the closest surface point.
    pub normal: V3,
    /// The closest surface point.
    pub point: V3,
}

/// A structure's pose at one time.
#[derive(Clone, Copy, Debug)]
pub struct Pose {
    pub rot: Rot,
    pub shift: V3,
    pub theta: V3,
    /// Time-function factor f(t) on the prescribed velocities.
    pub factor: f64,
}

pub struct Structure {
    /// What the case asked for (spec/structure.rs): motion, friction, surface.
    pub spec: StructureSpec,
    shape: Shells,
    /// Reference placement of the shape's local frame.
    place_rot: Rot,
    place_origin: V3,
    /// Penalty stiffness per particle (N/m) for each body.
    pub stiffness: Vec<f64>,
    /// Half-extent of the shape's local bounding box about its origin (infinite for a plane).
    reach: f64,
}

pub(crate) fn vec(a: V3) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

/// A structure's surface as shells (a primitive, or a mesh's connected parts), their placement
/// (rotation, origin) and their reach (or a message why not).
fn shells(shape: &Shape) -> Result<(Shells, Rot, V3, f64), String> {
    Ok(match shape {
        Shape::Plane { point, normal } => {
            let n = norm(*normal);
            if !(n > 0.0) {
                return Err("plane normal is zero".into());
            }
            (Shells::one(SharedShape::halfspace(vec(scale(*normal, 1.0 / n)))), Rot::IDENTITY, *point, f64::INFINITY)
        }
        Shape::Box { min, max } => {
            let h = scale(sub(*max, *min), 0.5);
            if h.iter().any(|&x| !(x > 0.0)) {
                return Err("box max must exceed min in every component".into());
            }
            (Shells::one(SharedShape::cuboid(h[0], h[1], h[2])), Rot::IDENTITY, scale(add(*min, *max), 0.5), norm(h))
        }
        Shape::Cylinder { base, axis, radius, length } => {
            let a = norm(*axis);
            if !(a > 0.0) || !(*radius > 0.0) || !(*length > 0.0) {
                return Err("cylinder needs a non-zero axis and positive radius and length".into());
            }
            let u = scale(*axis, 1.0 / a);
            let centre = add(*base, scale(u, 0.5 * length));
            // parry's cylinder runs along its local y axis
            let r0 = Rot::between([0.0, 1.0, 0.0], u);
            (
                Shells::one(SharedShape::cylinder(0.5 * length, *radius)),
                r0,
                centre,
                (radius * radius + 0.25 * length * length).sqrt(),
            )
        }
        Shape::Sphere { center, radius } => {
            if !(*radius > 0.0) {
                return Err("sphere radius must be positive".into());
            }
            (Shells::one(SharedShape::ball(*radius)), Rot::IDENTITY, *center, *radius)
        }
        Shape::Mesh { vertices, triangles } => {
            if triangles.is_empty() {
                return Err("mesh has no triangles".into());
            }
            if let Some(t) = triangles.iter().find(|t| t.iter().any(|&k| k as usize >= vertices.len())) {
                return Err(format!("triangle {t:?} refers to a vertex that does not exist"));
            }
            let (lo, hi) = shape.bounds();
            let c = scale(add(lo, hi), 0.5);
            let verts: Vec<V3> = vertices.iter().map(|v| sub(*v, c)).collect();
            (Shells::mesh(&verts, triangles)?, Rot::IDENTITY, c, 0.5 * norm(sub(hi, lo)))
        }
    })
}

impl Structure {
    /// Build from its spec, with a penalty stiffness per body (N/m); a message why not.
    pub fn new(spec: StructureSpec, stiffness: Vec<f64>) -> Result<Structure, String> {
        let (shape, place_rot, place_origin, reach) = shells(&spec.shape)?;
        Ok(Structure { spec, shape, place_rot, place_origin, stiffness, reach })
    }

    pub fn pose(&self, t: f64) -> Pose {
        let f = self.spec.time.integral(t);
        let theta = scale(self.spec.angular_velocity, f);
        Pose {
            rot: Rot::from_vector(theta),
            shift: scale(self.spec.velocity, f),
            theta,
            factor: self.spec.time.value(t),
        }
    }

    /// The pivot's current position.
    pub fn pivot_at(&self, pose: &Pose) -> V3 {
        add(self.spec.pivot, pose.shift)
    }

    /// Velocity of the structure's material point at world position `y`.
    pub fn velocity_at(&self, pose: &Pose, y: V3) -> V3 {
        let r = sub(y, self.pivot_at(pose));
        scale(add(self.spec.velocity, cross(self.spec.angular_velocity, r)), pose.factor)
    }

    /// Largest distance any point of the structure can have travelled between two poses, for points
    /// within `radius` of the pivot (rotation arcs are bounded by |Δθ| r; the axis is fixed).
    pub fn travel_bound(&self, a: &Pose, b: &Pose, radius: f64) -> f64 {
        norm(sub(b.shift, a.shift)) + norm(sub(b.theta, a.theta)) * radius
    }

    /// A distance from the pivot that bounds the structure's own points (infinite for a plane).
    pub fn reach_from_pivot(&self) -> f64 {
        self.reach + norm(sub(self.place_origin, self.spec.pivot))
    }

    /// `y` in the shape's own frame, its closest surface point there and whether it lies inside,
    /// when it lies within `max_dist` of the surface (or inside it, when `max_dist` is infinite).
    fn local_projection(&self, pose: &Pose, y: V3, max_dist: f64) -> Option<(V3, V3, bool)> {
        let x_ref = add(pose.rot.apply_inverse(sub(y, self.pivot_at(pose))), self.spec.pivot);
        let l = self.place_rot.apply_inverse(sub(x_ref, self.place_origin));
        let (p, inside) = self.shape.project(l, max_dist)?;
        Some((l, p, inside))
    }

    /// Signed distance, normal and closest point of `y` when it lies within `max_dist` of the surface
    /// (or inside it, when `max_dist` is infinite). `None` further away.
    pub fn proximity(&self, pose: &Pose, y: V3, max_dist: f64) -> Option<Proximity> {
        let (l, p, is_inside) = self.local_projection(pose, y, max_dist)?;
        let d = sub(l, p);
        let dist = norm(d);
        if !(dist > 0.0) {
            return None; // on the surface exactly: no defined normal, and no penetration to resist
        }
        let (sd, n_local) = if is_inside { (-dist, scale(d, -1.0 / dist)) } else { (dist, scale(d, 1.0 / dist)) };
        let to_world = |v: V3| pose.rot.apply(self.place_rot.apply(v));
        let point_ref = add(self.place_rot.apply(p), self.place_origin);
        let point = add(add(pose.rot.apply(sub(point_ref, self.spec.pivot)), self.spec.pivot), pose.shift);
        Some(Proximity { distance: sd, normal: to_world(n_local), point })
    }

    /// Whether `y` (world, at `pose`) lies inside the structure.
    pub fn contains(&self, pose: &Pose, y: V3) -> bool {
        self.proximity(pose, y, f64::INFINITY).is_some_and(|p| p.distance < 0.0)
    }

    /// How the `n` particles (centres `centre(i)`, contact radii `radius(i)`) meet the structure at
    /// time `t`: those whose centre lies inside it, and those outside but closer than their radius
    /// (pressed into it at the start, by `radius − distance`).
    pub fn start_overlap(
        &self,
        t: f64,
        n: usize,
        centre: impl Fn(usize) -> V3 + Sync,
        radius: impl Fn(usize) -> f64 + Sync,
    ) -> StartOverlap {
        let pose = self.pose(t);
        let found: Vec<(u32, f64, f64)> = (0..n)
            .into_par_iter()
            .filter_map(|i| {
                let (y, r) = (centre(i), radius(i));
                let (l, p, inside) = self.local_projection(&pose, y, f64::INFINITY)?;
                let dist = norm(sub(l, p));
                // a centre on the surface exactly overlaps by its whole radius
                (inside || dist < r).then_some((
                    i as u32,
                    if inside && dist > 0.0 { f64::INFINITY } else { 1.0 - dist / r },
                    r,
                ))
            })
            .collect();
        let inside: Vec<u32> = found.iter().filter(|f| f.1.is_infinite()).map(|f| f.0).collect();
        let pressed: Vec<(u32, f64, f64)> = found.into_iter().filter(|f| f.1.is_finite()).collect();
        StartOverlap { inside, pressed }
    }
}

impl Structure {
    /// The least gap `distance − radius` between the structure at time `t` and the particles
    /// (centres `pts`, contact radii `radius`; negative for one inside or pressed into it), exactly:
    /// a sparse pass bounds it, and a full pass looks only that far (`icepd check`'s warning of a
    /// structure that never reaches a body).
    pub fn clearance(&self, t: f64, pts: &[V3], radius: &[f64]) -> f64 {
        let pose = self.pose(t);
        let gap = |i: usize, reach: f64| {
            self.local_projection(&pose, pts[i], reach).map(|(l, p, inside)| {
                let d = norm(sub(l, p));
                (if inside { -d } else { d }) - radius[i]
            })
        };
        let stride = (pts.len() / 4096).max(1);
        let bound = (0..pts.len())
            .into_par_iter()
            .step_by(stride)
            .filter_map(|i| gap(i, f64::INFINITY))
            .reduce(|| f64::INFINITY, f64::min);
        if !bound.is_finite() {
            return bound;
        }
        let rmax = radius.iter().cloned().fold(0.0, f64::max);
        let reach = bound.max(0.0) + rmax;
        (0..pts.len()).into_par_iter().filter_map(|i| gap(i, reach)).reduce(|| bound, f64::min)
    }
}

/// Particles that meet a structure at the start (`Structure::start_overlap`).
pub struct StartOverlap {
    /// Centres inside the structure.
    pub inside: Vec<u32>,
    /// Centres outside, closer than the particle's radius: index, overlap as a share of it, radius.
    pub pressed: Vec<(u32, f64, f64)>,
}

impl StartOverlap {
    /// Overlaps up to this share of the radius are accepted: a body placed touching a structure, with
    /// the numbers rounded (three_point_bending.toml's indenter overlaps by 0.01%). Deeper ones
    /// start with the stiff penalty spring loaded and fling particles off: a 20% overlap shattered
    /// a resting 40 mm ice block within 10 µs.
    pub const ACCEPTED: f64 = 1e-3;

    /// Why the structure `name` cannot start where it is, if it cannot; `x0` gives the reference
    /// positions for the message.
    pub fn refusal(&self, name: &str, x0: &[[f64; 3]]) -> Option<String> {
        let at = |i: u32| {
            let p = x0[i as usize];
            format!("({:.4e}, {:.4e}, {:.4e}) m", p[0], p[1], p[2])
        };
        if let Some(&i) = self.inside.first() {
            return Some(format!(
                "{} particle(s) start inside structure {name:?} (the first at {}); move the structure or the body apart",
                self.inside.len(),
                at(i)
            ));
        }
        let deep: Vec<&(u32, f64, f64)> = self.pressed.iter().filter(|p| p.1 > Self::ACCEPTED).collect();
        let worst = deep.iter().cloned().fold(None, |w: Option<&(u32, f64, f64)>, p| match w {
            Some(w) if w.1 >= p.1 => Some(w),
            _ => Some(p),
        })?;
        Some(format!(
            "{} particle(s) start pressed into structure {name:?}, closer to it than their contact radius (the deepest by {:.3e} m, {:.2}% of its radius {:.3e} m, at {}); move the structure or the body apart by that much",
            deep.len(),
            worst.1 * worst.2,
            100.0 * worst.1,
            worst.2,
            at(worst.0)
        ))
    }
}

/// The contact force on one particle (N): a penalty `k (r − d)` along the outward normal when the
/// particle's centre is closer than its radius `r` to the surface (or, as a constraint, the force that
/// puts it back on the surface within the step, never pulling), and Coulomb friction (docs/physics.md
/// §9): the tangential force that would stop the particle sliding on the surface within the step,
/// given the tangential part of the other forces on it `f_other` (bonds hold it back or drive it),
/// while that is at most `μ_s F_n`; beyond, it slides against that direction with `μ F_n`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn contact_force(
    prox: &Proximity,
    radius: f64,
    stiffness: f64,
    surface: &StructureSpec,
    v_rel: V3,
    mass: f64,
    dt: f64,
    f_other: V3,
) -> V3 {
    let pen = radius - prox.distance;
    if !(pen > 0.0) {
        return [0.0; 3];
    }
    let fn_mag = if surface.constraint {
        // the push that leaves the particle on the surface at the next step: velocity Verlet moves
        // it by dt v + dt² a along n (v its half-step velocity relative to the surface)
        let hold = mass * (pen - dt * dot(v_rel, prox.normal)) / (dt * dt) - dot(f_other, prox.normal);
        if !(hold > 0.0) {
            return [0.0; 3];
        }
        hold
    } else {
        stiffness * pen
    };
    let mut f = scale(prox.normal, fn_mag);
    let (kinetic, stat) = (surface.friction, surface.static_friction.unwrap_or(surface.friction));
    if kinetic > 0.0 || stat > 0.0 {
        let n = prox.normal;
        let tangential = |v: V3| sub(v, scale(n, dot(v, n)));
        let stop = add(scale(tangential(v_rel), mass / dt), tangential(f_other));
        let s = norm(stop);
        if s > 0.0 {
            // sticks while stopping takes at most μ_s F_n, else slides at μ F_n
            let held = if s <= stat * fn_mag { s } else { kinetic * fn_mag };
            f = sub(f, scale(stop, held / s));
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::time_fn::TimeFn;

    fn close(a: V3, b: V3, tol: f64) -> bool {
        norm(sub(a, b)) < tol
    }

    #[test]
    fn rotations() {
        let r = Rot::from_vector([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        assert!(close(r.apply([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], 1e-15));
        assert!(close(r.apply_inverse([0.0, 1.0, 0.0]), [1.0, 0.0, 0.0], 1e-15));
        for (a, b) in [
            ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            ([0.0, 1.0, 0.0], [0.0, -1.0, 0.0]),
            ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ] {
            assert!(close(Rot::between(a, b).apply(a), b, 1e-14));
        }
    }

    fn fixed(g: Shape) -> Structure {
        Structure::new(StructureSpec::fixed("s", g), vec![1.0]).unwrap()
    }

    #[test]
    fn primitive_distances() {
        let p0 = fixed(Shape::Plane { point: [0.0, 0.0, 1.0], normal: [0.0, 0.0, 2.0] });
        let pose = p0.pose(0.0);
        let q = p0.proximity(&pose, [3.0, 4.0, 1.25], 1.0).unwrap();
        assert!((q.distance - 0.25).abs() < 1e-15 && close(q.normal, [0.0, 0.0, 1.0], 1e-15));
        let q = p0.proximity(&pose, [3.0, 4.0, 0.9], 1.0).unwrap();
        assert!((q.distance + 0.1).abs() < 1e-14 && close(q.normal, [0.0, 0.0, 1.0], 1e-15));
        assert!(p0.proximity(&pose, [0.0, 0.0, 3.0], 1.0).is_none());

        // a cylinder along x: distance from its axis minus the radius
        let c = fixed(Shape::Cylinder { base: [0.0, 0.0, 0.0], axis: [1.0, 0.0, 0.0], radius: 0.5, length: 4.0 });
        let q = c.proximity(&c.pose(0.0), [2.0, 0.0, 0.8], 1.0).unwrap();
        assert!((q.distance - 0.3).abs() < 1e-12 && close(q.normal, [0.0, 0.0, 1.0], 1e-12), "{q:?}");
        assert!(c.contains(&c.pose(0.0), [3.9, 0.1, 0.1]) && !c.contains(&c.pose(0.0), [4.1, 0.0, 0.0]));

        let s = fixed(Shape::Sphere { center: [1.0, 1.0, 1.0], radius: 1.0 });
        let q = s.proximity(&s.pose(0.0), [1.0, 1.0, 1.5], 2.0).unwrap();
        assert!((q.distance + 0.5).abs() < 1e-14 && close(q.normal, [0.0, 0.0, 1.0], 1e-14));
    }

    /// A closed cube mesh behaves like the box primitive.
    #[test]
    fn mesh_matches_box() {
        let m = fixed(crate::geometry::shape::tests::unit_cube());
        let b = fixed(Shape::Box { min: [0.0; 3], max: [1.0; 3] });
        for y in [[0.5, 0.5, 1.2], [0.5, 0.5, 0.9], [1.1, 0.3, 0.4], [0.2, 0.05, 0.5], [-0.1, 0.5, 0.5]] {
            let (a, c) = (m.proximity(&m.pose(0.0), y, 1.0).unwrap(), b.proximity(&b.pose(0.0), y, 1.0).unwrap());
            assert!((a.distance - c.distance).abs() < 1e-12, "{y:?}: {a:?} vs {c:?}");
            assert!(close(a.normal, c.normal, 1e-12));
        }
    }

    #[test]
    fn moving_structure() {
        // a sphere translating along x and spinning about z through its centre
        let spec = StructureSpec {
            velocity: [2.0, 0.0, 0.0],
            angular_velocity: [0.0, 0.0, 1.0],
            time: TimeFn::Ramp { duration: 1.0 },
            ..StructureSpec::fixed("s", Shape::Sphere { center: [0.0; 3], radius: 1.0 })
        };
        let s = Structure::new(spec, vec![1.0]).unwrap();
        let pose = s.pose(2.0); // F = 1.5
        assert!(close(s.pivot_at(&pose), [3.0, 0.0, 0.0], 1e-15));
        let q = s.proximity(&pose, [3.0, 0.0, 1.5], 1.0).unwrap();
        assert!((q.distance - 0.5).abs() < 1e-14);
        assert!(close(s.velocity_at(&pose, [3.0, 1.0, 0.0]), [1.0, 0.0, 0.0], 1e-15));
    }

    #[test]
    fn penalty_and_friction() {
        let prox = Proximity { distance: 0.3, normal: [0.0, 0.0, 1.0], point: [0.0; 3] };
        let none = [0.0; 3];
        let mu =
            StructureSpec { friction: 0.5, ..StructureSpec::fixed("s", Shape::Sphere { center: none, radius: 1.0 }) };
        // sliding: μ F_n against the sliding (F_n = 100 · 0.2 = 20)
        let f = contact_force(&prox, 0.5, 100.0, &mu, [1.0, 0.0, -1.0], 100.0, 1.0, none);
        assert!(close(f, [-10.0, 0.0, 20.0], 1e-12));
        // never more than what stops the sliding in the step
        let f = contact_force(&prox, 0.5, 100.0, &mu, [1e-3, 0.0, 0.0], 1.0, 1.0, none);
        assert!(close(f, [-1e-3, 0.0, 20.0], 1e-12));
        // a bond holding the particle back (−x) while the structure drags it (+x relative sliding
        // −x): the full μ F_n, however slow the sliding
        let f = contact_force(&prox, 0.5, 100.0, &mu, [-1e-3, 0.0, 0.0], 1.0, 1.0, [-50.0, 0.0, 3.0]);
        assert!(close(f, [10.0, 0.0, 20.0], 1e-12));
        // at rest, a small tangential force is held (static), the normal part of f_other aside
        let f = contact_force(&prox, 0.5, 100.0, &mu, [0.0; 3], 1.0, 1.0, [0.0, 4.0, -7.0]);
        assert!(close(f, [0.0, -4.0, 20.0], 1e-12));
        // static friction μ_s = 0.8 above μ = 0.5 (F_n = 20): a drive of 12 (over μ F_n, under μ_s F_n)
        // is held at rest, one of 16 (μ_s F_n) just so; one of 18 slides at μ F_n, and so does a
        // particle under the drive of 12 sliding so fast that stopping it in the step takes 22
        let st = StructureSpec { static_friction: Some(0.8), ..mu.clone() };
        let f = contact_force(&prox, 0.5, 100.0, &st, [0.0; 3], 1.0, 1.0, [12.0, 0.0, 0.0]);
        assert!(close(f, [-12.0, 0.0, 20.0], 1e-12));
        let f = contact_force(&prox, 0.5, 100.0, &st, [0.0; 3], 1.0, 1.0, [16.0, 0.0, 0.0]);
        assert!(close(f, [-16.0, 0.0, 20.0], 1e-12));
        let f = contact_force(&prox, 0.5, 100.0, &st, [0.0; 3], 1.0, 1.0, [18.0, 0.0, 0.0]);
        assert!(close(f, [-10.0, 0.0, 20.0], 1e-12), "{f:?}");
        let f = contact_force(&prox, 0.5, 100.0, &st, [10.0, 0.0, 0.0], 1.0, 1.0, [12.0, 0.0, 0.0]);
        assert!(close(f, [-10.0, 0.0, 20.0], 1e-12), "{f:?}");
        // without μ_s, the same resting drive of 12 slides at μ F_n
        let f = contact_force(&prox, 0.5, 100.0, &mu, [0.0; 3], 1.0, 1.0, [12.0, 0.0, 0.0]);
        assert!(close(f, [-10.0, 0.0, 20.0], 1e-12));
        let far = Proximity { distance: 0.6, ..prox };
        assert_eq!(contact_force(&far, 0.5, 100.0, &mu, [1.0, 0.0, 0.0], 1.0, 1.0, none), [0.0; 3]);
    }
}
