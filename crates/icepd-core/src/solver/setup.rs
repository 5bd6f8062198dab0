//! What a case adds to a built model: initial velocities, boundaries, loads and buoyancy, each
//! from its spec (spec/motion.rs), checked, and refused naming the spec's key.

use crate::error::Error;
use crate::forces::boundary::Constraint;
use crate::forces::buoyancy::Buoyancy;
use crate::forces::load::Load;
use crate::solver::simulation::Simulation;
use crate::spec::{BoundarySpec, ContactSpec, LoadSpec};

impl Simulation {
    fn check_indices(&self, key: &str, indices: &[u32]) -> Result<(), Error> {
        match indices.iter().find(|&&i| i as usize >= self.len()) {
            Some(i) => Err(Error::invalid(key, format!("particle index {i} out of range"))),
            None => Ok(()),
        }
    }

    /// Give particles `indices` the velocity `v` (m/s).
    pub fn set_velocity(&mut self, indices: &[u32], v: [f64; 3]) -> Result<(), Error> {
        self.check_indices("bodies", indices)?;
        for &i in indices {
            self.vel[i as usize] = v;
        }
        Ok(())
    }

    /// Set every particle's velocity (m/s), one per particle in the engine's order.
    pub fn set_velocities(&mut self, v: Vec<[f64; 3]>) -> Result<(), Error> {
        if v.len() != self.len() {
            return Err(Error::invalid("", "velocities must have one row per particle"));
        }
        self.vel = v;
        Ok(())
    }

    /// Prescribe the masked velocity of particles `indices`; returns the constraint's index (its
    /// reaction in `Observation::reactions`).
    pub fn add_constraint(&mut self, indices: Vec<u32>, b: &BoundarySpec) -> Result<usize, Error> {
        self.check_indices(&b.key, &indices)?;
        let c =
            Constraint { indices, mask: b.mask, velocity: b.velocity, time: b.time.clone(), displacement: [0.0; 3] };
        self.constraints.push(c);
        Ok(self.constraints.len() - 1)
    }

    /// Load particles `indices`, of total volume `region_volume` (m³).
    pub fn add_load(&mut self, indices: Vec<u32>, region_volume: f64, l: &LoadSpec) -> Result<(), Error> {
        self.check_indices(&l.key, &indices)?;
        self.loads.push(Load::new(indices, l.force, region_volume, l.time.clone()));
        Ok(())
    }

    /// Float body `body` on still water (buoyancy.rs): water density (kg/m³), gravity (m/s²) and
    /// the column height `thickness` (m).
    pub fn add_buoyancy(&mut self, body: usize, water_density: f64, gravity: f64, thickness: f64) -> Result<(), Error> {
        let range = self.body_ranges.get(body).cloned().ok_or_else(|| Error::invalid("bodies", "no such body"))?;
        let ice_density = self.bodies[body].density;
        self.buoyancy.push(Buoyancy { range, water_density, ice_density, gravity, thickness });
        Ok(())
    }

    /// Switch on the short-range forces a `[contact]` section asks for (none if it switches them off).
    pub fn enable_contact(&mut self, c: &ContactSpec) {
        if c.short_range {
            self.enable_short_range(c.short_range_factor, c.reference_factor);
        }
    }
}
