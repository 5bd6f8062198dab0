//! AVX2 + FMA row kernels: four bonds per vector (`lanes.rs` the shared gathers and masks).

pub mod lanes;
pub mod lps;
pub mod pmb;
