//! Read access to a simulation's state: the engine owns it (checkpoints go through
//! `Simulation::state`/`restore`, state.rs); a caller sets only the step, the runaway speed and the
//! velocities (setup.rs), and builds through `model::build`.

use crate::contact::short_range::ShortRange;
use crate::contact::structures::StructureContact;
use crate::discretization::neighbors::Families;
use crate::discretization::record::Rec;
use crate::forces::boundary::Constraint;
use crate::forces::interface::Interface;
use crate::forces::water::Water;
use crate::geometry::vec3::V3;
use crate::solver::relaxation::Relaxed;
use crate::solver::simulation::{BodyParams, Simulation};

impl Simulation {
    /// Current position and kernel weight per particle, in the engine's (Morton) order.
    pub fn cur(&self) -> &[Rec] {
        &self.cur
    }
    /// Reference positions, m.
    pub fn x0(&self) -> &[V3] {
        &self.x0
    }
    /// Velocities, m/s.
    pub fn vel(&self) -> &[V3] {
        &self.vel
    }
    /// Force density (internal + loads) of the current step, N/m³.
    pub fn force(&self) -> &[V3] {
        &self.force
    }
    /// Particle volumes, m³.
    pub fn vol(&self) -> &[f64] {
        &self.vol
    }
    /// `sqrt(λ_i)`, each particle's surface-correction factor (1 without correction).
    pub fn root_lambda(&self) -> &[f64] {
        &self.root_lambda
    }
    /// Each particle's body.
    pub fn body(&self) -> &[u16] {
        &self.body
    }
    pub fn bodies(&self) -> &[BodyParams] {
        &self.bodies
    }
    /// Each body's particles, contiguous in the engine's order.
    pub fn body_ranges(&self) -> &[std::ops::Range<usize>] {
        &self.body_ranges
    }
    /// Directed bonds per body at the start.
    pub fn body_bonds(&self) -> &[u64] {
        &self.body_bonds
    }
    /// The families and their alive bits.
    pub fn fam(&self) -> &Families {
        &self.fam
    }
    /// `order()[k]` is the input index of engine particle k.
    pub fn order(&self) -> &[u32] {
        &self.order
    }
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }
    pub fn water(&self) -> Option<&Water> {
        self.water.as_ref()
    }
    /// LPS weighted volumes (0 for PMB particles; empty without LPS bodies).
    pub fn lps_m(&self) -> &[f64] {
        &self.lps_m
    }
    /// Rigid structures and their contact with the particles.
    pub fn contact(&self) -> &StructureContact {
        &self.contact
    }
    pub fn short_range(&self) -> Option<&ShortRange> {
        self.short_range.as_ref()
    }
    pub fn interfaces(&self) -> &[Interface] {
        &self.interfaces
    }
    /// The last dynamic-relaxation load step.
    pub fn relaxed(&self) -> &Relaxed {
        &self.relaxed
    }
    /// The time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Steps taken.
    pub fn step(&self) -> u64 {
        self.step
    }
    /// The stable step estimate (docs/physics.md §3), s.
    pub fn stable_dt(&self) -> f64 {
        self.stable_dt
    }
    /// Wall-clock seconds spent in contact and short-range forces so far.
    pub fn contact_seconds(&self) -> f64 {
        self.contact_seconds
    }

    /// Step by `dt` seconds from now on.
    pub fn set_dt(&mut self, dt: f64) {
        self.dt = dt;
    }
    /// A speed above `v` (m/s) counts as a runaway (an instability).
    pub fn set_speed_limit(&mut self, v: f64) {
        self.speed_limit = v;
    }
    /// Each structure's impulse (force and moment integrated over the steps) since the last call.
    pub fn take_impulses(&mut self) -> Vec<[f64; 6]> {
        self.contact.take_impulses()
    }
}
