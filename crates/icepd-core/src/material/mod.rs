//! Material models: one file per formulation.
pub mod pmb;
