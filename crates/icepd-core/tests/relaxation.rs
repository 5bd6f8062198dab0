//! Dynamic relaxation (solver/relaxation.rs, docs/theory.md §16) and the damping of explicit runs
//! (forces/damping.rs, §16b): a relaxed bar holds the load its clamp reacts and stretches as an
//! explicit run brought to rest does; a bar pulled slowly breaks above its strength and not below
//! it; a step that cannot converge is undone; results do not depend on the thread count; viscous
//! damping decays a free motion as exp(−α t) and local damping takes the share `a` of a force.

mod common;

use icepd_core::forces::time_fn::TimeFn;
use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape;
use icepd_core::solver::simulation::Simulation;
use icepd_core::spec::{BoundarySpec, LoadSpec, SolverKind, SolverSpec};
use icepd_core::Error;

const DX: f64 = 1e-3;
const L: f64 = 0.02;
const E: f64 = 9e9;
const RHO: f64 = 900.0;

/// A 20 x 4 x 4 mm ice bar along x of critical stretch `s0`.
fn bar(s0: f64) -> Simulation {
    let body = common::pmb_body(E, RHO, DX, s0);
    let pts = lattice(&Shape::Box { min: [0.0; 3], max: [L, 0.004, 0.004] }, DX);
    Simulation::new(&pts, &vec![DX.powi(3); pts.len()], &vec![0; pts.len()], &[body]).unwrap()
}

fn select(sim: &Simulation, keep: impl Fn(&[f64; 3]) -> bool) -> Vec<u32> {
    (0..sim.len() as u32).filter(|&i| keep(&sim.x0()[i as usize])).collect()
}

fn boundary(mask: [bool; 3], velocity: [f64; 3]) -> BoundarySpec {
    BoundarySpec {
        key: "boundaries[0]".into(),
        name: None,
        mask,
        velocity,
        time: TimeFn::Constant,
        spring: None,
        at_face: false,
    }
}

/// The bar clamped (all components) over its first 2 mm, `force` (N, along x) on its last 2 mm.
fn clamped_bar(force: f64) -> (Simulation, Vec<u32>) {
    let mut sim = bar(1.0);
    let clamp = select(&sim, |x| x[0] < 0.002);
    sim.add_constraint(clamp, &boundary([true; 3], [0.0; 3])).unwrap();
    let tip = select(&sim, |x| x[0] > L - 0.002);
    let v = tip.len() as f64 * DX.powi(3);
    let load = LoadSpec { key: "loads[0]".into(), force: [force, 0.0, 0.0], time: TimeFn::Constant };
    sim.add_load(tip.clone(), v, &load).unwrap();
    (sim, tip)
}

/// The bar of critical stretch `s0` relaxed in load steps of `dt` (tolerance 1e-5): its left end
/// held along x, its right end pulled along x at 1 m/s of pseudo-time, one corner held in y and z
/// against rigid motion.
fn pulled_bar(s0: f64, dt: f64) -> Simulation {
    let mut sim = bar(s0);
    let left = select(&sim, |x| x[0] < 0.002);
    let right = select(&sim, |x| x[0] > L - 0.002);
    sim.add_constraint(left, &boundary([true, false, false], [0.0; 3])).unwrap();
    sim.add_constraint(right, &boundary([true, false, false], [1.0, 0.0, 0.0])).unwrap();
    sim.add_constraint(vec![0], &boundary([false, true, true], [0.0; 3])).unwrap();
    sim.set_solver(relaxation(1e-5)).unwrap();
    sim.set_dt(dt);
    sim
}

fn relaxation(tolerance: f64) -> SolverSpec {
    SolverSpec { kind: SolverKind::DynamicRelaxation, tolerance, ..SolverSpec::default() }
}

fn mean_tip_u(sim: &Simulation, tip: &[u32]) -> f64 {
    tip.iter().map(|&i| sim.cur()[i as usize][0] - sim.x0()[i as usize][0]).sum::<f64>() / tip.len() as f64
}

#[test]
fn a_relaxed_bar_matches_an_explicit_run_brought_to_rest() {
    let f = 200.0;
    let (mut dr, tip) = clamped_bar(f);
    dr.set_solver(relaxation(1e-6)).unwrap();
    dr.set_dt(1.0); // one load step over a pseudo-time of 1 s
    dr.advance(1).unwrap();
    let u_dr = mean_tip_u(&dr, &tip);
    // the clamp's reaction balances the load to the tolerance (Σ|f V| bounds the net force)
    let r = dr.constraints()[0].reaction(dr.force(), dr.vol())[0];
    assert!((r + f).abs() < 2e-6 * f, "reaction {r} N against a load of {f} N");
    assert!(dr.relaxed().iterations > 10 && dr.relaxed().residual <= 1e-6, "{:?}", dr.relaxed());

    // explicit, critically damped for the fundamental axial mode ω₁ = π c / (2 L), run to rest
    let (mut ex, _) = clamped_bar(f);
    let c = (E / RHO).sqrt();
    let omega = std::f64::consts::PI * c / (2.0 * L);
    ex.set_solver(SolverSpec { viscous_damping: 2.0 * omega, ..SolverSpec::default() }).unwrap();
    ex.set_dt(0.7 * ex.stable_dt());
    let steps = (40.0 / omega / ex.dt()) as u64;
    ex.advance(steps).unwrap();
    let u_ex = mean_tip_u(&ex, &tip);
    // the tip load stretches the bar by about F L / (E A) = 2.5e-5 m
    // (4.3e-5 m measured: four layers across, the lattice's free surfaces make the bar 1.7x softer)
    assert!(u_dr > 2e-5 && u_dr < 1e-4, "{u_dr}");
    assert!((u_dr - u_ex).abs() < 1e-3 * u_ex, "relaxed {u_dr} m, explicit at rest {u_ex} m");
}

#[test]
fn a_slow_pull_breaks_the_bar_above_its_strength_and_not_below() {
    let s0 = 1e-3;
    // the right end pulled along x at 1 m/s of pseudo-time, the left held in x only (free to contract)
    let pulled = |strain: f64| {
        // ten load steps to the end displacement strain × (distance between the held particles)
        let mut sim = pulled_bar(s0, strain * (L - 0.002 - DX) / 10.0);
        sim.advance(10).unwrap();
        sim
    };
    let broken = |sim: &Simulation| {
        let mut n = 0;
        for i in 0..sim.len() {
            sim.fam().each_bond(i, |slot, _| n += !sim.fam().is_alive(slot) as usize);
        }
        n
    };
    // at rest the stretch concentrates by 1.38x next to the held ends (measured: 1.378e-3 at a mean
    // strain of 1e-3, the lattice's boundary layer), so 0.7 s0 stays below s0 everywhere
    let below = pulled(0.7 * s0);
    assert_eq!(broken(&below), 0, "a bar relaxed at 0.7 s0 keeps every bond");
    let above = pulled(1.3 * s0);
    // somewhere a whole cross-section has gone: no bond crosses it
    // and it has failed: the pulled end needs less force than the intact bar carried at 0.7 s0
    let pull = |sim: &Simulation| sim.constraints()[1].reaction(sim.force(), sim.vol())[0].abs();
    let (weak, intact) = (pull(&above), pull(&below));
    assert!(broken(&above) > 0 && weak < 0.5 * intact, "{} bonds broken; {weak} N against {intact} N", broken(&above));
}

#[test]
fn a_step_that_cannot_converge_is_undone() {
    // the bar pulled at its right end (1 m/s of pseudo-time) past its strength: step 1 converges and
    // breaks bonds; step 2, given too few iterations, must leave every part of the state as step 1 did
    let mut sim = pulled_bar(1e-3, 1.1e-3 * 0.017);
    sim.advance(1).unwrap();
    let state = sim.state();
    let zeros = |alive: &[u8]| alive.iter().map(|b| b.count_zeros()).sum::<u32>();
    let broken = zeros(&state.alive) - zeros(&bar(1e-3).fam().alive);
    sim.set_solver(SolverSpec { max_iterations: 5, ..relaxation(1e-5) }).unwrap();
    match sim.advance(1) {
        Err(Error::NotConverged { step, iterations, residual, .. }) => {
            assert_eq!((step, iterations), (2, 5));
            assert!(residual > 1e-5);
        }
        other => panic!("expected no convergence, got {other:?}"),
    }
    assert!(
        sim.state() == state,
        "the model stays as step 1 left it: positions, velocities, forces, bonds, boundaries"
    );
    assert!(broken > 0, "step 1 broke bonds (so their rollback is tested)");
    // and goes on from there as if the failed step had not been tried
    sim.set_solver(relaxation(1e-5)).unwrap();
    sim.advance(1).unwrap();
    let mut again = pulled_bar(1e-3, 1.1e-3 * 0.017);
    again.advance(2).unwrap();
    assert!(sim.cur() == again.cur() && sim.fam().alive == again.fam().alive);
}

#[test]
fn relaxation_is_the_same_on_one_and_two_threads() {
    // 40 x 16 x 16 particles: more than two blocks of the fixed-order sums and of the parallel passes
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let body = common::pmb_body(E, RHO, DX, 1.0);
            let pts = lattice(&Shape::Box { min: [0.0; 3], max: [0.04, 0.016, 0.016] }, DX);
            let mut sim = Simulation::new(&pts, &vec![DX.powi(3); pts.len()], &vec![0; pts.len()], &[body]).unwrap();
            assert!(sim.len() > 10_000);
            let clamp = select(&sim, |x| x[0] < 0.002);
            sim.add_constraint(clamp, &boundary([true; 3], [0.0; 3])).unwrap();
            let tip = select(&sim, |x| x[0] > 0.038);
            let v = tip.len() as f64 * DX.powi(3);
            let load = LoadSpec { key: "loads[0]".into(), force: [0.0, 0.0, -50.0], time: TimeFn::Constant };
            sim.add_load(tip, v, &load).unwrap();
            sim.set_solver(relaxation(1e-3)).unwrap();
            sim.set_dt(0.5);
            sim.advance(2).unwrap();
            (sim.cur().iter().map(|r| r.0.map(f64::to_bits)).collect::<Vec<_>>(), sim.relaxed().total_iterations)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn relaxation_refuses_what_has_no_static_meaning() {
    let (mut sim, _) = clamped_bar(1.0);
    sim.set_velocity(&[0], [1.0, 0.0, 0.0]).unwrap();
    let e = sim.set_solver(relaxation(1e-4)).unwrap_err();
    assert!(matches!(&e, Error::Invalid { key, .. } if key == "solver.kind"), "{e:?}");
    let e = sim.set_solver(SolverSpec { local_damping: 1.0, ..SolverSpec::default() }).unwrap_err();
    assert!(matches!(&e, Error::Invalid { key, .. } if key == "solver.local_damping"), "{e:?}");
}

/// A bar with no bonds stretched, moving at `v0` along x, under a uniform load `force` (N) along x.
fn free_bar(v0: f64, force: f64, solver: SolverSpec) -> Simulation {
    let mut sim = bar(1.0);
    let all: Vec<u32> = (0..sim.len() as u32).collect();
    sim.set_velocity(&all, [v0, 0.0, 0.0]).unwrap();
    let v = sim.len() as f64 * DX.powi(3);
    sim.add_load(all, v, &LoadSpec { key: "loads[0]".into(), force: [force, 0.0, 0.0], time: TimeFn::Constant })
        .unwrap();
    sim.set_solver(solver).unwrap();
    sim.set_dt(0.5 * sim.stable_dt());
    sim
}

#[test]
fn viscous_damping_decays_a_free_motion_exponentially() {
    let alpha = 0.01 / (0.5 * bar(1.0).stable_dt()); // α Δt = 0.01
    let mut sim = free_bar(1.0, 0.0, SolverSpec { viscous_damping: alpha, ..SolverSpec::default() });
    sim.advance(200).unwrap();
    let t = sim.time();
    let v = sim.vel()[0][0];
    // exp(−α t) = exp(−2), to the first order in α Δt of a damping force taken at the half-step
    // velocity (about α t · α Δt / 2 = 1% here; measured 1.0%)
    assert!((v / (-alpha * t).exp() - 1.0).abs() < 1.5e-2, "v = {v}, exp(-α t) = {}", (-alpha * t).exp());
    // and it converges at that order: half the step, half the error
    let mut fine = free_bar(1.0, 0.0, SolverSpec { viscous_damping: alpha, ..SolverSpec::default() });
    fine.set_dt(0.5 * fine.dt());
    fine.advance(400).unwrap();
    let (e1, e2) = (v / (-alpha * t).exp() - 1.0, fine.vel()[0][0] / (-alpha * t).exp() - 1.0);
    assert!((e2 / e1 - 0.5).abs() < 0.05, "errors {e1:e}, {e2:e}");
}

#[test]
fn local_damping_takes_its_share_of_the_force() {
    let a = 0.3;
    let (f, m) = (1.0, RHO * 320.0 * DX.powi(3));
    let mut sim = free_bar(1e-3, f, SolverSpec { local_damping: a, ..SolverSpec::default() });
    sim.advance(100).unwrap();
    // moving along the force: the mean acceleration is (1 − a) F / m (the lattice's own tiny
    // reference forces sum to zero, and so do their damped shares while every particle moves along x)
    let expect = 1e-3 + (1.0 - a) * f / m * sim.time();
    let mean = sim.vel().iter().map(|v| v[0]).sum::<f64>() / sim.len() as f64;
    assert!((mean / expect - 1.0).abs() < 1e-9, "{mean} vs {expect}");
}
