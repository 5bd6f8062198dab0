//! The dynamic state of a run: everything that is not rebuilt from the case. A checkpoint is this
//! (docs/case-format.md "Checkpoints"); `Simulation::state` takes it, `Simulation::restore` puts it
//! back into a model built from the same case.

use crate::discretization::record::Rec;
use crate::error::Error;
use crate::solver::simulation::Simulation;

#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Position and kernel weight per particle, in the engine's (sorted) order.
    pub cur: Vec<Rec>,
    pub vel: Vec<[f64; 3]>,
    /// Force density of the current step (the second half kick of the next step needs it).
    pub force: Vec<[f64; 3]>,
    /// Alive bits of the body bonds, one byte per bond group.
    pub alive: Vec<u8>,
    /// Alive flags of the interface bonds, interfaces in order (empty in checkpoints older than
    /// interfaces).
    pub interface_alive: Vec<u8>,
    /// Each constraint's accumulated prescribed displacement.
    pub constraint_displacement: Vec<[f64; 3]>,
    /// Each constraint's spring force at the last force evaluation (its reaction; zeros for the
    /// others and in checkpoints older than springs).
    pub spring_force: Vec<[f64; 3]>,
    /// Each structure's impulse since the last history row; `None` in checkpoints older than
    /// impulses (the first mean after a resume is then short).
    pub impulse: Option<Vec<[f64; 6]>>,
    /// When each particle was first compressed, under a compressive rate law (material/crushing.rs;
    /// infinite: not yet); empty without one, and in checkpoints older than it.
    pub loading: Vec<f64>,
    /// Dynamic relaxation: the converged load steps' external loads, summed, and their count (the
    /// reference of its residual, relaxation.rs); empty for explicit runs and in older checkpoints.
    pub relaxed_load: Vec<f64>,
    pub step: u64,
    pub dt: f64,
    /// Whether the forces of the current step were computed.
    pub initialised: bool,
}

impl Simulation {
    /// The interface bonds' alive flags, interfaces in order.
    pub(crate) fn interface_alive(&self) -> Vec<u8> {
        self.interfaces.iter().flat_map(|i| i.alive.iter().copied()).collect()
    }

    pub fn state(&self) -> State {
        State {
            cur: self.cur.clone(),
            vel: self.vel.clone(),
            force: self.force.clone(),
            alive: self.fam.alive.clone(),
            interface_alive: self.interface_alive(),
            constraint_displacement: self.constraints.iter().map(|c| c.displacement).collect(),
            spring_force: self.constraints.iter().map(|c| c.spring_force).collect(),
            impulse: Some(self.contact.impulse.clone()),
            loading: self.loading.clone(),
            relaxed_load: if self.load_sum[1] > 0.0 { self.load_sum.to_vec() } else { Vec::new() },
            step: self.step,
            dt: self.dt,
            initialised: self.initialised,
        }
    }

    /// Put back a state taken from a model built from the same case; refused (the model unchanged)
    /// if its sizes differ.
    pub fn restore(&mut self, s: State) -> Result<(), Error> {
        let bad = |what: &str| Err(Error::invalid("", format!("checkpoint has another {what}")));
        let n = self.len();
        if s.cur.len() != n || s.vel.len() != n || s.force.len() != n {
            return bad("number of particles");
        }
        if s.alive.len() != self.fam.alive.len() || s.constraint_displacement.len() != self.constraints.len() {
            return bad("set of bonds or boundaries");
        }
        if s.interface_alive.len() != self.interfaces.iter().map(|i| i.alive.len()).sum::<usize>() {
            return bad("set of interface bonds");
        }
        if s.impulse.as_ref().is_some_and(|j| j.len() != self.contact.impulse.len()) {
            return bad("set of structures");
        }
        if !s.spring_force.is_empty() && s.spring_force.len() != self.constraints.len() {
            return bad("set of boundaries");
        }
        if !s.loading.is_empty() && s.loading.len() != n {
            return bad("number of particles");
        }
        if !s.relaxed_load.is_empty() && s.relaxed_load.len() != 2 {
            return bad("relaxation record");
        }
        // the kernel weights V sqrt(λ) are the build's (thin and surface corrections): a checkpoint
        // of another version's weights would mix the two
        if s.cur.iter().zip(&self.cur).any(|(a, b)| a[3].to_bits() != b[3].to_bits()) {
            return bad("set of particle weights (surface or thin correction of another version)");
        }
        self.cur = s.cur;
        self.vel = s.vel;
        self.force = s.force;
        self.fam.alive = s.alive;
        let mut at = 0;
        for itf in &mut self.interfaces {
            let k = itf.alive.len();
            itf.alive.copy_from_slice(&s.interface_alive[at..at + k]);
            at += k;
        }
        for (c, d) in self.constraints.iter_mut().zip(s.constraint_displacement) {
            c.displacement = d;
        }
        for (c, f) in self.constraints.iter_mut().zip(s.spring_force) {
            c.spring_force = f;
        }
        if let Some(j) = s.impulse {
            self.contact.impulse = j;
        }
        self.loading = s.loading;
        self.load_sum = match s.relaxed_load[..] {
            [sum, count] => [sum, count],
            _ => [0.0; 2],
        };
        self.step = s.step;
        self.dt = s.dt;
        self.initialised = s.initialised;
        self.set_inertia(); // derived from the positions, as at the last force evaluation
        self.invalidate_contact();
        Ok(())
    }
}
