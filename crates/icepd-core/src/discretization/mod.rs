//! Particles and their families: the neighbour lists, the particle record, the surface correction
//! and the bending correction of thin bodies.

pub mod neighbors;
pub mod record;
pub mod surface;
pub mod thin;
