//! Material models: one file per formulation.
pub mod pmb;
#[cfg(target_arch = "x86_64")]
pub mod pmb_simd;
