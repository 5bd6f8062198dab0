//! The granular pair law of short-range contact (docs/theory.md §14): the restitution a pair
//! collision gives, Coulomb's tangential impulse in an oblique collision, momentum, and thread
//! independence of a pulverised body with friction.

mod common;

use icepd_core::contact::short_range::Granular;
use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape;
use icepd_core::observe;
use icepd_core::solver::simulation::Simulation;
use icepd_core::spec::ContactSpec;

const DX: f64 = 1e-3;

/// Two lone particles of two bodies, the second at `b` from the first (out of contact: their contact
/// distance is 0.9 |b|), moving with `va` and `vb`, under restitution `e` and friction `mu`.
/// Short-range forces as `[contact]` sets them, with restitution `e` and friction `mu`.
fn contact(e: f64, mu: f64) -> ContactSpec {
    ContactSpec { short_range: true, short_range_factor: 15.0, reference_factor: 0.9, restitution: e, friction: mu }
}

fn pair(b: [f64; 3], va: [f64; 3], vb: [f64; 3], e: f64, mu: f64) -> Simulation {
    let pts = [[0.0, 0.0, 0.0], b];
    let ice = common::pmb_body(1.8e9, 900.0, DX, 1.0);
    let mut sim = Simulation::new(&pts, &[DX * DX * DX; 2], &[0, 1], &[ice, ice]).unwrap();
    sim.set_velocities(vec![va, vb]).unwrap();
    sim.enable_contact(&contact(e, mu));
    // lone particles have no bond step: take 1/50 of the pair's contact frequency sqrt(K/m*)
    let k = sim.short_range().unwrap().stiffness[0] * DX.powi(6);
    sim.set_dt(0.02 / (k / (0.5 * 900.0 * DX.powi(3))).sqrt());
    sim
}

fn rel(sim: &Simulation) -> [f64; 3] {
    [0, 1, 2].map(|k| sim.vel()[1][k] - sim.vel()[0][k])
}

/// Run until the pair has met and parted (or `steps` pass); the momentum stays what it was. Returns
/// the relative velocity's change summed step by step along and across the line of centres.
fn collide(sim: &mut Simulation, steps: usize) -> (f64, f64) {
    let p0 = observe::momentum(sim);
    let dc = 0.9 * (0..3).map(|k| (sim.x0()[1][k] - sim.x0()[0][k]).powi(2)).sum::<f64>().sqrt();
    let (mut met, mut jn, mut jt) = (false, 0.0, 0.0);
    for _ in 0..steps {
        let v0 = rel(sim);
        sim.advance(1).unwrap();
        let d = [0, 1, 2].map(|k| sim.cur()[1][k] - sim.cur()[0][k]);
        let r = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let v1 = rel(sim);
        let dv = [0, 1, 2].map(|k| v1[k] - v0[k]);
        let along = (0..3).map(|k| dv[k] * d[k] / r).sum::<f64>();
        jn += along;
        jt += (0..3).map(|k| (dv[k] - along * d[k] / r).powi(2)).sum::<f64>().sqrt();
        met |= r < dc;
        if met && r > 1.01 * dc {
            break;
        }
    }
    assert!(met, "the pair never met");
    let p1 = observe::momentum(sim);
    for k in 0..3 {
        assert!((p1[k] - p0[k]).abs() <= 1e-12 * 900e-9 * 10.0, "momentum {k}: {} -> {}", p0[k], p1[k]);
    }
    (jn, jt)
}

/// Head on, the pair separates at `e` times its approach speed, within 2% down to e = 0.1 and 5% at
/// 0.03 (the step lags the dashpot's velocity half a step, at 1/50 of the contact frequency here; the dashpot is set from the closed form of the collision that ends where the
/// force vanishes).
#[test]
fn head_on_restitution() {
    for (e, tol) in [(1.0, 0.02), (0.9, 0.02), (0.5, 0.02), (0.1, 0.02), (0.03, 0.05)] {
        let mut sim = pair([1.2 * DX, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], e, 0.0);
        collide(&mut sim, 200_000);
        let got = rel(&sim)[0] / 2.0;
        assert!((got - e).abs() < tol * e, "e = {e}: the pair separated at {got} of its approach speed");
    }
}

/// An oblique collision that slides throughout: the tangential impulse is μ times the normal one
/// (Coulomb), within 1%.
#[test]
fn oblique_collision_slides_at_coulomb() {
    for (e, mu) in [(1.0, 0.2), (0.5, 0.3)] {
        // the line of centres along x when they meet
        let mut sim = pair([1.2 * DX, 0.3 * DX, 0.0], [1.0, 2.5, 0.0], [-1.0, -2.5, 0.0], e, mu);
        let (jn, jt) = collide(&mut sim, 200_000);
        assert!((jt / jn - mu).abs() < 0.01 * mu, "μ = {mu}, e = {e}: tangential/normal impulse {}", jt / jn);
        assert!(rel(&sim)[2] == 0.0);
    }
}

/// A heap of grains: a cube `side` m on a side of ice that breaks at once (s0 tiny), thrown with `v`
/// at an unbreakable ice slab 0.2 mm below it, under restitution `e` and friction `mu`.
fn heap(side: f64, v: [f64; 3], e: f64, mu: f64) -> Simulation {
    let a = lattice(&Shape::Box { min: [0.0; 3], max: [side; 3] }, DX);
    let b = lattice(&Shape::Box { min: [-0.004, -0.004, -0.0032], max: [side + 0.004, side + 0.004, -0.0002] }, DX);
    let pts: Vec<[f64; 3]> = a.iter().chain(&b).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= a.len()) as u16).collect();
    let bodies = [common::pmb_body(1.8e9, 900.0, DX, 1e-9), common::pmb_body(1.8e9, 900.0, DX, 1.0)];
    let mut sim = Simulation::new(&pts, &vec![DX * DX * DX; pts.len()], &ids, &bodies).unwrap();
    let vel = sim.body().iter().map(|&b| if b == 0 { v } else { [0.0; 3] }).collect();
    sim.set_velocities(vel).unwrap();
    sim.enable_contact(&contact(e, mu));
    sim.set_dt(0.7 * sim.stable_dt());
    sim
}

/// A pulverised block crushed against a second body with restitution and friction gives bit-identical
/// results on 1 and 2 threads, and loses kinetic energy where the elastic law keeps it.
#[test]
fn pulverised_granular_block_is_thread_independent_and_dissipates() {
    let run = |threads: usize, e: f64, mu: f64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = heap(0.006, [3.0, 1.0, -20.0], e, mu);
            let p0 = observe::momentum(&sim);
            sim.advance(600).unwrap();
            let p1 = observe::momentum(&sim);
            for k in 0..3 {
                assert!((p1[k] - p0[k]).abs() < 1e-9 * p0[2].abs(), "momentum {k}: {} -> {}", p0[k], p1[k]);
            }
            let ke = observe::kinetic_energy(&sim);
            (sim.cur().iter().map(|c| c.0).collect::<Vec<_>>(), ke)
        })
    };
    let (a, ke) = run(1, 0.2, 0.5);
    let (b, _) = run(2, 0.2, 0.5);
    assert!(a == b, "1 and 2 threads differ");
    let (_, ke_elastic) = run(2, 1.0, 0.0);
    assert!(ke < 0.8 * ke_elastic, "kinetic energy {ke} J with e = 0.2, μ = 0.5; {ke_elastic} J elastic");
}

/// `e` maps to a damping ratio: none for an elastic pair, the closed form's value otherwise
/// (ζ = 0.215 for e = 0.55, e^-2 at critical damping), and friction alone switches the law on.
#[test]
fn restitution_to_damping_ratio() {
    use icepd_core::contact::short_range::restitution_at;
    assert_eq!(Granular::new(1.0, 0.0, vec![]).zeta, 0.0);
    assert!(!Granular::new(1.0, 0.0, vec![]).active() && Granular::new(1.0, 0.1, vec![]).active());
    assert!((restitution_at(1.0) - (-2.0f64).exp()).abs() < 1e-15);
    // underdamped and overdamped branches meet at critical damping
    assert!((restitution_at(1.0 - 1e-9) - restitution_at(1.0 + 1e-9)).abs() < 1e-6);
    // the underdamped value (0.550897, an independent evaluation of the closed form) against the
    // textbook exp(−ζπ/sqrt(1 − ζ²)) = 0.5 without the no-tension rule
    assert!((restitution_at(0.215) - 0.550897).abs() < 1e-6, "{}", restitution_at(0.215));
    assert!(restitution_at(0.215) > (-0.215 * std::f64::consts::PI / (1.0f64 - 0.215 * 0.215).sqrt()).exp());
    assert!((Granular::new(0.05, 0.0, vec![]).zeta - 1.95).abs() < 0.01);
    for e in [0.02f64, 0.3, 0.8, 0.99] {
        let z = Granular::new(e, 0.0, vec![]).zeta;
        assert!((restitution_at(z) - e).abs() < 1e-12, "{e} -> ζ {z} -> {}", restitution_at(z));
    }
}

/// The least restitution a case may ask for, 0.05 (ζ = 1.95), stays stable at the default step (0.7
/// of the stable estimate) in a dense heap of grains driven into a plate at 30 m/s; 0.02 (ζ = 3.3)
/// ran away here (grains at 45 km/s), which is why the case format stops at 0.05.
#[test]
fn least_restitution_is_stable_at_the_default_step() {
    let mut sim = heap(0.008, [0.0, 0.0, -30.0], 0.05, 0.3);
    let ke0 = observe::kinetic_energy(&sim);
    sim.advance(3000).unwrap();
    let fastest = sim.vel().iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max);
    assert!(fastest < 60.0, "a grain reached {fastest} m/s");
    assert!(observe::kinetic_energy(&sim) < ke0, "kinetic energy grew");
}
