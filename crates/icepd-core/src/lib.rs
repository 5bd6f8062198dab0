//! icepd-core: the peridynamics engine of icepd. No Python here; see `crates/icepd-py` for the
//! binding. Formulas cite `docs/physics.md` (the project's physics reference).

// Input checks are written `!(x > 0.0)` on purpose: they reject NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Per-axis loops `for k in 0..3` index several 3-vectors at once; iterators would hide that.
#![allow(clippy::needless_range_loop)]

pub mod contact;
pub mod discretization;
pub mod error;
pub mod forces;
pub mod geometry;
pub mod material;
pub mod model;
pub mod observe;
pub mod solver;
pub mod spec;

pub use error::Error;
pub use solver::simulation::{BodyParams, Simulation};
