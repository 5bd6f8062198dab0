//! Interface checks (docs/physics.md §7): the crossing bonds a cubic lattice has, the calibration sums,
//! momentum conservation, thread independence, and the stripping rate.

mod common;

use icepd_core::forces::interface::{InterfaceSpec, ShearCalibration, Strength};
use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape;
use icepd_core::observe;
use icepd_core::solver::simulation::{BodyParams, Simulation};

const DX: f64 = 1e-3;

fn material(e: f64, rho: f64) -> BodyParams {
    common::pmb_body(e, rho, DX, 1.0)
}

/// An `n x n` column of `top` ice layers on `bottom` aluminium layers.
fn stack(n: usize, bottom: usize, top: usize) -> Simulation {
    let w = n as f64 * DX;
    let a = lattice(&Shape::Box { min: [0.0, 0.0, bottom as f64 * DX], max: [w, w, (bottom + top) as f64 * DX] }, DX);
    let b = lattice(&Shape::Box { min: [0.0; 3], max: [w, w, bottom as f64 * DX] }, DX);
    let pts: Vec<[f64; 3]> = a.iter().chain(&b).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= a.len()) as u16).collect();
    let vols = vec![DX * DX * DX; pts.len()];
    Simulation::new(&pts, &vols, &ids, &[material(9e9, 900.0), material(70e9, 2700.0)]).unwrap()
}

fn spec(tensile: Strength, shear: Strength) -> InterfaceSpec {
    InterfaceSpec {
        name: "adhesion".into(),
        key: "interfaces[0]".into(),
        bodies: [0, 1],
        normal: [0.0, 0.0, -1.0], // either orientation: the build points it from the first body to the second
        tensile,
        shear,
        shear_calibration: ShearCalibration::All,
    }
}

/// Ice (`a` columns wide in x, 6 in y, 3 layers) on a substrate (`b` wide, 4 layers), both from x = 0
/// and a further `shift` columns along x for the ice.
fn offset_stack(a: usize, b: usize, shift: usize) -> Simulation {
    let x = |k: usize| k as f64 * DX;
    let ice = lattice(&Shape::Box { min: [x(shift), 0.0, x(4)], max: [x(shift + a), x(6), x(7)] }, DX);
    let sub = lattice(&Shape::Box { min: [0.0; 3], max: [x(b), x(6), x(4)] }, DX);
    let pts: Vec<[f64; 3]> = ice.iter().chain(&sub).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= ice.len()) as u16).collect();
    let vols = vec![DX * DX * DX; pts.len()];
    Simulation::new(&pts, &vols, &ids, &[material(9e9, 900.0), material(70e9, 2700.0)]).unwrap()
}

/// The area is where the bodies face each other (an outside probe found ice overhanging its
/// substrate counted up to a horizon beyond the edge, so its critical stretches came out √1.4 too
/// large): ice 10 wide on a substrate 5 wide, ice 5 wide on 10, and ice 10 wide shifted 5 along
/// a substrate 10 wide all face over 5 × 6 cells.
/// Ice at `dx_ice` over a substrate at `dx_sub`, boxes touching at z = 0: ice [x0, x0 + wx] × [0, 6 mm]
/// × [0, 3 dx_ice], substrate [0, 6 mm]² × [−4 dx_sub, 0].
fn touching(dx_ice: f64, dx_sub: f64, x0: f64, wx: f64) -> Simulation {
    let ice = lattice(&Shape::Box { min: [x0, 0.0, 0.0], max: [x0 + wx, 6e-3, 3.0 * dx_ice] }, dx_ice);
    let sub = lattice(&Shape::Box { min: [0.0, 0.0, -4.0 * dx_sub], max: [6e-3, 6e-3, 0.0] }, dx_sub);
    let pts: Vec<[f64; 3]> = ice.iter().chain(&sub).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= ice.len()) as u16).collect();
    let vols: Vec<f64> = ids.iter().map(|&b| if b == 0 { dx_ice.powi(3) } else { dx_sub.powi(3) }).collect();
    let bodies = [common::pmb_body(9e9, 900.0, dx_ice, 1.0), common::pmb_body(70e9, 2700.0, dx_sub, 1.0)];
    Simulation::new(&pts, &vols, &ids, &bodies).unwrap()
}

/// The facing area with other spacings and half-cell shifts (the overlap of the two layers' cells,
/// exact for aligned lattices): 2 mm ice over a 0.5 mm skin (4 times finer) and 0.5 mm ice over a
/// 2 mm skin both face over the whole 6 × 6 mm; ice 6 mm wide shifted half a spacing (0.5 mm) along x
/// faces over 5.5 × 6 mm.
#[test]
fn the_facing_area_with_other_spacings_and_shifts() {
    let mm = 1e-3;
    for (dx_ice, dx_sub, x0, expect) in
        [(2.0 * mm, 0.5 * mm, 0.0, 36.0), (0.5 * mm, 2.0 * mm, 0.0, 36.0), (1.0 * mm, 1.0 * mm, 0.5 * mm, 33.0)]
    {
        let mut sim = touching(dx_ice, dx_sub, x0, 6.0 * mm);
        let cal = sim.add_interface(&spec(Strength::Stretch(1e-3), Strength::Stretch(1e-3))).unwrap();
        assert!((cal.area / (mm * mm) - expect).abs() < 1e-9, "ice {dx_ice} on {dx_sub}, shift {x0}: {}", cal.area);
    }
}

#[test]
fn the_area_is_where_the_bodies_face_each_other() {
    for (a, b, shift) in [(10, 5, 0), (5, 10, 0), (10, 10, 5)] {
        let mut sim = offset_stack(a, b, shift);
        let cal = sim.add_interface(&spec(Strength::Energy(1.0), Strength::Energy(0.4))).unwrap();
        assert!((cal.area - 30.0 * DX * DX).abs() < 1e-12, "ice {a} on {b} shifted {shift}: {}", cal.area);
        assert_eq!(cal.tensile_bonds, 6 * 30, "ice {a} on {b} shifted {shift}");
    }
}

/// With δ = 3.015 Δx a column crossing a lattice plane holds vertical bonds of 1, 2 and 3 spacings:
/// 1 + 2 + 3 = 6 tensile bonds per column when both sides have three layers or more; the area is
/// n² Δx²; the calibrated stretches solve the two energy sums exactly.
#[test]
fn crossing_bonds_and_calibration() {
    let mut sim = stack(8, 4, 3);
    let dt0 = sim.stable_dt();
    let cal = sim.add_interface(&spec(Strength::Energy(1.0), Strength::Energy(0.4))).unwrap();
    assert_eq!(cal.tensile_bonds, 6 * 64);
    assert!((cal.area - 64.0 * DX * DX).abs() < 1e-12, "{}", cal.area);
    assert!((cal.offset - (-4.0 * DX)).abs() < 1e-12, "plane midway between the layers, got {}", cal.offset);
    let gs = cal.shear_energy_coefficient * cal.shear_stretch.powi(2);
    let gt = gs + cal.tensile_energy_coefficient * cal.tensile_stretch.powi(2);
    assert!((gs - 0.4).abs() < 1e-12 && (gt - 1.0).abs() < 1e-12, "{gs} {gt}");
    // about 0.4 of the shear bonds' energy coefficient leans along an in-plane axis
    assert!(cal.slip_share > 0.3 && cal.slip_share < 0.5, "{}", cal.slip_share);
    // the stiffer interface bonds shorten the stable step, never lengthen it
    assert!(sim.stable_dt() <= dt0);
    // a second interface between the same bodies is refused
    assert!(sim.add_interface(&spec(Strength::Energy(1.0), Strength::Energy(0.4))).is_err());
}

/// `shear_calibration = "slip"` (docs/theory.md §11): the shear sum counts only the share of the
/// shear bonds a slip stretches, so G_S = slip_share · k_S s_S² and the shear stretch is that of
/// "all" over √slip_share; the tensile sum still solves G_T = k_T s_T² + k_S s_S².
#[test]
fn the_slip_calibration_counts_the_shear_bonds_a_slip_stretches() {
    let (gt, gs) = (2.0, 0.4);
    let all = stack(8, 4, 3).add_interface(&spec(Strength::Energy(gt), Strength::Energy(gs))).unwrap();
    let slip_spec =
        InterfaceSpec { shear_calibration: ShearCalibration::Slip, ..spec(Strength::Energy(gt), Strength::Energy(gs)) };
    let slip = stack(8, 4, 3).add_interface(&slip_spec).unwrap();
    assert_eq!(slip.slip_share, all.slip_share);
    let ks = slip.shear_energy_coefficient;
    assert!((slip.slip_share * ks * slip.shear_stretch.powi(2) - gs).abs() < 1e-12, "{slip:?}");
    assert!((slip.shear_stretch * slip.slip_share.sqrt() - all.shear_stretch).abs() < 1e-12 * all.shear_stretch);
    let g = slip.tensile_energy_coefficient * slip.tensile_stretch.powi(2) + ks * slip.shear_stretch.powi(2);
    assert!((g - gt).abs() < 1e-12, "{g}");
    assert!(slip.tensile_stretch < all.tensile_stretch, "the shear bonds take more of G_T");
}

#[test]
fn tensile_energy_below_the_shear_share_is_refused() {
    let mut sim = stack(6, 3, 3);
    let e = sim.add_interface(&spec(Strength::Energy(0.3), Strength::Energy(0.5))).unwrap_err();
    assert!(e.to_string().contains("tensile_fracture_energy"), "{e}");
}

#[test]
fn overlapping_bodies_are_refused() {
    let a = lattice(&Shape::Box { min: [0.0; 3], max: [0.006, 0.006, 0.004] }, DX);
    let b = lattice(&Shape::Box { min: [0.0, 0.0, 0.0015], max: [0.006, 0.006, 0.006] }, DX);
    let pts: Vec<[f64; 3]> = a.iter().chain(&b).copied().collect();
    let ids: Vec<u16> = (0..pts.len()).map(|i| (i >= a.len()) as u16).collect();
    let vols = vec![DX * DX * DX; pts.len()];
    let mut sim = Simulation::new(&pts, &vols, &ids, &[material(9e9, 900.0), material(70e9, 2700.0)]).unwrap();
    let e = sim.add_interface(&spec(Strength::Stretch(1e-3), Strength::Stretch(1e-3))).unwrap_err();
    assert!(e.to_string().contains("do not face each other"), "{e}");
}

/// Interface forces are pairwise equal and opposite: no external force, no momentum change, and the
/// same bits on one and two threads; pulling the layers apart breaks interface bonds and strips the
/// ice.
#[test]
fn momentum_threads_and_stripping() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = stack(6, 3, 3);
            sim.add_interface(&spec(Strength::Stretch(2e-4), Strength::Stretch(1e-4))).unwrap();
            sim.set_dt(0.5 * sim.stable_dt());
            // apart along the normal; the body momenta nearly cancel (2700/900 · 3/3 layers)
            let v = sim.body().iter().map(|&b| if b == 0 { [0.0, 0.0, 2.0] } else { [0.0, 0.0, -0.6667] }).collect();
            sim.set_velocities(v).unwrap();
            let p0 = observe::momentum(&sim);
            sim.advance(1500).unwrap();
            let p1 = observe::momentum(&sim);
            let strip = sim.interfaces()[0].stripping_rate();
            (sim.cur().iter().map(|c| c.0).collect::<Vec<_>>(), p0, p1, strip)
        })
    };
    let (a, p0, p1, strip) = run(1);
    let (b, ..) = run(2);
    assert!(a == b, "results differ between 1 and 2 threads");
    let scale = 0.5 * (6.0f64 * 6.0 * 3.0) * DX.powi(3) * 2700.0 * 1.0;
    for k in 0..3 {
        assert!((p1[k] - p0[k]).abs() < 1e-10 * scale, "momentum changed: {p0:?} -> {p1:?}");
    }
    assert!(strip > 0.99, "the layers flew apart but the stripping rate is {strip}");
}
