//! Errors as values; the binding turns them into Python exceptions once.
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// The model cannot be built as asked: `key` names the case key at fault (empty where no one
    /// key is), `reason` says why.
    Invalid { key: String, reason: String },
    /// The integration blew up: a non-finite or runaway velocity.
    Unstable { step: u64, time: f64, particle: usize, position: [f64; 3], speed: f64 },
    /// A particle sank deeper into a structure than contact allows (it could pass through).
    Penetration {
        step: u64,
        time: f64,
        particle: usize,
        position: [f64; 3],
        structure: String,
        depth: f64,
        radius: f64,
    },
    /// A dynamic-relaxation load step found no equilibrium (solver/relaxation.rs); the model was
    /// put back at the step before.
    NotConverged { step: u64, time: f64, residual: f64, tolerance: f64, iterations: u64, reason: String },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Invalid { reason, .. } => write!(f, "{reason}"),
            Error::Unstable { step, time, particle, position, speed } => write!(
                f,
                "unstable at step {step} (t = {time:.6e} s): particle {particle} at ({:.4e}, {:.4e}, {:.4e}) m has speed {speed:.3e} m/s",
                position[0], position[1], position[2]
            ),
            Error::Penetration { step, time, particle, position, structure, depth, radius } => write!(
                f,
                "contact failed at step {step} (t = {time:.6e} s): particle {particle} (reference position ({:.4e}, {:.4e}, {:.4e}) m) is {depth:.3e} m inside structure {structure:?}, more than half its contact radius {radius:.3e} m; raise the structure's contact_stiffness or lower the time step",
                position[0], position[1], position[2]
            ),
            Error::NotConverged { step, time, residual, tolerance, iterations, reason } => write!(
                f,
                "load step {step} (t = {time:.6e} s) did not converge: {reason}; residual (out-of-balance force over the load) {residual:.3e} after {iterations} iterations, tolerance {tolerance:.1e}; the run keeps load step {}; try smaller load steps (solver.load_steps) or more iterations",
                step - 1
            ),
        }
    }
}

impl std::error::Error for Error {}

impl Error {
    /// A refusal naming case key `key` ("" for none).
    pub fn invalid(key: impl Into<String>, reason: impl Into<String>) -> Error {
        Error::Invalid { key: key.into(), reason: reason.into() }
    }
}
