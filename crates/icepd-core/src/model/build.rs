//! The one build path: a case (`CaseSpec`) to a `Simulation` ready to step, with every derived
//! constant, start check and limit; and the survey `icepd check` makes, the same path without the
//! families (docs/case-format.md; the order below is the order of the refusals).

use super::afloat::{rest, Rest};
use super::case::CaseSpec;
use super::checks::{boundary_selections, overlap, select, structures_start};
use super::limits::{check_damping, check_history, check_speeds, runaway_speed, time_step};
use super::points::{body_points, pairwise_sum, Points};
use super::report::BodyReport;
use crate::contact::structure::Structure;
use crate::discretization::thin;
use crate::error::Error;
use crate::forces::interface::Calibration;
use crate::solver::simulation::{survey_model, BodyParams, Simulation};
use crate::spec::{InterfaceSpec, WaterSpec};
use serde::Serialize;

/// What the build found, beside the model.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub bodies: Vec<BodyReport>,
    /// Named boundaries with their constraint index (their reactions).
    pub boundary_names: Vec<(String, usize)>,
    /// Each structure's penalty stiffness per body, N/m per particle (zeros for a constraint).
    pub contact_stiffness: Vec<(String, Vec<f64>)>,
    /// Each interface's calibration.
    pub interfaces: Vec<(String, Calibration)>,
    pub stable_dt: f64,
    pub dt: f64,
    pub steps: u64,
    /// The model's arrays, bytes.
    pub bytes: usize,
    /// Where the bodies in the water float at rest (survey only, afloat.rs).
    pub water: Vec<Rest>,
}

/// An engine refusal without a key gets `key`.
fn keyed(key: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::Invalid { key: k, reason } if k.is_empty() => Error::Invalid { key: key.into(), reason },
        e => e,
    }
}

/// The engine's "body K: reason" refusals keyed by the body's name, `bodies.NAME`.
fn body_named(case: &CaseSpec) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::Invalid { key, reason } if key == "bodies" => {
            let named = reason.strip_prefix("body ").and_then(|r| r.split_once(": ")).and_then(|(k, why)| {
                let b = case.bodies.get(k.parse::<usize>().ok()?)?;
                Some(Error::Invalid { key: format!("bodies.{}", b.name), reason: why.to_string() })
            });
            named.unwrap_or(Error::Invalid { key, reason })
        }
        e => e,
    }
}

/// Every body's constants (report, parameters), in case order.
fn constants(case: &CaseSpec) -> Result<(Vec<BodyReport>, Vec<BodyParams>), Error> {
    let mut out = (Vec::new(), Vec::new());
    for (k, b) in case.bodies.iter().enumerate() {
        let (r, p) = BodyReport::new(&b.name, k, &b.model).map_err(keyed(&format!("bodies.{}", b.name)))?;
        out.0.push(r);
        out.1.push(p);
    }
    Ok(out)
}

fn count_particles(reports: &mut [BodyReport], body: &[u16]) {
    for &b in body {
        reports[b as usize].particles += 1;
    }
}

fn wave_speeds(reports: &[BodyReport]) -> Vec<f64> {
    reports.iter().map(|r| r.wave_speed).collect()
}

/// Build the model a case asks for (in the caller's thread pool).
pub fn build(case: &CaseSpec) -> Result<(Simulation, Report), Error> {
    let (mut bodies, params) = constants(case)?;
    let pts = body_points(case)?;
    overlap(case, &pts)?;
    count_particles(&mut bodies, &pts.body);
    let mut sim =
        Simulation::new(&pts.x, &pts.volume, &pts.body, &params).map_err(keyed("bodies")).map_err(body_named(case))?;
    drop(pts);
    let built_s0: Vec<f64> = sim.params().iter().map(|p| p.failure.s0).collect();
    for (k, r) in bodies.iter_mut().enumerate() {
        r.bonds = sim.body_bonds[k];
        r.critical_stretch = built_s0[k];
        r.layers = thin::layers(&sim.x0[sim.body_ranges[k].clone()], params[k].bond.spacing);
    }
    let mut interfaces = Vec::new();
    for itf in &case.interfaces {
        let index = |n: &String| case.body_index(n).map(|k| k as u16).unwrap_or(u16::MAX);
        let spec = InterfaceSpec { bodies: [index(&itf.bodies[0]), index(&itf.bodies[1])], ..itf.spec.clone() };
        interfaces.push((spec.name.clone(), sim.add_interface(&spec).map_err(keyed(&spec.key))?));
    }
    let auto = sim.auto_contact_stiffness();
    let mut contact_stiffness = Vec::new();
    for s in &case.structures {
        let k = match (s.constraint, s.stiffness) {
            (true, _) => vec![0.0; auto.len()],
            (false, None) => auto.clone(),
            (false, Some(k)) => vec![k; auto.len()],
        };
        let key = format!("{}.shape", s.key);
        let st = Structure::new(s.clone(), k.clone()).map_err(|why| Error::invalid(&key, why))?;
        sim.add_structure(st).map_err(keyed(&key))?;
        contact_stiffness.push((s.name.clone(), k));
    }
    sim.enable_contact(&case.contact);
    // `at_face` boundaries stiffen the bonds into their faces: the step allows for them (a spring's
    // stiffness is far below the bonds', and the safety factor covers it)
    let held_at_face = case.boundaries.iter().any(|b| b.spec.at_face);
    let mut boundary_names = Vec::new();
    if held_at_face {
        boundary_names = add_boundaries(case, &mut sim)?;
        sim.settle_faces();
    }
    let (dt, steps) = time_step(case, sim.stable_dt)?;
    let wave = wave_speeds(&bodies);
    check_history(case, dt, steps)?;
    check_speeds(case, &wave, dt)?;
    sim.dt = dt;

    let members = |sim: &Simulation, k: usize| -> Vec<u32> {
        (sim.body_ranges[k].start as u32..sim.body_ranges[k].end as u32).collect()
    };
    for (k, b) in case.bodies.iter().enumerate() {
        if b.velocity.iter().any(|&v| v != 0.0) {
            let idx = members(&sim, k);
            sim.set_velocity(&idx, b.velocity)?;
        }
    }
    if !held_at_face {
        boundary_names = add_boundaries(case, &mut sim)?;
    }
    for (k, b) in case.bodies.iter().enumerate() {
        if let Some((water_density, gravity)) = b.floating {
            let z = sim.x0[sim.body_ranges[k].clone()].iter().map(|p| p[2]);
            let (lo, hi) = z.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), z| (l.min(z), h.max(z)));
            sim.add_buoyancy(k, water_density, gravity, hi - lo + b.model.body.spacing)?;
        }
    }
    add_water(case, &mut sim).map_err(keyed("water"))?;
    for ld in &case.loads {
        let sel = select(case, &ld.region, &ld.body, &ld.spec.key, &sim.x0, &sim.body)?;
        let vols: Vec<f64> = sel.iter().map(|&i| sim.vol[i as usize]).collect();
        sim.add_load(sel, pairwise_sum(&vols), &ld.spec)?;
    }
    sim.speed_limit = runaway_speed(case, &wave);
    check_damping(case, dt)?;
    sim.set_solver(case.solver.clone()).map_err(keyed("solver"))?;
    let report = Report {
        bodies,
        boundary_names,
        contact_stiffness,
        interfaces,
        stable_dt: sim.stable_dt,
        dt,
        steps,
        bytes: sim.bytes(),
        water: Vec::new(),
    };
    Ok((sim, report))
}

/// The case's boundaries in order, and the named ones with their constraint index.
fn add_boundaries(case: &CaseSpec, sim: &mut Simulation) -> Result<Vec<(String, usize)>, Error> {
    let mut names = Vec::new();
    for (bc, sel) in case.boundaries.iter().zip(boundary_selections(case, &sim.x0, &sim.body)?) {
        let k = sim.add_constraint(sel, &bc.spec)?;
        if let Some(name) = bc.spec.name.as_deref().filter(|n| !n.is_empty()) {
            names.push((name.to_string(), k));
        }
    }
    Ok(names)
}

/// `[gravity]` on every body and the `[water]` its bodies float in (docs/theory.md §13b).
fn add_water(case: &CaseSpec, sim: &mut Simulation) -> Result<(), Error> {
    if case.gravity.iter().any(|&g| g != 0.0) {
        sim.set_gravity(case.gravity)?;
    }
    if let Some(w) = &case.water {
        let bodies = w.bodies.iter().map(|n| case.body_index(n).unwrap_or(usize::MAX)).collect();
        sim.add_water(WaterSpec {
            key: "water".into(),
            level: w.level,
            density: w.density,
            drag_coefficient: w.drag_coefficient,
            added_mass: w.added_mass,
            current: w.current,
            bodies,
        })?;
    }
    Ok(())
}

/// What `icepd check` reports: the build's checks, bonds, stable step and memory without the
/// families (a model is built where only a built one knows the step: interfaces, a relaxation,
/// structures of given stiffness).
pub fn survey(case: &CaseSpec) -> Result<(Report, Points), Error> {
    let (mut bodies, params) = constants(case)?;
    let pts = body_points(case)?;
    overlap(case, &pts)?;
    boundary_selections(case, &pts.x, &pts.body)?;
    for ld in &case.loads {
        select(case, &ld.region, &ld.body, &ld.spec.key, &pts.x, &pts.body)?;
    }
    for w in &case.output.watches {
        if let Some(region) = &w.region {
            select(case, region, &w.body, &w.key, &pts.x, &pts.body)?;
        }
    }
    structures_start(case, &pts)?;
    count_particles(&mut bodies, &pts.body);
    let sv =
        survey_model(&pts.x, &pts.volume, &pts.body, &params).map_err(keyed("bodies")).map_err(body_named(case))?;
    for (k, r) in bodies.iter_mut().enumerate() {
        r.bonds = sv.body_bonds[k];
        r.layers = sv.layers[k];
        r.plate = sv.plate_moduli[k];
        r.critical_stretch = sv.critical_stretch[k];
    }
    let (mut stable, mut bytes, mut interfaces) = (sv.stable_dt, sv.bytes, Vec::new());
    if !case.interfaces.is_empty() || case.relaxation() || case.boundaries.iter().any(|b| b.spec.at_face) {
        // interface bonds and `at_face` boundaries change the stable step; a relaxation is refused
        // what it cannot take only by a built model (solver/setup.rs)
        let (sim, report) = build(case)?;
        stable = sim.stable_dt;
        for (r, b) in bodies.iter_mut().zip(&report.bodies) {
            r.bonds = b.bonds;
        }
        interfaces = report.interfaces;
        bytes = sim.bytes();
    } else if !case.structures.is_empty() {
        if case.structures.iter().any(|s| s.stiffness.is_some()) {
            // given stiffnesses: build the model for its exact stable step
            stable = build(case)?.0.stable_dt;
        } else if !case.structures.iter().all(|s| s.constraint) {
            // a constraint leaves the step as it is
            for (r, &d) in bodies.iter().zip(&sv.contact_stable_dt) {
                if r.particles > 0 {
                    stable = stable.min(d);
                }
            }
        }
    }
    let (dt, steps) = time_step(case, stable)?;
    check_history(case, dt, steps)?;
    check_speeds(case, &wave_speeds(&bodies), dt)?;
    let report = Report {
        bodies,
        boundary_names: Vec::new(),
        contact_stiffness: Vec::new(),
        interfaces,
        stable_dt: stable,
        dt,
        steps,
        bytes,
        water: rest(case, &pts),
    };
    Ok((report, pts))
}
