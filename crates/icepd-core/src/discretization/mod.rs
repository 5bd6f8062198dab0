//! Particles and their families: the neighbour lists, the particle record, the family deformation
//! gradient, the surface correction and the bending correction of thin bodies.

pub mod gradient;
pub mod neighbors;
pub mod record;
pub mod surface;
pub mod thin;
