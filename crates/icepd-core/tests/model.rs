//! The one build path (model/build.rs): a case as the engine reads it to a model, the survey of
//! `icepd check` agreeing with it, and the start checks refusing by key.

mod common;

use icepd_core::forces::time_fn::TimeFn;
use icepd_core::geometry::shape::Shape;
use icepd_core::material::Model;
use icepd_core::model::case::{BodyCase, BodyShape, BoundaryCase, CaseSpec, LoadCase, TimeSpec};
use icepd_core::model::{build, survey};
use icepd_core::spec::{BodyModel, BoundarySpec, ContactSpec, LoadSpec, SolverSpec};
use icepd_core::Error;

const DX: f64 = 0.002;

fn body(name: &str, shape: Shape) -> BodyCase {
    let mut b = common::lattice_body(DX);
    b.name = name.into();
    BodyCase {
        name: name.into(),
        model: BodyModel { material: common::material(Model::Pmb, 9e9, 0.25, 900.0, 1e-3), body: b },
        shape: BodyShape::Lattice(shape),
        holes: vec![],
        velocity: [0.0; 3],
        floating: None,
    }
}

fn block(x0: f64, x1: f64) -> Shape {
    Shape::Box { min: [x0, 0.0, 0.0], max: [x1, 0.01, 0.01] }
}

/// A 20 x 10 x 10 mm block, its left end fixed, its right end pulled at 1 m/s and loaded.
fn case() -> CaseSpec {
    let fixed = BoundaryCase {
        spec: BoundarySpec {
            key: "boundaries[0]".into(),
            name: Some("left".into()),
            mask: [true; 3],
            velocity: [0.0; 3],
            time: TimeFn::Constant,
            spring: None,
            at_face: false,
        },
        body: "ice".into(),
        region: block(-1.0, 0.002),
    };
    let pulled = BoundaryCase {
        spec: BoundarySpec {
            key: "boundaries[1]".into(),
            name: None,
            mask: [true, false, false],
            velocity: [1.0, 0.0, 0.0],
            time: TimeFn::Constant,
            spring: None,
            at_face: false,
        },
        body: "ice".into(),
        region: block(0.018, 1.0),
    };
    let load = LoadCase {
        spec: LoadSpec { key: "loads[0]".into(), force: [0.0, 0.0, -10.0], time: TimeFn::Constant },
        body: "ice".into(),
        region: block(0.008, 0.012),
    };
    CaseSpec {
        bodies: vec![body("ice", block(0.0, 0.02))],
        boundaries: vec![fixed, pulled],
        loads: vec![load],
        structures: vec![],
        interfaces: vec![],
        contact: ContactSpec {
            short_range: true,
            short_range_factor: 15.0,
            reference_factor: 0.9,
            restitution: 1.0,
            friction: 0.0,
        },
        gravity: [0.0; 3],
        water: None,
        solver: SolverSpec::default(),
        time: TimeSpec { end: 1e-5, dt: None, safety: 0.7 },
        output: Default::default(),
    }
}

fn refusal(c: &CaseSpec) -> (String, String) {
    match build(c) {
        Err(Error::Invalid { key, reason }) => (key, reason),
        Err(e) => panic!("not a refusal: {e}"),
        Ok(_) => panic!("built"),
    }
}

#[test]
fn build_and_survey_agree() {
    let c = case();
    let (sim, report) = build(&c).unwrap();
    let (sv, pts) = survey(&c).unwrap();
    assert_eq!(sim.len(), 10 * 5 * 5);
    assert_eq!(pts.x.len(), sim.len());
    assert_eq!(report.bodies[0].particles, sim.len());
    assert_eq!(sv.bodies[0].bonds, report.bodies[0].bonds);
    assert_eq!(sv.stable_dt, report.stable_dt);
    assert_eq!((sv.dt, sv.steps), (report.dt, report.steps));
    assert_eq!(report.dt, 0.7 * sim.stable_dt());
    assert_eq!(report.steps, (1e-5 / report.dt - 1e-9).ceil() as u64);
    assert_eq!(report.boundary_names, vec![("left".to_string(), 0)]);
    // E and the wave speed come from the material as the case gives it
    assert!((report.bodies[0].wave_speed - (9e9f64 / 900.0).sqrt()).abs() < 1e-9);
    // built ready to step at the chosen step
    let mut sim = sim;
    assert_eq!(sim.dt(), report.dt);
    sim.advance(3).unwrap();
}

#[test]
fn start_checks_refuse_by_key() {
    let mut c = case();
    c.bodies.push(body("other", block(0.015, 0.03)));
    let (key, why) = refusal(&c);
    // the first body's shape holds a particle of the second
    assert_eq!(key, "bodies.ice.shape");
    assert!(why.starts_with("overlaps body 'other': its particle at (0.016, 0.001, 0.001) m"), "{why}");

    let mut c = case();
    c.boundaries[1].region = block(0.0, 1.0);
    let (key, why) = refusal(&c);
    assert_eq!(key, "boundaries[1]");
    assert!(why.starts_with("prescribes x on 25 particles that boundaries[0] ('left') also prescribes"), "{why}");

    let mut c = case();
    c.loads[0].region = block(0.5, 0.6);
    assert_eq!(refusal(&c), ("loads[0].region".into(), "selects no particle of body 'ice'".into()));

    let mut c = case();
    c.time.dt = Some(1.0);
    let (key, why) = refusal(&c);
    assert_eq!(key, "time.dt");
    assert!(why.starts_with("1 s exceeds the stable estimate "), "{why}");

    let mut c = case();
    c.boundaries[1].spec.velocity = [2000.0, 0.0, 0.0];
    let (key, why) = refusal(&c);
    assert_eq!(key, "boundaries[1].velocity");
    assert!(why.starts_with("moves at 2e+03 m/s, at or above 1581 m/s, half the wave speed"), "{why}");
}
