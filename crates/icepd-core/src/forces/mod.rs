//! Prescribed motion and external forces: boundaries and far-field springs, loads, gravity, water,
//! buoyancy, time functions, and the bonds across interfaces.

pub mod boundary;
pub mod buoyancy;
pub mod damping;
pub mod face_clamp;
pub mod gravity;
pub mod interface;
pub mod load;
pub mod time_fn;
pub mod water;
