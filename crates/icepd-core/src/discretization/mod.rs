//! Particles and their families: the neighbour lists, the particle record and the surface correction.

pub mod neighbors;
pub mod record;
pub mod surface;
