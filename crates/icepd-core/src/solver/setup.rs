//! What a case adds to a built model: initial velocities, boundaries, loads and buoyancy, each
//! from its spec (spec/motion.rs), checked, and refused naming the spec's key.

use crate::contact::short_range::Granular;
use crate::error::Error;
use crate::forces::boundary::Constraint;
use crate::forces::buoyancy::Buoyancy;
use crate::forces::face_clamp::FaceBonds;
use crate::forces::load::Load;
use crate::forces::water::Water;
use crate::material::Model;
use crate::solver::simulation::Simulation;
use crate::spec::{BoundarySpec, ContactSpec, LoadSpec, SolverKind, SolverSpec, WaterSpec};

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
        if b.spring.is_some() && b.mask.iter().any(|&m| m) {
            return Err(Error::invalid(&b.key, "a spring boundary prescribes no component"));
        }
        if let Some(s) = &b.spring {
            // the spring adds to the particle's bond stiffness (docs/physics.md §3); the dashpot
            // keeps c dt/ρ ≤ 1
            let k = s.stiffness.iter().cloned().fold(0.0, f64::max);
            let c = s.damping.iter().cloned().fold(0.0, f64::max);
            let mut bodies: Vec<usize> = indices.iter().map(|&i| self.body[i as usize] as usize).collect();
            bodies.sort_unstable();
            bodies.dedup();
            for body in bodies {
                let rho = self.bodies[body].density;
                let dt = self.spring_stable_dt(body, k);
                self.stable_dt = self.stable_dt.min(dt).min(if c > 0.0 { rho / c } else { f64::INFINITY });
            }
        }
        if b.at_face {
            self.hold_at_face(&b.key, &indices, b)?;
        }
        // the face bonds depend on every boundary's particles (`settle_faces`)
        self.faces_stale |= !self.face_held.is_empty();
        self.free.clear(); // the free components change (relaxation.rs `free_components`)
        let c = Constraint {
            indices,
            mask: b.mask,
            velocity: b.velocity,
            time: b.time.clone(),
            displacement: [0.0; 3],
            spring: b.spring,
            spring_force: [0.0; 3],
        };
        self.constraints.push(c);
        Ok(self.constraints.len() - 1)
    }

    /// Mark particles `indices` as held at their cells' face (face_clamp.rs); `settle_faces` finds
    /// the bonds once every boundary is in.
    fn hold_at_face(&mut self, key: &str, indices: &[u32], b: &BoundarySpec) -> Result<(), Error> {
        if b.spring.is_some() || b.mask != [true; 3] {
            return Err(Error::invalid(
                key,
                "at_face holds a body at a face: it needs every component fixed or prescribed (fixed = [\"x\", \"y\", \"z\"] or a velocity of all three)",
            ));
        }
        if let Some(&i) = indices.iter().find(|&&i| self.params()[self.body[i as usize] as usize].model != Model::Pmb) {
            let body = self.body[i as usize];
            return Err(Error::invalid(key, format!("at_face is for PMB bodies; body {body} is LPS")));
        }
        if self.face_held.is_empty() {
            self.face_held = vec![false; self.len()];
        }
        for &i in indices {
            self.face_held[i as usize] = true;
        }
        Ok(())
    }

    /// The face bonds of the `at_face` boundaries (face_clamp.rs), where a boundary was added since
    /// they were found, and the stable step with their stiffness (beside the particle's bonds at
    /// its body's largest stiffness sum and its interface bonds, as `add_interface` counts them).
    /// The model's build calls it before choosing the step; the first force evaluation otherwise.
    pub fn settle_faces(&mut self) {
        if !self.faces_stale {
            return;
        }
        self.faces_stale = false;
        let mut fixed = vec![false; self.len()];
        for c in self.constraints.iter().filter(|c| c.mask == [true; 3]) {
            for &i in &c.indices {
                fixed[i as usize] = true;
            }
        }
        self.faces = FaceBonds::build(&self.face_held, &fixed, &self.x0, &self.fam);
        let mut extra = vec![0.0; self.len()];
        for (i, k) in self.faces.row_stiffness(self.face_view()) {
            extra[i] += k;
        }
        for (i, &k) in extra.iter().enumerate() {
            if k > 0.0 && !self.face_held[i] {
                let b = self.body[i] as usize;
                let p = &self.params()[b];
                let denom =
                    p.c * (self.body_stiffness[b] + k) + self.interfaces.iter().map(|o| o.stiffness(i)).sum::<f64>();
                self.stable_dt = self.stable_dt.min((2.0 * self.bodies[b].density / denom).sqrt());
            }
        }
        self.initialised = false;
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

    /// Gravity on every body, m/s² (docs/theory.md §13b).
    pub fn set_gravity(&mut self, g: [f64; 3]) -> Result<(), Error> {
        if g.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid("gravity.acceleration", "must be finite"));
        }
        if self.water.is_some() {
            return Err(Error::invalid("gravity", "set gravity before the water"));
        }
        self.gravity = g;
        self.initialised = false;
        Ok(())
    }

    /// Put the bodies `spec.bodies` in water (water.rs); gravity must be set and point down.
    pub fn add_water(&mut self, spec: WaterSpec) -> Result<(), Error> {
        if self.water.is_some() {
            return Err(Error::invalid(&spec.key, "the model already has water"));
        }
        if let Some(&b) = spec.bodies.iter().find(|&&b| b >= self.bodies.len()) {
            return Err(Error::invalid(&spec.key, format!("no body {b}")));
        }
        if let Some(&b) = spec.bodies.iter().find(|&&b| self.buoyancy.iter().any(|x| x.range == self.body_ranges[b])) {
            return Err(Error::invalid(&spec.key, format!("body {b} is `floating` already; use one of the two")));
        }
        let bodies: Vec<_> = (0..self.bodies.len())
            .map(|b| (self.body_ranges[b].clone(), self.params()[b].spacing, self.bodies[b].density))
            .collect();
        let added = spec.added_mass > 0.0;
        self.water = Some(Water::new(spec, self.gravity, &bodies, &self.x0, &self.fam)?);
        if added {
            self.inv_rho_particle = (0..self.len()).map(|i| 1.0 / self.bodies[self.body[i] as usize].density).collect();
        }
        self.initialised = false;
        Ok(())
    }

    /// Switch on the short-range forces a `[contact]` section asks for (none if it switches them off).
    pub fn enable_contact(&mut self, c: &ContactSpec) {
        if c.short_range {
            self.enable_short_range(c.short_range_factor, c.reference_factor);
            if let Some(sr) = &mut self.short_range {
                sr.granular = Granular::new(c.restitution, c.friction, self.body_density.clone());
            }
        }
    }

    /// Step the case as `[solver]` says (spec/solver.rs); dynamic relaxation refuses what has no
    /// static meaning: a strain-rate law, water's drag and added mass, initial velocities, damping
    /// keys of explicit runs.
    pub fn set_solver(&mut self, s: SolverSpec) -> Result<(), Error> {
        s.check().map_err(|(k, why)| Error::invalid(k, why))?;
        if s.kind == SolverKind::DynamicRelaxation {
            let why = |what: &str| {
                Err(Error::invalid("solver.kind", format!("dynamic relaxation finds static equilibria: {what}")))
            };
            if crate::material::crushing::any(self.params()) {
                return why("a compressive_strength_rate needs a strain rate, which it does not have");
            }
            if self.water.is_some() {
                return why("[water] drags and adds mass to moving ice; float the body with `floating` instead");
            }
            if s.viscous_damping > 0.0 || s.local_damping > 0.0 {
                return why(
                    "it sets its own damping; solver.viscous_damping and solver.local_damping are for explicit runs",
                );
            }
            if self.vel.iter().any(|v| *v != [0.0; 3]) {
                return why("it starts from rest; give the bodies no initial velocity");
            }
            if self.contact.structures.iter().any(|c| c.spec.constraint) {
                return why("a structure's contact_stiffness = \"constraint\" acts within one time step; give it a penalty (\"auto\")");
            }
            if let Some(c) = self.contact.structures.iter().find(|c| c.spec.friction > 0.0) {
                return why(&format!(
                    "friction needs sliding velocities, which it does not have; give {} friction = 0",
                    c.spec.key
                ));
            }
        }
        self.hold_bonds = false;
        self.solver = s;
        self.initialised = false;
        Ok(())
    }
}
