//! icepd-core: the peridynamics engine of icepd. No Python here; see `crates/icepd-py` for the
//! binding. Formulas cite `docs/physics.md` (the project's physics reference).

// Input checks are written `!(x > 0.0)` on purpose: they reject NaN as well.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Per-axis loops `for k in 0..3` index several 3-vectors at once; iterators would hide that.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod buoyancy;
pub mod cell_pairs;
pub mod cell_skin;
pub mod contact;
pub mod error;
pub mod fragments;
pub mod integrate;
pub mod interface;
pub mod lattice;
pub mod load;
pub mod material;
pub mod morton;
pub mod neighbors;
pub mod observe;
pub mod record;
pub mod shape;
pub mod shells;
pub mod short_range;
pub mod simulation;
pub mod skin;
pub mod structure;
pub mod surface;
pub mod time_fn;

pub use error::Error;
pub use simulation::{BodyParams, Simulation};
