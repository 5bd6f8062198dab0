//! Python objects into engine specs and engine values back into Python: the binding's one place of
//! conversion. Specs arrive as the case parser's records turned into dicts (`icepd/case/spec.py`) and are
//! read by field name (serde through pythonize), so a new spec field needs no code here.

use icepd_core::discretization::record::Rec;
use icepd_core::solver::state::State;
use icepd_core::Error;
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict};
use serde::de::DeserializeOwned;

create_exception!(_core, InstabilityError, PyRuntimeError);
create_exception!(_core, Refused, PyValueError);

/// A spec from its dict; a refusal naming `what` if a field is missing or malformed.
pub fn spec<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    pythonize::depythonize(obj).map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// An engine value as Python dicts, lists and numbers.
pub fn to_python<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, v).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// An engine error as a Python exception: a refusal is `Refused` (a ValueError) whose `key` names
/// the case key at fault; an instability or a failed contact is `InstabilityError`.
pub fn error(e: Error) -> PyErr {
    match e {
        Error::Invalid { key, reason } => Python::attach(|py| {
            let err = Refused::new_err(reason);
            match err.value(py).setattr("key", key) {
                Ok(()) => err,
                Err(e) => e,
            }
        }),
        Error::Unstable { step, time, particle, position, speed } => {
            let msg = e.to_string();
            InstabilityError::new_err((msg, step, time, particle, position.to_vec(), speed))
        }
        Error::Penetration { step, time, particle, position, .. } => {
            let msg = e.to_string();
            InstabilityError::new_err((msg, step, time, particle, position.to_vec(), 0.0))
        }
        Error::NotConverged { step, time, .. } => {
            let msg = e.to_string();
            InstabilityError::new_err((msg, step - 1, time, 0usize, vec![0.0; 3], 0.0))
        }
    }
}

pub fn points3(a: &PyReadonlyArray2<f64>) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(PyValueError::new_err("points must have 3 columns"));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

pub fn array3<'py>(py: Python<'py>, v: &[[f64; 3]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    flat.into_pyarray(py).reshape([v.len(), 3])
}

/// Rows of `N` numbers as an (n, N) array.
pub fn array_rows<'py, const N: usize>(py: Python<'py>, v: &[[f64; N]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    flat.into_pyarray(py).reshape([v.len(), N])
}

/// A state as the checkpoint's arrays (the key names of every checkpoint icepd wrote).
pub fn state_dict<'py>(py: Python<'py>, s: &State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let cur: Vec<f64> = s.cur.iter().flat_map(|c| c.0).collect();
    d.set_item("cur", cur.into_pyarray(py).reshape([s.cur.len(), 4])?)?;
    d.set_item("vel", array3(py, &s.vel)?)?;
    d.set_item("force", array3(py, &s.force)?)?;
    d.set_item("alive", s.alive.clone().into_pyarray(py))?;
    d.set_item("interface_alive", s.interface_alive.clone().into_pyarray(py))?;
    d.set_item("constraint_displacement", array3(py, &s.constraint_displacement)?)?;
    d.set_item("spring_force", array3(py, &s.spring_force)?)?;
    let imp: Vec<f64> = s.impulse.iter().flatten().flatten().copied().collect();
    d.set_item("impulse", imp.into_pyarray(py))?;
    if !s.loading.is_empty() {
        d.set_item("loading", s.loading.clone().into_pyarray(py))?;
    }
    if !s.relaxed_load.is_empty() {
        d.set_item("relaxed_load", s.relaxed_load.clone().into_pyarray(py))?;
    }
    d.set_item("step", s.step)?;
    d.set_item("dt", s.dt)?;
    d.set_item("initialised", s.initialised)?;
    Ok(d)
}

/// A state from a checkpoint's arrays; `interface_alive`, `impulse`, `spring_force`, `loading` and
/// `relaxed_load` may be missing (checkpoints older than interfaces, impulses, springs, rate laws and
/// relaxation; `loading` is written only with a rate law, `relaxed_load` only by a relaxation).
pub fn state_from(d: &Bound<'_, PyDict>) -> PyResult<State> {
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?.ok_or_else(|| PyValueError::new_err(format!("checkpoint lacks {k}")))
    };
    let cur: PyReadonlyArray2<f64> = get("cur")?.extract()?;
    let cur = cur.as_array();
    if cur.ncols() != 4 {
        return Err(PyValueError::new_err("checkpoint has another number of particles"));
    }
    let arr3 = |k: &str| -> PyResult<Vec<[f64; 3]>> { points3(&get(k)?.extract()?) };
    let alive: PyReadonlyArray1<u8> = get("alive")?.extract()?;
    let ia: Option<PyReadonlyArray1<u8>> = d.get_item("interface_alive")?.map(|x| x.extract()).transpose()?;
    let imp: Option<PyReadonlyArray1<f64>> = d.get_item("impulse")?.map(|x| x.extract()).transpose()?;
    let impulse = match &imp {
        Some(a) if a.len()? % 6 != 0 => return Err(PyValueError::new_err("checkpoint has another set of structures")),
        Some(a) => Some(a.as_slice()?.chunks(6).map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]]).collect()),
        None => None,
    };
    Ok(State {
        cur: cur.rows().into_iter().map(|r| Rec([r[0], r[1], r[2], r[3]])).collect(),
        vel: arr3("vel")?,
        force: arr3("force")?,
        alive: alive.as_slice()?.to_vec(),
        interface_alive: match &ia {
            Some(a) => a.as_slice()?.to_vec(),
            None => Vec::new(),
        },
        constraint_displacement: arr3("constraint_displacement")?,
        spring_force: match d.get_item("spring_force")? {
            Some(x) => points3(&x.extract()?)?,
            None => Vec::new(),
        },
        impulse,
        loading: match d.get_item("loading")? {
            Some(x) => {
                let a: PyReadonlyArray1<f64> = x.extract()?;
                a.as_slice()?.to_vec()
            }
            None => Vec::new(),
        },
        relaxed_load: match d.get_item("relaxed_load")? {
            Some(x) => {
                let a: PyReadonlyArray1<f64> = x.extract()?;
                a.as_slice()?.to_vec()
            }
            None => Vec::new(),
        },
        step: get("step")?.extract()?,
        dt: get("dt")?.extract()?,
        initialised: get("initialised")?.extract()?,
    })
}
