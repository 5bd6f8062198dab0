//! The model and its time integration: `Simulation` (build, step loop), the stable step and the Verlet kicks, the dynamic state.

mod access;
pub mod integrate;
pub mod relaxation;
pub mod setup;
pub mod simulation;
pub mod state;
