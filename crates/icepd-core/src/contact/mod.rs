//! Rigid structures and contact: the structures and their motion, particle-structure contact (`structures.rs`), short-range forces between particles, and their candidate lists.

pub mod cell_pairs;
pub mod cell_skin;
pub mod short_range;
pub mod skin;
pub mod structure;
pub mod structures;
