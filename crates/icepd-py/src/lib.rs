//! Thin PyO3 binding of icepd-core: array conversion and error mapping only, no physics.

use icepd_core::boundary::Constraint;
use icepd_core::buoyancy::Buoyancy;
use icepd_core::fragments;
use icepd_core::interface::{InterfaceSpec, ShearCalibration, Strength};
use icepd_core::lattice;
use icepd_core::load::Load;
use icepd_core::material::{lps, pmb, BondParams, Model};
use icepd_core::observe;
use icepd_core::shape::Shape;
use icepd_core::simulation::{survey_model, BodyParams, Simulation as CoreSim};
use icepd_core::structure::{Geometry, Structure};
use icepd_core::time_fn::TimeFn;
use icepd_core::Error;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict};

mod panics;
use panics::guarded;

create_exception!(_core, InstabilityError, PyRuntimeError);

fn to_py(e: Error) -> PyErr {
    match e {
        Error::Invalid(m) => PyValueError::new_err(m),
        Error::Unstable { step, time, particle, position, speed } => {
            let msg = e.to_string();
            InstabilityError::new_err((msg, step, time, particle, position.to_vec(), speed))
        }
        Error::Penetration { step, time, particle, position, .. } => {
            let msg = e.to_string();
            InstabilityError::new_err((msg, step, time, particle, position.to_vec(), 0.0))
        }
    }
}

fn shape(kind: &str, p: &[f64]) -> PyResult<Shape> {
    let v3 = |k: usize| [p[k], p[k + 1], p[k + 2]];
    let need = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!("shape {kind} takes {n} numbers, got {}", p.len())))
        }
    };
    match kind {
        "box" => need(6).map(|_| Shape::Box { min: v3(0), max: v3(3) }),
        "sphere" => need(4).map(|_| Shape::Sphere { center: v3(0), radius: p[3] }),
        "cylinder" => {
            need(8)?;
            Shape::cylinder(v3(0), v3(3), p[6], p[7]).ok_or_else(|| PyValueError::new_err("cylinder axis is zero"))
        }
        _ => Err(PyValueError::new_err(format!("unknown shape {kind}"))),
    }
}

fn time_fn(kind: &str, a: Vec<f64>, b: Vec<f64>) -> PyResult<TimeFn> {
    match kind {
        "constant" => Ok(TimeFn::Constant),
        "ramp" => Ok(TimeFn::Ramp { duration: a[0] }),
        "half_sine" => Ok(TimeFn::HalfSine { duration: a[0] }),
        "table" => Ok(TimeFn::Table { t: a, v: b }),
        _ => Err(PyValueError::new_err(format!("unknown time function {kind}"))),
    }
}

/// A case time function's value, or its integral from 0, at each of `t` (time_fn.rs).
#[pyfunction]
fn time_function(kind: &str, a: Vec<f64>, b: Vec<f64>, t: Vec<f64>, integral: bool) -> PyResult<Vec<f64>> {
    let f = time_fn(kind, a, b)?;
    Ok(t.iter().map(|&x| if integral { f.integral(x) } else { f.value(x) }).collect())
}

fn points3(a: &PyReadonlyArray2<f64>) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(PyValueError::new_err("points must have 3 columns"));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

fn array3<'py>(py: Python<'py>, v: &[[f64; 3]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    flat.into_pyarray(py).reshape([v.len(), 3])
}

/// Lattice cell centres of a shape (case-format.md "Lattice").
#[pyfunction]
fn lattice_points<'py>(
    py: Python<'py>,
    kind: &str,
    params: Vec<f64>,
    spacing: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let s = shape(kind, &params)?;
    let pts = py.detach(|| guarded(|| lattice::lattice(&s, spacing))).map_err(PyValueError::new_err)?;
    array3(py, &pts)
}

/// A rigid structure from the binding's arguments: shape `kind` with its numbers (and a mesh's
/// vertices and triangles), motion (velocity, angular velocity, pivot, friction), per-body penalty
/// stiffness and time function.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn structure(
    name: String,
    kind: &str,
    params: &[f64],
    (velocity, angular_velocity, pivot, friction): ([f64; 3], [f64; 3], [f64; 3], f64),
    stiffness: Vec<f64>,
    (time_kind, time_a, time_b): (&str, Vec<f64>, Vec<f64>),
    vertices: Option<PyReadonlyArray2<f64>>,
    triangles: Option<PyReadonlyArray2<u32>>,
) -> PyResult<Structure> {
    let p = params;
    let v3 = |k: usize| [p[k], p[k + 1], p[k + 2]];
    let need = |n: usize| {
        if p.len() == n {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!("structure {kind} takes {n} numbers, got {}", p.len())))
        }
    };
    let geometry = match kind {
        "plane" => need(6).map(|_| Geometry::Plane { point: v3(0), normal: v3(3) })?,
        "box" => need(6).map(|_| Geometry::Box { min: v3(0), max: v3(3) })?,
        "cylinder" => need(8).map(|_| Geometry::Cylinder { base: v3(0), axis: v3(3), radius: p[6], length: p[7] })?,
        "sphere" => need(4).map(|_| Geometry::Sphere { center: v3(0), radius: p[3] })?,
        "mesh" => {
            let (Some(v), Some(t)) = (vertices, triangles) else {
                return Err(PyValueError::new_err("a mesh structure needs vertices and triangles"));
            };
            let t = t.as_array();
            if t.ncols() != 3 {
                return Err(PyValueError::new_err("triangles must have 3 columns"));
            }
            let triangles = t.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
            Geometry::Mesh { vertices: points3(&v)?, triangles }
        }
        _ => return Err(PyValueError::new_err(format!("unknown structure shape {kind}"))),
    };
    let time = time_fn(time_kind, time_a, time_b)?;
    Structure::new(name, &geometry, velocity, angular_velocity, pivot, time, friction, stiffness)
        .map_err(PyValueError::new_err)
}

/// Why particles (reference centres `points`, contact radii `radius`) cannot start where they are
/// against a structure (inside it, or pressed into it), or None; the check `add_structure` makes,
/// for `icepd check`, which builds no model.
#[pyfunction]
#[pyo3(signature = (name, kind, params, velocity, angular_velocity, pivot, time_kind, time_a, time_b, vertices, triangles, points, radius))]
#[allow(clippy::too_many_arguments)]
fn structure_refusal(
    py: Python<'_>,
    name: String,
    kind: &str,
    params: Vec<f64>,
    velocity: [f64; 3],
    angular_velocity: [f64; 3],
    pivot: [f64; 3],
    time_kind: &str,
    time_a: Vec<f64>,
    time_b: Vec<f64>,
    vertices: Option<PyReadonlyArray2<f64>>,
    triangles: Option<PyReadonlyArray2<u32>>,
    points: PyReadonlyArray2<f64>,
    radius: Vec<f64>,
) -> PyResult<Option<String>> {
    let pts = points3(&points)?;
    if radius.len() != pts.len() {
        return Err(PyValueError::new_err("one radius per point is needed"));
    }
    let motion = (velocity, angular_velocity, pivot, 0.0);
    let s =
        structure(name.clone(), kind, &params, motion, vec![1.0], (time_kind, time_a, time_b), vertices, triangles)?;
    py.detach(|| guarded(|| s.start_overlap(0.0, pts.len(), |i| pts[i], |i| radius[i]).refusal(&name, &pts)))
        .map_err(PyValueError::new_err)
}

/// The closest pair of particles of different bodies placed nearer than `factor (r_i + r_j)` (r the
/// contact radius per body), as (i, j, distance), or None: bodies placed overlapping.
#[pyfunction]
fn closest_across_bodies(
    py: Python<'_>,
    points: PyReadonlyArray2<f64>,
    body: Vec<u16>,
    radius: Vec<f64>,
    factor: f64,
) -> PyResult<Option<(usize, usize, f64)>> {
    let pts = points3(&points)?;
    if body.len() != pts.len() || body.iter().any(|&b| b as usize >= radius.len()) {
        return Err(PyValueError::new_err("one body id per point, each with a radius, is needed"));
    }
    let cur: Vec<icepd_core::record::Rec> =
        pts.iter().map(|p| icepd_core::record::Rec([p[0], p[1], p[2], 0.0])).collect();
    let most = factor * radius.iter().cloned().fold(0.0, f64::max);
    py.detach(|| {
        guarded(|| {
            icepd_core::cell_pairs::closest_across_bodies(&cur, &body, |i| factor * radius[body[i] as usize], most)
        })
    })
    .map_err(PyValueError::new_err)
}

/// Which points lie inside a shape.
#[pyfunction]
fn contains<'py>(
    py: Python<'py>,
    kind: &str,
    params: Vec<f64>,
    points: PyReadonlyArray2<f64>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let s = shape(kind, &params)?;
    let m: Vec<bool> = points3(&points)?.into_iter().map(|p| s.contains(p)).collect();
    Ok(m.into_pyarray(py))
}

/// The bond kernel this processor runs (`portable`, `avx2` or `avx512`; `ICEPD_KERNEL` may ask for a
/// narrower one).
#[pyfunction]
fn kernel() -> &'static str {
    icepd_core::material::Kernel::detect().name()
}

#[pyfunction]
fn bulk_modulus(youngs: f64, poisson: f64) -> f64 {
    pmb::bulk_modulus(youngs, poisson)
}

#[pyfunction]
fn bond_constant(bulk: f64, horizon: f64) -> f64 {
    pmb::bond_constant(bulk, horizon)
}

#[pyfunction]
fn lattice_modulus_ratio(horizon_in_spacings: f64) -> f64 {
    pmb::lattice_modulus_ratio(horizon_in_spacings)
}

#[pyfunction]
fn lps_lattice_shear_ratio(horizon_in_spacings: f64, inverse_length: bool) -> f64 {
    lps::lattice_shear_ratio(horizon_in_spacings, inverse_length)
}

#[pyfunction]
fn critical_bond_energy(fracture_energy: f64, horizon_in_spacings: f64, spacing: f64) -> f64 {
    icepd_core::material::failure::critical_bond_energy(fracture_energy, horizon_in_spacings, spacing)
}

#[pyfunction]
fn lps_critical_stretch(fracture_energy: f64, bulk: f64, shear: f64, horizon: f64) -> f64 {
    lps::critical_stretch(fracture_energy, bulk, shear, horizon)
}

#[pyfunction]
fn critical_stretch(fracture_energy: f64, bulk: f64, horizon: f64) -> f64 {
    pmb::critical_stretch(fracture_energy, bulk, horizon)
}

/// A body's parameters from Python: (model, density, c, K, G, inverse_length, horizon, spacing, s0,
/// s0c, wc, surface_correction), model "pmb" or "lps".
type BodyTuple = (String, f64, f64, f64, f64, bool, f64, f64, f64, f64, f64, bool);

fn body_params(bodies: Vec<BodyTuple>) -> PyResult<Vec<BodyParams>> {
    bodies
        .into_iter()
        .map(|(model, density, c, bulk, shear, inverse_length, horizon, spacing, s0, s0c, wc, surface_correction)| {
            let model = match model.as_str() {
                "pmb" => Model::Pmb,
                "lps" => Model::Lps,
                m => return Err(PyValueError::new_err(format!("unknown model {m}"))),
            };
            Ok(BodyParams {
                density,
                bond: BondParams { model, c, bulk, shear, inverse_length, horizon, spacing, s0, s0c, wc },
                surface_correction,
            })
        })
        .collect()
}

fn pool(threads: usize) -> PyResult<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("thread pool: {e}")))
}

/// What `survey` returns: bonds per body, stable dt, model bytes, and per body the default contact
/// stiffness and the stable dt with that penalty spring.
type Survey = (Vec<u64>, f64, usize, Vec<f64>, Vec<f64>);

/// Bond counts per body, stable dt and model bytes, without building the families.
#[pyfunction]
fn survey(
    py: Python<'_>,
    points: PyReadonlyArray2<f64>,
    volumes: PyReadonlyArray1<f64>,
    body: PyReadonlyArray1<u16>,
    bodies: Vec<BodyTuple>,
    threads: usize,
) -> PyResult<Survey> {
    let pts = points3(&points)?;
    let vols = volumes.as_slice()?.to_vec();
    let ids = body.as_slice()?.to_vec();
    let bp = body_params(bodies)?;
    let pool = pool(threads)?;
    let s = py
        .detach(|| guarded(|| pool.install(|| survey_model(&pts, &vols, &ids, &bp))))
        .map_err(PyValueError::new_err)?;
    // per body: the default contact stiffness and the stable step a penalty spring k leaves
    let auto: Vec<f64> = bp
        .iter()
        .zip(&s.body_stiffness)
        .zip(&s.body_volume)
        .map(|((b, &st), &v)| icepd_core::integrate::auto_contact_stiffness(&b.bond, st, v))
        .collect();
    let unit_dt: Vec<f64> = bp
        .iter()
        .zip(&s.body_stiffness)
        .zip(&s.body_volume)
        .zip(&auto)
        .map(|(((b, &st), &v), &k)| icepd_core::integrate::stable_dt_with_contact(b.density, &b.bond, st, v, k))
        .collect();
    Ok((s.body_bonds, s.stable_dt, s.bytes, auto, unit_dt))
}

/// A model ready to advance in time; see `icepd_core::Simulation`.
#[pyclass]
struct Simulation {
    sim: CoreSim,
    pool: rayon::ThreadPool,
}

#[pymethods]
impl Simulation {
    #[new]
    fn new(
        py: Python<'_>,
        points: PyReadonlyArray2<f64>,
        volumes: PyReadonlyArray1<f64>,
        body: PyReadonlyArray1<u16>,
        bodies: Vec<BodyTuple>,
        threads: usize,
    ) -> PyResult<Self> {
        let pts = points3(&points)?;
        let vols = volumes.as_slice()?.to_vec();
        let ids = body.as_slice()?.to_vec();
        let bp = body_params(bodies)?;
        let pool = pool(threads)?;
        let sim = py
            .detach(|| guarded(|| pool.install(|| CoreSim::new(&pts, &vols, &ids, &bp))))
            .map_err(PyValueError::new_err)?
            .map_err(to_py)?;
        Ok(Simulation { sim, pool })
    }

    #[getter]
    fn particles(&self) -> usize {
        self.sim.len()
    }
    #[getter]
    fn bonds(&self) -> u64 {
        self.sim.fam.bonds
    }
    /// Directed bonds per body.
    fn body_bonds(&self) -> Vec<u64> {
        self.sim.body_bonds.clone()
    }
    #[getter]
    fn bytes(&self) -> usize {
        self.sim.bytes()
    }
    #[getter]
    fn stable_dt(&self) -> f64 {
        self.sim.stable_dt
    }
    #[getter]
    fn get_dt(&self) -> f64 {
        self.sim.dt
    }
    #[setter]
    fn set_dt(&mut self, dt: f64) {
        self.sim.dt = dt;
    }
    #[getter]
    fn step(&self) -> u64 {
        self.sim.step
    }
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }
    #[setter]
    fn set_speed_limit(&mut self, v: f64) {
        self.sim.speed_limit = v;
    }

    fn reference_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array3(py, &self.sim.x0)
    }
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p: Vec<[f64; 3]> = self.sim.cur.iter().map(|c| [c[0], c[1], c[2]]).collect();
        array3(py, &p)
    }
    fn displacements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let u: Vec<[f64; 3]> =
            self.sim.cur.iter().zip(&self.sim.x0).map(|(c, x)| [c[0] - x[0], c[1] - x[1], c[2] - x[2]]).collect();
        array3(py, &u)
    }
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array3(py, &self.sim.vel)
    }
    /// Force density (internal + loads) per particle, N/m³.
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array3(py, &self.sim.force)
    }
    fn volumes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.sim.vol.clone().into_pyarray(py)
    }
    fn body_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u16>> {
        self.sim.body.clone().into_pyarray(py)
    }
    /// Input index of each (sorted) particle.
    fn order<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        self.sim.order.clone().into_pyarray(py)
    }
    /// Bond two bodies across their shared surface (docs/physics.md §7); returns the calibration.
    #[allow(clippy::too_many_arguments)]
    fn add_interface<'py>(
        &mut self,
        py: Python<'py>,
        name: String,
        bodies: [u16; 2],
        normal: [f64; 3],
        tensile_kind: &str,
        tensile: f64,
        shear_kind: &str,
        shear: f64,
        shear_calibration: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let strength = |kind: &str, x: f64| match kind {
            "energy" => Ok(Strength::Energy(x)),
            "stretch" => Ok(Strength::Stretch(x)),
            _ => Err(PyValueError::new_err(format!("unknown interface strength {kind}"))),
        };
        let spec = InterfaceSpec {
            name,
            bodies,
            normal,
            tensile: strength(tensile_kind, tensile)?,
            shear: strength(shear_kind, shear)?,
            shear_calibration: match shear_calibration {
                "slip" => ShearCalibration::Slip,
                "all" => ShearCalibration::All,
                _ => return Err(PyValueError::new_err(format!("unknown shear calibration {shear_calibration}"))),
            },
        };
        let sim = &mut self.sim;
        let c = guarded(|| self.pool.install(|| sim.add_interface(&spec)))
            .map_err(PyValueError::new_err)?
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("tensile_bonds", c.tensile_bonds)?;
        d.set_item("shear_bonds", c.shear_bonds)?;
        d.set_item("area", c.area)?;
        d.set_item("offset", c.offset)?;
        d.set_item("tensile_critical_stretch", c.tensile_stretch)?;
        d.set_item("shear_critical_stretch", c.shear_stretch)?;
        d.set_item("tensile_energy_coefficient", c.tensile_energy_coefficient)?;
        d.set_item("shear_energy_coefficient", c.shear_energy_coefficient)?;
        d.set_item("slip_share", c.slip_share)?;
        Ok(d)
    }

    #[getter]
    fn interface_count(&self) -> usize {
        self.sim.interfaces.len()
    }

    /// Shares of interface `k`'s tensile and shear bonds that broke.
    fn interface_broken(&self, k: usize) -> PyResult<(f64, f64)> {
        let itf = self.sim.interfaces.get(k).ok_or_else(|| PyValueError::new_err("no such interface"))?;
        Ok(itf.broken_shares())
    }

    /// Each particle's short-range force density (N/m³) from the other bodies, last step (zeros with
    /// one body or short-range forces off).
    fn contact_force_density<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.sim.len();
        let f = match &self.sim.short_range {
            Some(sr) if sr.cross_force().len() == n => sr.cross_force().to_vec(),
            _ => vec![[0.0; 3]; n],
        };
        array3(py, &f)
    }

    /// Whether each particle holds bonds across interface `k`.
    fn interface_particles<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let itf = self.sim.interfaces.get(k).ok_or_else(|| PyValueError::new_err("no such interface"))?;
        let mut on = vec![false; self.sim.len()];
        for i in itf.particles() {
            on[i] = true;
        }
        Ok(on.into_pyarray(py))
    }

    /// Share of each particle's bonds across interface `k` that broke (0 where it has none).
    fn detachment<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let itf = self.sim.interfaces.get(k).ok_or_else(|| PyValueError::new_err("no such interface"))?;
        Ok(itf.detachment().into_pyarray(py))
    }

    fn damage<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let d = self.pool.install(|| observe::damage(&self.sim));
        d.into_pyarray(py)
    }
    fn energy_density<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let d = self.pool.install(|| observe::energy_density(&self.sim));
        d.into_pyarray(py)
    }

    fn set_velocity(&mut self, indices: Vec<u32>, v: [f64; 3]) -> PyResult<()> {
        for i in indices {
            *self.sim.vel.get_mut(i as usize).ok_or_else(|| PyValueError::new_err("index out of range"))? = v;
        }
        Ok(())
    }

    /// Set every particle's velocity from an (n, 3) array.
    fn set_velocities(&mut self, v: PyReadonlyArray2<f64>) -> PyResult<()> {
        let v = points3(&v)?;
        if v.len() != self.sim.len() {
            return Err(PyValueError::new_err("velocities must have one row per particle"));
        }
        self.sim.vel = v;
        Ok(())
    }

    /// Add a prescribed-velocity constraint; returns its index for `reactions()`.
    #[pyo3(signature = (indices, mask, velocity, time_kind, time_a=vec![0.0], time_b=vec![]))]
    fn add_constraint(
        &mut self,
        indices: Vec<u32>,
        mask: [bool; 3],
        velocity: [f64; 3],
        time_kind: &str,
        time_a: Vec<f64>,
        time_b: Vec<f64>,
    ) -> PyResult<usize> {
        let n = self.sim.len() as u32;
        if indices.iter().any(|&i| i >= n) {
            return Err(PyValueError::new_err("index out of range"));
        }
        let time = time_fn(time_kind, time_a, time_b)?;
        self.sim.constraints.push(Constraint { indices, mask, velocity, time, displacement: [0.0; 3] });
        Ok(self.sim.constraints.len() - 1)
    }

    #[pyo3(signature = (indices, force, region_volume, time_kind, time_a=vec![0.0], time_b=vec![]))]
    fn add_load(
        &mut self,
        indices: Vec<u32>,
        force: [f64; 3],
        region_volume: f64,
        time_kind: &str,
        time_a: Vec<f64>,
        time_b: Vec<f64>,
    ) -> PyResult<()> {
        let n = self.sim.len() as u32;
        if indices.iter().any(|&i| i >= n) {
            return Err(PyValueError::new_err("index out of range"));
        }
        let time = time_fn(time_kind, time_a, time_b)?;
        self.sim.loads.push(Load::new(indices, force, region_volume, time));
        Ok(())
    }

    /// Float body `body` on still water (buoyancy.rs): column height `thickness` (m).
    fn add_buoyancy(&mut self, body: usize, water_density: f64, gravity: f64, thickness: f64) -> PyResult<()> {
        let range = self.sim.body_ranges.get(body).cloned().ok_or_else(|| PyValueError::new_err("no such body"))?;
        let ice_density = self.sim.bodies[body].density;
        self.sim.buoyancy.push(Buoyancy { range, water_density, ice_density, gravity, thickness });
        Ok(())
    }

    /// Fragment label per particle (fragments.rs), in the engine's particle order.
    fn fragment_labels<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        fragments::labels(&self.sim.fam, self.sim.len()).into_pyarray(py)
    }

    /// Default penalty stiffness per particle (N/m) of each body.
    fn auto_contact_stiffness(&self) -> Vec<f64> {
        self.sim.auto_contact_stiffness()
    }

    /// Add a rigid structure; `kind` is plane (point, normal), box (min, max), cylinder (base, axis,
    /// radius, length), sphere (center, radius) or mesh (`vertices`, `triangles`). Returns its index.
    #[pyo3(signature = (name, kind, params, velocity, angular_velocity, pivot, friction, stiffness, time_kind,
                        time_a=vec![0.0], time_b=vec![], vertices=None, triangles=None))]
    #[allow(clippy::too_many_arguments)]
    fn add_structure(
        &mut self,
        py: Python<'_>,
        name: String,
        kind: &str,
        params: Vec<f64>,
        velocity: [f64; 3],
        angular_velocity: [f64; 3],
        pivot: [f64; 3],
        friction: f64,
        stiffness: Vec<f64>,
        time_kind: &str,
        time_a: Vec<f64>,
        time_b: Vec<f64>,
        vertices: Option<PyReadonlyArray2<f64>>,
        triangles: Option<PyReadonlyArray2<u32>>,
    ) -> PyResult<usize> {
        let motion = (velocity, angular_velocity, pivot, friction);
        let s = structure(name, kind, &params, motion, stiffness, (time_kind, time_a, time_b), vertices, triangles)?;
        let Simulation { sim, pool } = self;
        py.detach(|| guarded(|| pool.install(|| sim.add_structure(s)))).map_err(PyValueError::new_err)?.map_err(to_py)
    }

    /// Wall-clock seconds spent in contact and short-range forces so far.
    #[getter]
    fn contact_seconds(&self) -> f64 {
        self.sim.contact_seconds
    }

    /// Switch on short-range repulsion between unbonded particles, `c_S = factor · c`, contact
    /// distance `min(reference_factor |x_j − x_i|, 1.35 (r_i + r_j))`.
    #[pyo3(signature = (factor, reference_factor=0.9))]
    fn enable_short_range(&mut self, factor: f64, reference_factor: f64) {
        self.sim.enable_short_range(factor, reference_factor);
    }

    /// Force and moment of the particles on each structure at the current step.
    fn structure_resultants(&self) -> Vec<[f64; 6]> {
        self.sim.contact.resultant.clone()
    }

    /// Each structure's impulse (force and moment integrated over the steps) since the last call.
    fn take_impulses(&mut self) -> Vec<[f64; 6]> {
        self.sim.contact.take_impulses()
    }

    /// Contact bookkeeping: (structure candidates, structure list rebuilds, short-range pairs, their
    /// rebuilds, seconds spent rebuilding them).
    fn contact_stats(&self) -> (usize, u64, usize, u64, f64) {
        let sr = self.sim.short_range.as_ref();
        let c = &self.sim.contact;
        (
            c.candidates(),
            c.rebuilds,
            sr.map_or(0, |s| s.pairs()),
            sr.map_or(0, |s| s.rebuilds),
            sr.map_or(0.0, |s| s.rebuild_seconds),
        )
    }

    /// Advance `steps` steps without holding the GIL.
    fn advance(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let Simulation { sim, pool } = self;
        // a panic is a failed run like an instability, at the step the engine had reached
        let r = py.detach(|| guarded(|| pool.install(|| sim.advance(steps))));
        r.map_err(|m| {
            let (step, time) = (sim.step, sim.time());
            InstabilityError::new_err((
                format!("at step {step} (t = {time:.6e} s): {m}"),
                step,
                time,
                0usize,
                vec![0.0; 3],
                0.0,
            ))
        })?
        .map_err(to_py)
    }

    /// The dynamic state (everything that is not rebuilt from the case) for a checkpoint.
    fn get_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.sim;
        let d = PyDict::new(py);
        let cur: Vec<f64> = s.cur.iter().flat_map(|c| c.0).collect();
        d.set_item("cur", cur.into_pyarray(py).reshape([s.len(), 4])?)?;
        d.set_item("vel", array3(py, &s.vel)?)?;
        d.set_item("force", array3(py, &s.force)?)?;
        d.set_item("alive", s.fam.alive.clone().into_pyarray(py))?;
        let ia: Vec<u8> = s.interfaces.iter().flat_map(|i| i.alive.iter().copied()).collect();
        d.set_item("interface_alive", ia.into_pyarray(py))?;
        let disp: Vec<[f64; 3]> = s.constraints.iter().map(|c| c.displacement).collect();
        d.set_item("constraint_displacement", array3(py, &disp)?)?;
        let imp: Vec<f64> = s.contact.impulse.iter().flatten().copied().collect();
        d.set_item("impulse", imp.into_pyarray(py))?;
        d.set_item("step", s.step)?;
        d.set_item("dt", s.dt)?;
        d.set_item("initialised", s.initialised)?;
        Ok(d)
    }

    /// Restore a state from `get_state` on a model built from the same case.
    fn set_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            state.get_item(k)?.ok_or_else(|| PyValueError::new_err(format!("checkpoint lacks {k}")))
        };
        let n = self.sim.len();
        let cur: PyReadonlyArray2<f64> = get("cur")?.extract()?;
        let cur = cur.as_array();
        let vel: PyReadonlyArray2<f64> = get("vel")?.extract()?;
        let force: PyReadonlyArray2<f64> = get("force")?.extract()?;
        let alive: PyReadonlyArray1<u8> = get("alive")?.extract()?;
        let disp: PyReadonlyArray2<f64> = get("constraint_displacement")?.extract()?;
        let (vel, force, disp) = (points3(&vel)?, points3(&force)?, points3(&disp)?);
        let alive = alive.as_slice()?;
        if cur.nrows() != n || cur.ncols() != 4 || vel.len() != n || force.len() != n {
            return Err(PyValueError::new_err("checkpoint has another number of particles"));
        }
        if alive.len() != self.sim.fam.alive.len() || disp.len() != self.sim.constraints.len() {
            return Err(PyValueError::new_err("checkpoint has another set of bonds or boundaries"));
        }
        for (c, r) in self.sim.cur.iter_mut().zip(cur.rows()) {
            c.0 = [r[0], r[1], r[2], r[3]];
        }
        self.sim.vel = vel;
        self.sim.force = force;
        self.sim.fam.alive.copy_from_slice(alive);
        // checkpoints written before interfaces existed have no interface bonds to restore
        let ia: Option<PyReadonlyArray1<u8>> = state.get_item("interface_alive")?.map(|x| x.extract()).transpose()?;
        let ia = match &ia {
            Some(a) => a.as_slice()?,
            None => &[],
        };
        if ia.len() != self.sim.interfaces.iter().map(|i| i.alive.len()).sum::<usize>() {
            return Err(PyValueError::new_err("checkpoint has another set of interface bonds"));
        }
        let mut at = 0;
        for itf in &mut self.sim.interfaces {
            let n = itf.alive.len();
            itf.alive.copy_from_slice(&ia[at..at + n]);
            at += n;
        }
        for (c, d) in self.sim.constraints.iter_mut().zip(disp) {
            c.displacement = d;
        }
        // checkpoints written before impulses were kept restore none (the first mean after resume is short)
        let imp: Option<PyReadonlyArray1<f64>> = state.get_item("impulse")?.map(|x| x.extract()).transpose()?;
        if let Some(imp) = &imp {
            let imp = imp.as_slice()?;
            if imp.len() != 6 * self.sim.contact.impulse.len() {
                return Err(PyValueError::new_err("checkpoint has another set of structures"));
            }
            for (j, c) in self.sim.contact.impulse.iter_mut().zip(imp.chunks(6)) {
                j.copy_from_slice(c);
            }
        }
        self.sim.step = get("step")?.extract()?;
        self.sim.dt = get("dt")?.extract()?;
        self.sim.initialised = get("initialised")?.extract()?;
        self.sim.invalidate_contact();
        Ok(())
    }

    /// History quantities at the current step.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = &self.sim;
        let (ke, se, bf, dm) = py.detach(|| {
            self.pool.install(|| {
                let d = observe::damage(sim);
                let dm = if d.is_empty() { 0.0 } else { observe::fixed_sum(d.len(), |i| d[i]) / d.len() as f64 };
                (observe::kinetic_energy(sim), observe::strain_energy(sim), observe::broken_bond_fraction(sim), dm)
            })
        });
        let out = PyDict::new(py);
        out.set_item("kinetic_energy", ke)?;
        out.set_item("strain_energy", se)?;
        out.set_item("broken_bond_fraction", bf)?;
        out.set_item("damage_mean", dm)?;
        let reactions: Vec<[f64; 3]> = sim.constraints.iter().map(|c| c.reaction(&sim.force, &sim.vol)).collect();
        out.set_item("reactions", reactions)?;
        out.set_item("structures", sim.contact.resultant.clone())?;
        let strip: Vec<f64> = sim.interfaces.iter().map(|i| i.stripping_rate()).collect();
        out.set_item("interfaces", strip)?;
        let contact: Vec<[f64; 3]> = match &sim.short_range {
            Some(sr) if sim.bodies.len() > 1 => sr.body_forces(&sim.vol, &sim.body_ranges),
            _ => Vec::new(),
        };
        out.set_item("body_contact", contact)?;
        Ok(out)
    }

    fn momentum(&self) -> [f64; 3] {
        self.pool.install(|| observe::momentum(&self.sim))
    }
}

/// Panic on a worker thread inside the engine's guard, for the test that panics become one-line
/// errors (tests/test_robust_run.py); not for use.
#[pyfunction]
fn _panic_for_test(threads: usize) -> PyResult<()> {
    let pool = pool(threads)?;
    guarded(|| pool.install(|| rayon::join(|| (), || panic!("deliberate test panic"))))
        .map_err(PyValueError::new_err)?;
    Ok(())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    panics::install_hook();
    m.add_function(wrap_pyfunction!(lattice_points, m)?)?;
    m.add_function(wrap_pyfunction!(time_function, m)?)?;
    m.add_function(wrap_pyfunction!(contains, m)?)?;
    m.add_function(wrap_pyfunction!(structure_refusal, m)?)?;
    m.add_function(wrap_pyfunction!(closest_across_bodies, m)?)?;
    m.add_function(wrap_pyfunction!(bulk_modulus, m)?)?;
    m.add_function(wrap_pyfunction!(kernel, m)?)?;
    m.add_function(wrap_pyfunction!(bond_constant, m)?)?;
    m.add_function(wrap_pyfunction!(critical_stretch, m)?)?;
    m.add_function(wrap_pyfunction!(lattice_modulus_ratio, m)?)?;
    m.add_function(wrap_pyfunction!(lps_critical_stretch, m)?)?;
    m.add_function(wrap_pyfunction!(critical_bond_energy, m)?)?;
    m.add_function(wrap_pyfunction!(lps_lattice_shear_ratio, m)?)?;
    m.add_function(wrap_pyfunction!(survey, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_class::<Simulation>()?;
    m.add("InstabilityError", m.py().get_type::<InstabilityError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
