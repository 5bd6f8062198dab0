//! Contact checks: Newton's third law between particles and structures, no tunnelling through a thin
//! plate, the penetration guard, short-range repulsion between bodies, thread independence.

mod common;

use icepd_core::contact::structure::Structure;
use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape as Geometry;
use icepd_core::geometry::shape::Shape;
use icepd_core::observe;
use icepd_core::solver::simulation::{BodyParams, Simulation};
use icepd_core::spec::StructureSpec;
use icepd_core::Error;

const DX: f64 = 1e-3;

fn ice(s0: f64) -> BodyParams {
    common::pmb_body(1.8e9, 900.0, DX, s0)
}

/// An ice sphere of radius `r` (m) centred at `c`, moving with `v`.
fn sphere(r: f64, c: [f64; 3], v: [f64; 3], s0: f64) -> Simulation {
    let pts = lattice(&Shape::Sphere { center: c, radius: r }, DX);
    let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &vec![0; pts.len()], &[ice(s0)]).unwrap();
    sim.set_velocity(&(0..sim.len() as u32).collect::<Vec<_>>(), v).unwrap();
    sim
}

/// Two ice bodies (0 and 1) filling shapes `a` and `b`, moving with `va` and `vb`.
fn two_bodies(a: Shape, b: Shape, va: [f64; 3], vb: [f64; 3]) -> Simulation {
    let (a, b) = (lattice(&a, DX), lattice(&b, DX));
    let pts: Vec<[f64; 3]> = a.iter().chain(&b).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= a.len()) as u16).collect();
    let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &ids, &[ice(2e-3), ice(1.0)]).unwrap();
    let vel = sim.body().iter().map(|&b| if b == 0 { va } else { vb }).collect();
    sim.set_velocities(vel).unwrap();
    sim
}

fn structure(name: &str, g: Geometry, sim: &Simulation, k_scale: f64, friction: f64) -> Structure {
    let k = sim.auto_contact_stiffness().iter().map(|k| k * k_scale).collect();
    Structure::new(StructureSpec { friction, ..StructureSpec::fixed(name, g) }, k).unwrap()
}

/// The particles' momentum changes by exactly minus the impulse they give the structure (velocity
/// Verlet: Δp over a step is dt times the mean of the contact forces at its two ends).
#[test]
fn newtons_third_law_with_friction() {
    let mut sim = sphere(0.006, [0.0, 0.0, 0.0065], [3.0, 1.0, -20.0], 1e-2);
    let plate = structure("plate", Geometry::Plane { point: [0.0; 3], normal: [0.2, 0.0, 1.0] }, &sim, 1.0, 0.4);
    sim.add_structure(plate).unwrap();
    sim.enable_short_range(15.0, 0.9);
    sim.set_dt(0.5 * sim.stable_dt());
    sim.advance(1).unwrap();
    let mut p0 = observe::momentum(&sim);
    let mut f0 = sim.contact().resultant[0];
    let mut peak = 0.0f64;
    // the plate's normal, and the tangential part of the sphere's velocity along it
    let n = [0.2f64, 0.0, 1.0].map(|x| x / 1.04f64.sqrt());
    let v = [3.0, 1.0, -20.0];
    let v_t: Vec<f64> = (0..3).map(|k| v[k] - (v[0] * n[0] + v[2] * n[2]) * n[k]).collect();
    let (mut most_friction, mut first) = (0.0f64, None);
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    for _ in 0..400 {
        sim.advance(1).unwrap();
        let p1 = observe::momentum(&sim);
        let f1 = sim.contact().resultant[0];
        // Coulomb: the tangential resultant is at most μ times the normal one (each particle's is)
        let f_n = f1[0] * n[0] + f1[2] * n[2];
        let f_t: Vec<f64> = (0..3).map(|k| f1[k] - f_n * n[k]).collect();
        let t = norm(&f_t);
        assert!(t <= 0.4 * f_n.abs() * (1.0 + 1e-9) + 1e-9, "tangential {t} N over μ |F_n| = {}", 0.4 * f_n.abs());
        // the plate is dragged along the sliding direction
        if f_n.abs() > 1.0 {
            // the first steps of contact slide at μ, the plate dragged along the sliding direction
            // (later the tangential force reverses: the sphere's tangential elastic rebound)
            let along = (0..3).map(|k| f_t[k] * v_t[k]).sum::<f64>() / (t * norm(&v_t));
            first.get_or_insert((t / f_n.abs(), along));
            most_friction = most_friction.max(t / f_n.abs());
        }
        for k in 0..3 {
            let dp = p1[k] - p0[k];
            let impulse = -0.5 * sim.dt() * (f0[k] + f1[k]);
            let scale = 1e-9 * (p0.iter().map(|x| x.abs()).sum::<f64>()) + 1e-18;
            assert!((dp - impulse).abs() < scale, "component {k}: dp {dp} vs impulse {impulse}");
        }
        peak = peak.max(f1[2].abs());
        p0 = p1;
        f0 = f1;
    }
    assert!(peak > 100.0, "the sphere never pressed on the plate (peak {peak} N)");
    let (ratio, along) = first.expect("no contact");
    assert!((ratio - 0.4).abs() < 1e-3 && along > 0.999, "first contact: |F_t|/|F_n| {ratio}, cos to sliding {along}");
    assert!(most_friction > 0.39, "friction hardly acted: |F_t|/|F_n| at most {most_friction}");
}

/// A fast impactor never passes through a plate one spacing thick.
#[test]
fn no_particle_passes_through_a_thin_plate() {
    let mut sim = sphere(0.004, [0.0, 0.0, 0.0055], [0.0, 0.0, -400.0], 1e-3);
    let g = Geometry::Box { min: [-0.02, -0.02, 0.0], max: [0.02, 0.02, DX] };
    let plate = structure("plate", g, &sim, 1.0, 0.0);
    sim.add_structure(plate).unwrap();
    sim.enable_short_range(15.0, 0.9);
    sim.set_dt(0.7 * sim.stable_dt());
    let steps = (2.0 * 0.0095 / 400.0 / sim.dt()) as u64;
    sim.advance(steps).unwrap();
    let lowest = sim.cur().iter().map(|c| c[2]).fold(f64::INFINITY, f64::min);
    assert!(lowest > DX, "a particle reached z = {lowest} (plate top at {DX})");
    assert!(sim.contact().resultant.iter().all(|r| r.iter().all(|x| x.is_finite())));
}

/// A penalty far too soft for the impact stops the run with a penetration error instead of
/// letting particles through.
#[test]
fn too_soft_contact_is_an_error_not_a_leak() {
    let mut sim = sphere(0.004, [0.0, 0.0, 0.0055], [0.0, 0.0, -400.0], 1e-3);
    let g = Geometry::Box { min: [-0.02, -0.02, 0.0], max: [0.02, 0.02, DX] };
    let plate = structure("plate", g, &sim, 1e-4, 0.0);
    sim.add_structure(plate).unwrap();
    sim.set_dt(0.7 * sim.stable_dt());
    let steps = (2.0 * 0.0095 / 400.0 / sim.dt()) as u64;
    match sim.advance(steps) {
        Err(Error::Penetration { structure, depth, step, .. }) => {
            assert_eq!(structure, "plate");
            assert!(depth > 0.25 * DX);
            // the run stops at the step it names, so the state kept is that step's
            assert_eq!(step, sim.step(), "stopped {} steps after the penetration", sim.step() - step);
        }
        other => panic!("expected a penetration error, got {other:?}"),
    }
}

#[test]
fn particles_inside_a_structure_at_the_start_are_refused() {
    let mut sim = sphere(0.003, [0.0; 3], [0.0; 3], 1e-3);
    let s = structure("ball", Geometry::Sphere { center: [0.0; 3], radius: 0.001 }, &sim, 1.0, 0.0);
    let e = sim.add_structure(s).unwrap_err();
    assert!(e.to_string().contains("start inside structure \"ball\""), "{e}");
}

/// A particle exactly at a sphere's centre (where the closest surface point is not unique) is
/// inside it.
#[test]
fn a_particle_at_a_spheres_centre_is_inside() {
    let pts = lattice(&Shape::Box { min: [0.0; 3], max: [3.0 * DX; 3] }, DX);
    let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &vec![0; pts.len()], &[ice(1e-3)]).unwrap();
    let s = structure("ball", Geometry::Sphere { center: [1.5 * DX; 3], radius: 0.3 * DX }, &sim, 1.0, 0.0);
    let e = sim.add_structure(s).unwrap_err();
    assert!(e.to_string().starts_with("1 particle(s) start inside structure \"ball\""), "{e}");
}

/// Particles whose centres start outside a structure but closer than their contact radius are
/// refused (the penalty spring would start loaded), beyond rounding: a plane touching the bottom
/// layer, or 0.08% of the radius into it, is accepted; 20% is refused.
#[test]
fn particles_pressed_into_a_structure_at_the_start_are_refused() {
    let at = |z: f64| {
        let pts = lattice(&Shape::Box { min: [0.0; 3], max: [4.0 * DX; 3] }, DX);
        let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &vec![0; pts.len()], &[ice(1e-3)]).unwrap();
        let s = structure("floor", Geometry::Plane { point: [0.0, 0.0, z], normal: [0.0, 0.0, 1.0] }, &sim, 1.0, 0.0);
        sim.add_structure(s)
    };
    assert!(at(0.0).is_ok());
    assert!(at(0.0004 * 0.5 * DX).is_ok());
    let e = at(0.2 * 0.5 * DX).unwrap_err().to_string();
    assert!(
        e.starts_with("16 particle(s) start pressed into structure \"floor\"") && e.contains("20.00% of its radius"),
        "{e}"
    );
}

/// Two ice spheres of different bodies collide head-on and bounce apart through short-range forces
/// alone; without them they pass through each other.
#[test]
fn short_range_forces_keep_bodies_apart() {
    let run = |short_range: bool| {
        let mut sim = two_bodies(
            Shape::Sphere { center: [-0.0045, 0.0, 0.0], radius: 0.004 },
            Shape::Sphere { center: [0.0045, 0.0, 0.0], radius: 0.004 },
            [20.0, 0.0, 0.0],
            [-20.0, 0.0, 0.0],
        );
        if short_range {
            sim.enable_short_range(15.0, 0.9);
        }
        sim.set_dt(0.5 * sim.stable_dt());
        let p0 = observe::momentum(&sim);
        sim.advance((0.0006 / sim.dt()) as u64).unwrap();
        let p1 = observe::momentum(&sim);
        let mean_x = |b: u16| {
            let (s, n) = sim
                .cur()
                .iter()
                .zip(sim.body())
                .filter(|(_, &x)| x == b)
                .fold((0.0, 0), |(s, n), (c, _)| (s + c[0], n + 1));
            s / n as f64
        };
        (mean_x(0), mean_x(1), p0, p1)
    };
    let (a, b, p0, p1) = run(true);
    assert!(a < b - 0.006, "bodies did not stay apart: centres {a} and {b}");
    for k in 0..3 {
        assert!((p1[k] - p0[k]).abs() < 1e-9 * 0.3, "momentum changed: {p0:?} -> {p1:?}");
    }
    let (a, b, _, _) = run(false);
    assert!(a > b, "without short-range forces the spheres should pass through each other ({a}, {b})");
}

/// The repulsion law of docs/physics.md §4 worked by hand for one particle of each of two bodies (E =
/// 7 and 1.8 GPa, Δx = 1 mm): `f_i = k_ab (r − d)/r (y_j − y_i) V_j`, `k = 15 c/δ` per body, the series
/// value `2 k_a k_b/(k_a + k_b)` across, `d = min(0.9 |x_j − x_i|, 1.35 (r_i + r_j))`: placed 1.2 mm
/// apart and pushed to 1.0 mm the reference cap gives d = 1.08 mm; placed 2 mm apart and pushed to
/// 1.2 mm the radius cap gives d = 1.35 mm; pushed only to 1.1 mm (1.2 placed) they do not touch.
#[test]
fn repulsion_law_by_hand() {
    let (dx, v) = (1e-3, 1e-9);
    let (a, b) = (common::pmb_body(7e9, 900.0, dx, 1e-2), common::pmb_body(1.8e9, 900.0, dx, 1e-2));
    let k = |bp: &BodyParams| 15.0 * bp.bond.c / bp.bond.horizon;
    let kab = 2.0 * k(&a) * k(&b) / (k(&a) + k(&b));
    for (placed, pushed, d) in
        [(1.2e-3, 1.0e-3, Some(1.08e-3)), (2.0e-3, 1.2e-3, Some(1.35e-3)), (1.2e-3, 1.1e-3, None)]
    {
        let pts = [[0.0, 0.0, 0.0], [placed, 0.0, 0.0]];
        let mut sim = Simulation::new(&pts, &[v, v], &[0, 1], &[a, b]).unwrap();
        sim.enable_short_range(15.0, 0.9);
        sim.set_dt(1e-9);
        // move body 1's particle (wherever the Morton order put it) to `pushed` along x
        let j = (0..2).find(|&i| sim.body()[i] == 1).unwrap();
        let mut state = sim.state();
        state.cur[j][0] = pushed;
        sim.restore(state).unwrap();
        sim.advance(0).unwrap();
        let i = 1 - j;
        let expect = d.map_or(0.0, |d| kab * (pushed - d) / pushed * pushed * v);
        for (p, f, sign) in [(i, sim.force()[i][0], 1.0), (j, sim.force()[j][0], -1.0)] {
            assert!(
                (f - sign * expect).abs() <= 1e-12 * expect.abs().max(1.0),
                "particle {p}: {f} vs {}",
                sign * expect
            );
            assert_eq!((sim.force()[p][1], sim.force()[p][2]), (0.0, 0.0));
        }
        if d.is_some() {
            assert!(expect < 0.0, "body 0's particle is pushed away from body 1's (−x)");
        }
    }
}

/// Contact results do not depend on the thread count.
#[test]
fn contact_is_thread_independent() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = sphere(0.005, [0.0, 0.0, 0.0055], [2.0, 0.0, -60.0], 5e-4);
            let s = structure("plate", Geometry::Plane { point: [0.0; 3], normal: [0.0, 0.0, 1.0] }, &sim, 1.0, 0.3);
            sim.add_structure(s).unwrap();
            sim.enable_short_range(15.0, 0.9);
            sim.set_dt(0.7 * sim.stable_dt());
            sim.advance(300).unwrap();
            (sim.cur().iter().map(|c| c.0).collect::<Vec<_>>(), sim.contact().resultant.clone())
        })
    };
    let (a, ra) = run(1);
    let (b, rb) = run(2);
    assert!(a == b && ra == rb);
}

/// Verlet lists are supersets of the pairs in contact: a fragmenting impact against a plate and a
/// moving box gives bit-identical results whether the lists are kept (skins, per-particle margins,
/// bonds broken since the build) or rebuilt from scratch at every step.
#[test]
fn skins_change_nothing() {
    let run = |rebuild_every_step: bool| {
        let mut sim = sphere(0.005, [0.0, 0.0, 0.0055], [1.0, 0.5, -120.0], 5e-4);
        let s = structure("plate", Geometry::Plane { point: [0.0; 3], normal: [0.0, 0.0, 1.0] }, &sim, 1.0, 0.3);
        sim.add_structure(s).unwrap();
        let k = sim.auto_contact_stiffness();
        let g = Geometry::Box { min: [0.006, -0.003, 0.0], max: [0.009, 0.003, 0.004] };
        let spec = StructureSpec { velocity: [-40.0, 0.0, 0.0], friction: 0.2, ..StructureSpec::fixed("box", g) };
        let pusher = Structure::new(spec, k).unwrap();
        sim.add_structure(pusher).unwrap();
        sim.enable_short_range(15.0, 0.9);
        sim.set_dt(0.7 * sim.stable_dt());
        let mut history = Vec::new();
        for _ in 0..250 {
            if rebuild_every_step {
                sim.invalidate_contact();
            }
            sim.advance(1).unwrap();
            history.push(sim.contact().resultant.clone());
        }
        let sr = sim.short_range().unwrap();
        (sim.cur().iter().map(|c| c.0).collect::<Vec<_>>(), history, sr.rebuilds, sim.contact().rebuilds)
    };
    let (a, ra, sr_kept, st_kept) = run(false);
    let (b, rb, sr_all, _) = run(true);
    assert!(
        sr_kept < sr_all / 2 && st_kept < 200,
        "lists were rebuilt too often to test anything ({sr_kept}, {st_kept})"
    );
    assert!(ra.iter().any(|r| r[0][2] != 0.0) && ra.iter().any(|r| r[1][0] != 0.0), "no contact with both structures");
    assert!(a == b && ra == rb);
}

/// The same for a rotating structure (the lists' travel bound of rotation arcs, |Δθ| r): a paddle
/// spinning about a pivot off its centre sweeps through a resting ice block; kept lists and lists
/// rebuilt at every step give bit-identical positions and resultants (forces and moments).
#[test]
fn skins_change_nothing_for_a_rotating_structure() {
    let run = |rebuild_every_step: bool| {
        let pts = lattice(&Shape::Box { min: [-0.004, 0.0015, -0.003], max: [0.004, 0.0095, 0.003] }, DX);
        let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &vec![0; pts.len()], &[ice(5e-4)]).unwrap();
        let k = sim.auto_contact_stiffness();
        // a paddle along +x from the pivot at the origin, just under the block (particles from y = 2
        // mm), spinning about z at 5000 rad/s (tip 40 m/s) up into it
        let g = Geometry::Box { min: [0.0005, 0.0, -0.002], max: [0.008, 0.0012, 0.002] };
        let spec =
            StructureSpec { angular_velocity: [0.0, 0.0, 5000.0], friction: 0.3, ..StructureSpec::fixed("paddle", g) };
        let paddle = Structure::new(spec, k).unwrap();
        sim.add_structure(paddle).unwrap();
        sim.enable_short_range(15.0, 0.9);
        sim.set_dt(0.7 * sim.stable_dt());
        let mut history = Vec::new();
        for _ in 0..400 {
            if rebuild_every_step {
                sim.invalidate_contact();
            }
            sim.advance(1).unwrap();
            history.push(sim.contact().resultant.clone());
        }
        (sim.cur().iter().map(|c| c.0).collect::<Vec<_>>(), history, sim.contact().rebuilds)
    };
    let (a, ra, kept) = run(false);
    let (b, rb, all) = run(true);
    assert!(kept < all / 2, "lists were rebuilt too often to test anything ({kept} of {all})");
    assert!(ra.iter().filter(|r| r[0][5] != 0.0).count() > 20, "the paddle hardly touched the ice");
    assert!(a == b && ra == rb);
}

/// Each structure's moment about its pivot is `Σ (p − pivot) × F` over the contact points p (the
/// closest surface points), worked by hand: two particles (10 mm apart, so unbonded) pressed 0.1 and
/// 0.2 mm into a frictionless plane z = 0, the pivot off the plane.
#[test]
fn moments_about_the_pivot_by_hand() {
    let (xa, xb) = ([0.003, -0.002, 0.0], [-0.007, 0.004, 0.0]);
    let pts = [[xa[0], xa[1], 0.0005], [xb[0], xb[1], 0.0005]];
    let mut sim = Simulation::new(&pts, &[1e-9, 1e-9], &[0, 0], &[ice(1e-2)]).unwrap();
    assert_eq!(sim.fam().bonds, 0);
    let k = vec![2.0e5]; // N/m (particles without bonds have no automatic stiffness)
    let pivot = [0.01, -0.02, 0.005];
    let plane = Geometry::Plane { point: [0.0; 3], normal: [0.0, 0.0, 1.0] };
    let s = Structure::new(StructureSpec { pivot, ..StructureSpec::fixed("plane", plane) }, k.clone()).unwrap();
    sim.add_structure(s).unwrap();
    sim.set_dt(1e-9);
    let r = 0.5 * DX;
    let mut state = sim.state();
    for c in state.cur.iter_mut() {
        let pen = if (c[0] - xa[0]).abs() < 1e-12 { 1e-4 } else { 2e-4 };
        c[2] = r - pen;
    }
    sim.restore(state).unwrap();
    sim.advance(0).unwrap();
    let mut expect = [0.0; 6];
    for (p, pen) in [(xa, 1e-4), (xb, 2e-4)] {
        let fz = -k[0] * pen; // on the plane: the particle is pushed up
        let d = [p[0] - pivot[0], p[1] - pivot[1], p[2] - pivot[2]];
        expect[2] += fz;
        // (d × (0, 0, fz))
        expect[3] += d[1] * fz;
        expect[4] -= d[0] * fz;
    }
    let got = sim.contact().resultant[0];
    for a in 0..6 {
        assert!((got[a] - expect[a]).abs() <= 1e-12 * expect[2].abs(), "component {a}: {} vs {}", got[a], expect[a]);
    }
    assert!(expect[2] < 0.0 && expect[3] != 0.0 && expect[4] != 0.0);
}

/// A freshly built pair list holds exactly the pairs a brute-force search over all pairs finds:
/// closer than `1.35 (r_i + r_j) + w` and joined by no intact bond, in a fragmenting impact (intact,
/// partly and fully broken particles) and across two bodies.
#[test]
fn pair_lists_match_brute_force() {
    let a = lattice(&Shape::Sphere { center: [0.0, 0.0, 0.0055], radius: 0.005 }, DX);
    let b = lattice(&Shape::Box { min: [-0.008, -0.008, -0.004], max: [0.008, 0.008, 0.0] }, DX);
    let pts: Vec<[f64; 3]> = a.iter().chain(&b).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= a.len()) as u16).collect();
    let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &ids, &[ice(2e-3), ice(1.0)]).unwrap();
    let vel = sim.body().iter().map(|&b| if b == 0 { [0.0, 0.0, -60.0] } else { [0.0; 3] }).collect();
    sim.set_velocities(vel).unwrap();
    sim.enable_short_range(15.0, 0.9);
    sim.set_dt(0.7 * sim.stable_dt());
    sim.advance(20).unwrap();
    sim.invalidate_contact();
    sim.advance(1).unwrap();
    let sr = sim.short_range().unwrap();
    let n = sim.cur().len();
    let (mut listed, mut broken, mut whole, mut near_bonded) = (0usize, 0usize, 0usize, 0usize);
    for i in 0..n {
        let intact = (0..sim.fam().groups(i).len() * 8)
            .filter(|&k| sim.fam().nbr[sim.fam().groups(i).start * 8 + k] as usize != i)
            .all(|k| sim.fam().is_alive(sim.fam().groups(i).start * 8 + k));
        whole += intact as usize;
        let mut expect = Vec::new();
        for j in 0..n {
            if j == i {
                continue;
            }
            let (a, b) = (sim.cur()[i], sim.cur()[j]);
            let d2 = (b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2);
            let reach = 1.35 * (sr.radius[sim.body()[i] as usize] + sr.radius[sim.body()[j] as usize]) + sr.skin_width;
            let bonded = sim.fam().slot_of(i, j).is_some_and(|k| sim.fam().is_alive(k));
            near_bonded += (!intact && bonded && d2 < reach * reach) as usize;
            broken += sim.fam().slot_of(i, j).is_some_and(|k| !sim.fam().is_alive(k)) as usize;
            // pairs within a rounding error of the reach may go either way
            if d2 < reach * reach * (1.0 - 1e-12) && !bonded {
                expect.push(j as u32);
            }
            if (d2 - reach * reach).abs() <= 1e-12 * reach * reach {
                expect.retain(|&x| x as usize != j);
            }
        }
        let mut got = sr.partners(i, sim.fam());
        got.retain(|&j| {
            let (a, b) = (sim.cur()[i], sim.cur()[j as usize]);
            let d2 = (b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2);
            let reach =
                1.35 * (sr.radius[sim.body()[i] as usize] + sr.radius[sim.body()[j as usize] as usize]) + sr.skin_width;
            (d2 - reach * reach).abs() > 1e-12 * reach * reach
        });
        assert_eq!(got, expect, "particle {i}");
        listed += got.len();
    }
    // intact, partly and fully broken sphere particles; bonded pairs in reach that must stay out
    let whole_sphere = whole - sim.body_ranges()[1].len();
    assert!(
        listed > 1000 && broken > 1000 && whole_sphere > 100 && near_bonded > 1000,
        "{listed} {broken} {whole_sphere} {near_bonded}"
    );
}

/// The short-range force each body feels from the other is equal and opposite, and its impulse is
/// the body's change of momentum (velocity Verlet: the mean of the forces at both ends of a step).
#[test]
fn body_contact_forces_balance_and_give_the_impulse() {
    let mut sim = two_bodies(
        Shape::Sphere { center: [-0.0045, 0.0, 0.0], radius: 0.004 },
        Shape::Sphere { center: [0.0045, 0.0005, 0.0], radius: 0.004 },
        [20.0, 0.0, 0.0],
        [-20.0, 0.0, 0.0],
    );
    sim.enable_short_range(15.0, 0.9);
    sim.set_dt(0.5 * sim.stable_dt());
    let body_momentum = |sim: &Simulation| {
        let mut p = [0.0; 3];
        for i in sim.body_ranges()[0].clone() {
            for (pc, v) in p.iter_mut().zip(sim.vel()[i]) {
                *pc += 900.0 * sim.vol()[i] * v;
            }
        }
        p
    };
    sim.advance(1).unwrap();
    let p0 = body_momentum(&sim);
    let forces = |sim: &Simulation| sim.short_range().unwrap().body_forces(sim.vol(), sim.body_ranges());
    let mut f_prev = forces(&sim);
    let (mut impulse, mut peak) = ([0.0; 3], 0.0f64);
    for _ in 0..(0.0006 / sim.dt()) as usize {
        sim.advance(1).unwrap();
        let f = forces(&sim);
        for c in 0..3 {
            impulse[c] += 0.5 * (f_prev[0][c] + f[0][c]) * sim.dt();
            assert!((f[0][c] + f[1][c]).abs() <= 1e-9 * f[0][c].abs().max(1.0), "not opposite: {f:?}");
        }
        peak = peak.max(f[0][0].abs());
        f_prev = f;
    }
    let p1 = body_momentum(&sim);
    assert!(peak > 1.0, "the spheres never touched");
    for c in 0..3 {
        assert!(
            (p1[c] - p0[c] - impulse[c]).abs() < 1e-6 * (p0[0].abs()),
            "{c}: Δp {} vs impulse {}",
            p1[c] - p0[c],
            impulse[c]
        );
    }
}

/// Two blocks placed touching (facing rows one spacing apart): with the reference factor 1 they
/// press on each other as soon as they approach and not at rest; with docs/physics.md §4's 0.9 they
/// first close a tenth of a spacing.
#[test]
fn reference_factor_sets_when_touching_bodies_meet() {
    // the largest force on the resting block while the other closes 2% of a spacing
    let push = |factor: f64, v: f64| {
        let mut sim = two_bodies(
            Shape::Box { min: [-0.004, 0.0, 0.0], max: [0.0, 0.004, 0.004] },
            Shape::Box { min: [0.0, 0.0, 0.0], max: [0.004, 0.004, 0.004] },
            [v, 0.0, 0.0],
            [0.0; 3],
        );
        sim.enable_short_range(15.0, factor);
        sim.set_dt(0.5 * sim.stable_dt());
        let mut peak = 0.0f64;
        for _ in 0..(0.02 * DX / v.max(1.0) / sim.dt()).ceil() as u64 {
            sim.advance(1).unwrap();
            peak = peak.max(sim.short_range().unwrap().body_forces(sim.vol(), sim.body_ranges())[1][0]);
        }
        peak
    };
    let (rest, moving) = (push(1.0, 0.0), push(1.0, 1.0));
    assert!(moving > 1.0, "with factor 1 the approach must be felt at once ({moving} N)");
    // at rest only the f32 kernels' rounding moves particles (~1e-10 m): no preload beyond that
    assert!(rest < 1e-4 * moving, "touching bodies at rest repel with {rest} N");
    assert_eq!(push(0.9, 1.0), 0.0, "with factor 0.9 the first tenth of a spacing is free");
}

/// A bar `n` spacings long dropped end-on at 10 m/s onto a fixed plane, the plane's contact a
/// penalty of `k_scale` times the default or a constraint, its step `dt_scale` of the stable one;
/// the plane's force history (N, along z) and the step.
fn bar_on_plane(constraint: bool, k_scale: f64, dt_scale: f64, n: usize) -> (Vec<f64>, f64) {
    let pts = lattice(&Shape::Box { min: [0.0, 0.0, 0.0], max: [0.006, 0.006, n as f64 * DX] }, DX);
    let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &vec![0; pts.len()], &[ice(1.0)]).unwrap();
    let stable = sim.stable_dt();
    sim.set_velocity(&(0..sim.len() as u32).collect::<Vec<_>>(), [0.0, 0.0, -10.0]).unwrap();
    let k = sim.auto_contact_stiffness().iter().map(|k| k * k_scale).collect();
    let plane = Geometry::Plane { point: [0.0; 3], normal: [0.0, 0.0, 1.0] };
    let spec = StructureSpec { constraint, ..StructureSpec::fixed("plane", plane) };
    sim.add_structure(Structure::new(spec, k).unwrap()).unwrap();
    // the penalty shortens the stable step; the constraint leaves it
    assert!(if constraint { sim.stable_dt() == stable } else { sim.stable_dt() < stable });
    sim.set_dt(dt_scale * sim.stable_dt());
    let c = (0.8219 * 1.8e9 / 900.0f64).sqrt();
    let steps = (3.0 * n as f64 * DX / c / sim.dt()) as u64;
    let h = (0..steps)
        .map(|_| {
            sim.advance(1).unwrap();
            assert!(sim.cur().iter().all(|p| p[2] > 0.0), "a particle crossed the plane");
            sim.contact().resultant[0][2]
        })
        .collect();
    (h, sim.dt())
}

/// The constraint contact has no penalty to choose: the bar's pulse, averaged over 5 µs (a sixth of
/// its 31 µs), and its impulse hardly move when the step is halved, where a penalty's follow its
/// stiffness. (The raw peak of either is the bottom layer stopped at first touch: `m v/Δt` for the
/// constraint, within the penalty's period for a penalty.)
#[test]
fn constraint_contact_needs_no_penalty() {
    let window = 5e-6;
    // the resultant is the particles' force on the plane, along −z
    let summary = |(h, dt): (Vec<f64>, f64)| {
        let w = (window / dt).round() as usize;
        let mean = h.windows(w).map(|x| -x.iter().sum::<f64>() / w as f64).fold(0.0, f64::max);
        (mean, -h.iter().sum::<f64>() * dt)
    };
    let (p1, i1) = summary(bar_on_plane(true, 1.0, 0.7, 20));
    let (p2, i2) = summary(bar_on_plane(true, 1.0, 0.35, 20));
    let pen: Vec<(f64, f64)> = [0.5, 1.0, 2.0].iter().map(|&k| summary(bar_on_plane(false, k, 0.7, 20))).collect();
    eprintln!("constraint at 0.7 and 0.35 of the stable step: {p1:.1} N, {i1:.4e} N s; {p2:.1} N, {i2:.4e} N s");
    eprintln!("penalty 0.5, 1, 2 x the default: {pen:?}");
    // the penalty's pulse follows its stiffness, by more than the step moves the constraint's
    assert!(pen[2].0 / pen[0].0 - 1.0 > 2.0 * (p1 / p2 - 1.0).abs(), "penalty peaks {pen:?}");
    assert!((p2 / p1 - 1.0).abs() < 0.05, "peak {p1} N at 0.7 of the stable step, {p2} N at 0.35");
    // the elastic bar's plateau ρ c v A, with the lattice's modulus (0.8219 E, pmb::lattice_modulus_ratio), within 10%
    let plateau = 900.0 * (0.8219 * 1.8e9 / 900.0f64).sqrt() * 10.0 * 36e-6;
    assert!((p1 / plateau - 1.0).abs() < 0.10, "peak {p1} N against ρ c v A = {plateau} N");
    assert!((i2 / i1 - 1.0).abs() < 0.05, "impulse {i1} N s at 0.7, {i2} at 0.35");
}
