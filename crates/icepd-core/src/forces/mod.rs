//! Prescribed motion and external forces: boundaries, loads, buoyancy, time functions, and the bonds across interfaces.

pub mod boundary;
pub mod buoyancy;
pub mod interface;
pub mod load;
pub mod time_fn;
