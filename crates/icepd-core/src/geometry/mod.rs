//! Shapes, the lattice, 3-vectors, structure surfaces (parry shells) and the Morton order.

pub mod lattice;
pub mod morton;
pub mod shape;
pub mod shells;
pub mod vec3;
