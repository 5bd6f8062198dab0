//! Compressive strength with a rate law (material/crushing.rs, docs/theory.md §15): under a
//! homogeneous compression a bond is held or crushed by the strength at its mean loading rate (its
//! compression over the time since it began), a rotation is no loading, and a rate-independent
//! strength breaks at σ_c/E.

mod common;

use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape;
use icepd_core::material::calibrate::body_params;
use icepd_core::material::crushing;
use icepd_core::material::{BondParams, Model};
use icepd_core::solver::simulation::Simulation;
use icepd_core::spec::{BodyModel, RateSpec};

const DX: f64 = 1e-3;
const E: f64 = 9e9;

/// A 6 mm cube of ice of compressive strength `sc` (Pa) with rate exponent `m` (none if 0).
fn cube(sc: f64, m: f64) -> (Simulation, Vec<BondParams>) {
    let mut mat = common::material(Model::Pmb, E, 0.25, 900.0, 1.0);
    mat.compressive_strength = Some(sc);
    if m != 0.0 {
        mat.compressive_strength_rate =
            Some(RateSpec { exponent: m, reference_rate: 1.0, lowest_rate: 1e-3, highest_rate: 1e3 });
    }
    let body = body_params(&BodyModel { material: mat, body: common::lattice_body(DX) }).unwrap();
    let pts = lattice(&Shape::Box { min: [0.0; 3], max: [0.006; 3] }, DX);
    let sim = Simulation::new(&pts, &vec![DX.powi(3); pts.len()], &vec![0; pts.len()], &[body]).unwrap();
    let params = sim.bodies().iter().map(|b| b.bond).collect();
    (sim, params)
}

/// Compress the cube homogeneously along z to strain `s`; its particles first compressed `elapsed`
/// seconds ago (none: never loaded); let every compressed bond break as the kernels would at the
/// law's least strength, and let the law decide; the number of z-axis bonds (|ξ| = Δx along z)
/// left alive, of how many.
fn axial_bonds_held(sc: f64, m: f64, s: f64, elapsed: Option<f64>) -> (usize, usize) {
    let (mut sim, params) = cube(sc, m);
    let mut state = sim.state();
    for (c, x) in state.cur.iter_mut().zip(sim.x0()) {
        c.0[2] = x[2] * (1.0 - s);
    }
    sim.restore(state).unwrap();
    let mut start = vec![f64::INFINITY; sim.len()];
    let t = 1.0;
    if let Some(e) = elapsed {
        // the clock starts a step before the step that found the compression
        let dt = 1e-7;
        crushing::record_loading(
            sim.x0(),
            sim.cur(),
            sim.vol(),
            sim.fam(),
            sim.body(),
            &params,
            t - e + dt,
            dt,
            &mut start,
        );
        assert!(start.iter().all(|&x| (x - (t - e)).abs() < 1e-15), "every particle is compressed");
    }
    let mut fam = sim.fam().clone();
    let before = fam.alive.clone();
    fam.alive.iter_mut().for_each(|a| *a = 0);
    crushing::hold(sim.x0(), sim.cur(), sim.vol(), t, &start, &mut fam, sim.body(), &params, &before);
    let (mut alive, mut all) = (0, 0);
    for i in 0..sim.len() {
        fam.each_bond(i, |slot, j| {
            let d = [0, 1, 2].map(|a| sim.x0()[j][a] - sim.x0()[i][a]);
            if d[0] == 0.0 && d[1] == 0.0 && (d[2].abs() - DX).abs() < 1e-12 {
                all += 1;
                alive += fam.is_alive(slot) as usize;
            }
        });
    }
    (alive, all)
}

/// The loading rate is the compression over the time since it began: a bond compressed at 10/s is
/// held where the 10/s strength holds it and crushed at 0.1/s; held for as long again (a mean of
/// 5/s) it keeps most of its strength; never loaded, it has the slowest rate's; compressed within
/// the step its clock starts, the fastest's.
#[test]
fn rate_law_holds_or_crushes_by_the_loading_rate() {
    // Jones (1997): 8.9 MPa at 1/s, m = 0.15 -> σ_c/E = 1.397e-3 at 10/s, 7.00e-4 at 0.1/s
    let (sc, m) = (8.9e6, 0.15);
    let at = |rate: f64| sc * f64::powf(rate, m) / E;
    assert!((at(10.0) - 1.397e-3).abs() < 1e-6 && (at(0.1) - 7.00e-4).abs() < 1e-6);
    let s = 1.0e-3;
    for (strain, elapsed, held) in [
        (s, Some(s / 10.0), true),
        (s, Some(s / 0.1), false),
        (0.99 * at(10.0), Some(0.99 * at(10.0) / 10.0), true),
        (1.01 * at(10.0), Some(1.01 * at(10.0) / 10.0), false),
        // held as long as it took to load: mean 5/s, σ_c/E = 1.259e-3
        (s, Some(2.0 * s / 10.0), true),
        // never loaded: the lowest rate's strength (3.2e-4 at 1e-3 1/s)
        (s, None, false),
        // compressed within the step the clocks start (a first touch): the fastest rate, held
        (s, Some(1e-7), true),
    ] {
        let (alive, all) = axial_bonds_held(sc, m, strain, elapsed);
        assert!(all > 300, "{all}");
        let want = if held { all } else { 0 };
        assert_eq!(alive, want, "strain {strain:.3e}, loaded {elapsed:?} s ago: {alive} of {all} axial bonds held");
    }
}

/// A rotation is no compression: a cube turned 30° about x starts no clock.
#[test]
fn a_rotation_starts_no_loading_clock() {
    let (mut sim, params) = cube(8.9e6, 0.15);
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let mut state = sim.state();
    for (r, x) in state.cur.iter_mut().zip(sim.x0()) {
        r.0[1] = c * x[1] - s * x[2];
        r.0[2] = s * x[1] + c * x[2];
    }
    sim.restore(state).unwrap();
    let mut start = vec![f64::INFINITY; sim.len()];
    crushing::record_loading(sim.x0(), sim.cur(), sim.vol(), sim.fam(), sim.body(), &params, 0.5, 1e-7, &mut start);
    assert!(start.iter().all(|x| x.is_infinite()));
}

/// Without a rate law the kernels break at σ_c/E themselves (the law's least strength is σ_c) and
/// nothing is held back; the compressive stretch is σ_c/E.
#[test]
fn rate_independent_strength_is_a_compressive_stretch() {
    let (_, params) = cube(12.6e6, 0.0);
    assert!(params[0].failure.rate.is_none() && !crushing::any(&params));
    assert!((params[0].failure.s0c - 12.6e6 / E).abs() < 1e-15);
    let (_, rated) = cube(8.9e6, 0.15);
    // the kernels test against the least strength of the law's range, at 1e-3 1/s
    assert!((rated[0].failure.s0c - 8.9e6 * f64::powf(1e-3, 0.15) / E).abs() < 1e-15);
    assert!(crushing::any(&rated));
}
