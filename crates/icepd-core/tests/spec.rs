//! Bodies from a material and a lattice (spec/body.rs, material/calibrate.rs) against the closed
//! forms of docs/physics.md, and the dynamic state (state.rs) taken and put back exactly.

mod common;

use icepd_core::forces::time_fn::TimeFn;
use icepd_core::geometry::lattice::lattice;
use icepd_core::geometry::shape::Shape;
use icepd_core::material::calibrate::body_params;
use icepd_core::material::{failure, lps, pmb, Model};
use icepd_core::solver::simulation::Simulation;
use icepd_core::spec::{BodyModel, BondConstant, BoundarySpec, Failure};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn pmb_constants_from_e_and_g0() {
    // E = 9 GPa, G0 = 12 J/m², Δx = 2 mm, δ = 3.015 Δx: k = E/(3(1 − 2ν)) = 6 GPa at ν = 1/4,
    // c = 18k/(πδ⁴), s0 = sqrt(5 G0/(9 k δ)) (docs/physics.md §2)
    let mut mat = common::material(Model::Pmb, 9e9, 0.25, 900.0, 0.0);
    mat.critical_stretch = None;
    mat.fracture_energy = Some(12.0);
    let body = common::lattice_body(2e-3);
    let d: f64 = 3.015 * 2e-3;
    let b = body_params(&BodyModel { material: mat.clone(), body: body.clone() }).unwrap().bond;
    assert!(rel(b.bulk, 6e9) < 1e-15);
    assert!(rel(b.c, 18.0 * 6e9 / (PI * d.powi(4))) < 1e-14, "{}", b.c);
    assert!(rel(b.failure.s0, (5.0 * 12.0 / (9.0 * 6e9 * d)).sqrt()) < 1e-14, "{}", b.failure.s0);
    assert!(b.failure.s0c.is_infinite() && b.failure.wc.is_infinite());
    // calibrated: the micromodulus over the lattice's modulus ratio (below 1 at 3 spacings)
    let cal = BodyModel {
        material: mat.clone(),
        body: icepd_core::spec::BodySpec { bond_constant: BondConstant::Calibrated, ..body.clone() },
    };
    let ratio = pmb::lattice_modulus_ratio(3.015);
    assert!(ratio > 0.5 && ratio < 1.0, "{ratio}");
    assert_eq!(body_params(&cal).unwrap().bond.c, b.c / ratio);
    // energy failure: no critical stretch, w_c = G0 / (Σ_cross β Δx⁴) on the lattice
    let en = BodyModel { material: icepd_core::spec::MaterialSpec { failure: Failure::Energy, ..mat }, body };
    let e = body_params(&en).unwrap().bond;
    assert!(e.failure.s0.is_infinite());
    assert!(rel(e.failure.wc, 12.0 / (failure::crossing_moment(3.015) * 2e-3f64.powi(4))) < 1e-14);
}

#[test]
fn lps_constants_and_a_missing_strength() {
    // LPS, ν = 0.33: K and G from E; the stable-step micromodulus from K + 4G/3 over 1.8
    let m = common::material(Model::Lps, 7e9, 0.33, 900.0, 1e-3);
    let b = body_params(&BodyModel { material: m.clone(), body: common::lattice_body(1e-3) }).unwrap().bond;
    let (k, g) = (7e9 / (3.0 * (1.0 - 0.66)), 7e9 / 2.66);
    assert!(rel(b.bulk, k) < 1e-15 && rel(b.shear, g) < 1e-15);
    assert!(rel(b.c, 18.0 * (k + 4.0 * g / 3.0) / 1.8 / (PI * (3.015e-3f64).powi(4))) < 1e-14);
    assert_eq!(b.failure.s0, 1e-3);
    // calibrated: the shear modulus over the lattice's shear ratio
    let body = icepd_core::spec::BodySpec { bond_constant: BondConstant::Calibrated, ..common::lattice_body(1e-3) };
    let c = body_params(&BodyModel { material: m.clone(), body: body.clone() }).unwrap().bond;
    assert_eq!(c.shear, g / lps::lattice_shear_ratio(3.015, false));
    // neither a critical stretch nor a fracture energy: refused, naming the material
    let none = icepd_core::spec::MaterialSpec { critical_stretch: None, ..m };
    match body_params(&BodyModel { material: none, body }) {
        Err(icepd_core::Error::Invalid { key, .. }) => assert_eq!(key, "materials.ice"),
        other => panic!("{other:?}"),
    }
}

/// A 6³ block pulled at one face, some bonds broken, so that every part of the state is non-trivial.
fn pulled() -> Simulation {
    let dx = 1e-3;
    let pts = lattice(&Shape::Box { min: [0.0; 3], max: [6.0 * dx; 3] }, dx);
    let mut sim = Simulation::new(
        &pts,
        &vec![dx * dx * dx; pts.len()],
        &vec![0; pts.len()],
        &[common::pmb_body(7e9, 900.0, dx, 2e-3)],
    )
    .unwrap();
    let face: Vec<u32> = (0..sim.len() as u32).filter(|&i| sim.x0()[i as usize][0] > 5.0 * dx).collect();
    let pull = BoundarySpec {
        key: "boundaries[0]".into(),
        name: None,
        mask: [true, false, false],
        velocity: [20.0, 0.0, 0.0],
        time: TimeFn::Ramp { duration: 1e-6 },
        spring: None,
        at_face: false,
    };
    sim.add_constraint(face, &pull).unwrap();
    sim.set_dt(0.5 * sim.stable_dt());
    sim
}

#[test]
fn state_round_trip_is_exact() {
    let mut a = pulled();
    a.advance(120).unwrap();
    let taken = a.state();
    assert!(taken.alive.iter().any(|&g| g != 0xff), "no bond broke: the test would not cover the alive bits");
    assert!(taken.constraint_displacement[0][0] > 0.0);
    a.advance(80).unwrap();
    let after = a.state();

    // put back into a model built the same way: the same state, then the same 80 steps
    let mut b = pulled();
    b.restore(taken.clone()).unwrap();
    assert_eq!(b.state(), taken);
    b.advance(80).unwrap();
    assert_eq!(b.state(), after, "a restored run must continue bit for bit");

    // a state of another model is refused, and leaves the model as it was
    let mut other = taken.clone();
    other.vel.pop();
    assert!(b.restore(other).is_err());
    assert_eq!(b.state(), after);
    let mut other = taken;
    other.constraint_displacement.push([0.0; 3]);
    assert!(b.restore(other).is_err());
}
