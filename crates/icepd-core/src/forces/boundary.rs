//! Boundary conditions: prescribed velocity (zero for fixed) of chosen components of the particles
//! of a region, scaled by a time function, all particles of one constraint moving together; or a
//! far-field spring and dashpot on each particle of the region (docs/theory.md §13b).

use crate::discretization::record::Rec;
use crate::forces::time_fn::TimeFn;
use crate::spec::SpringSpec;

#[derive(Clone, Debug)]
pub struct Constraint {
    pub indices: Vec<u32>,
    /// Which components are prescribed.
    pub mask: [bool; 3],
    /// Prescribed velocity (before the time factor) of the masked components.
    pub velocity: [f64; 3],
    pub time: TimeFn,
    /// Prescribed displacement so far (integrated exactly the same way for every particle).
    pub displacement: [f64; 3],
    /// A spring and dashpot on each particle instead (`mask` all false).
    pub spring: Option<SpringSpec>,
    /// The springs' total force on the body at the last force evaluation, N.
    pub spring_force: [f64; 3],
}

impl Constraint {
    pub fn velocity_at(&self, t: f64) -> [f64; 3] {
        let a = self.time.value(t);
        [self.velocity[0] * a, self.velocity[1] * a, self.velocity[2] * a]
    }

    /// Apply the half-step velocity and the drift to the constrained components.
    pub fn drift(&mut self, t_half: f64, dt: f64, x0: &[[f64; 3]], cur: &mut [Rec], vel: &mut [[f64; 3]]) {
        let v = self.velocity_at(t_half);
        for k in 0..3 {
            if self.mask[k] {
                self.displacement[k] += dt * v[k];
            }
        }
        for &i in &self.indices {
            let i = i as usize;
            for k in 0..3 {
                if self.mask[k] {
                    vel[i][k] = v[k];
                    cur[i][k] = x0[i][k] + self.displacement[k];
                }
            }
        }
    }

    /// Dynamic relaxation (docs/theory.md §16): the prescribed displacement at pseudo-time `t`, in
    /// closed form (`TimeFn::integral`).
    pub fn place(&mut self, t: f64) {
        let a = self.time.integral(t);
        for k in 0..3 {
            if self.mask[k] {
                self.displacement[k] = self.velocity[k] * a;
            }
        }
    }

    /// Put the constrained components at their prescribed displacement, at rest.
    pub fn hold(&self, x0: &[[f64; 3]], cur: &mut [Rec], vel: &mut [[f64; 3]]) {
        for &i in &self.indices {
            let i = i as usize;
            for k in 0..3 {
                if self.mask[k] {
                    vel[i][k] = 0.0;
                    cur[i][k] = x0[i][k] + self.displacement[k];
                }
            }
        }
    }

    /// Set the constrained components of the velocity at a full step.
    pub fn set_velocity(&self, t: f64, vel: &mut [[f64; 3]]) {
        let v = self.velocity_at(t);
        for &i in &self.indices {
            for k in 0..3 {
                if self.mask[k] {
                    vel[i as usize][k] = v[k];
                }
            }
        }
    }

    /// Add the spring and dashpot force densities `−k (y − x0) − c v` (if this is a spring) and
    /// keep their total force.
    pub fn add_spring(&mut self, cur: &[Rec], x0: &[[f64; 3]], vel: &[[f64; 3]], vol: &[f64], force: &mut [[f64; 3]]) {
        let Some(s) = self.spring else { return };
        let mut total = [0.0; 3];
        for &i in &self.indices {
            let i = i as usize;
            for k in 0..3 {
                let f = -s.stiffness[k] * (cur[i][k] - x0[i][k]) - s.damping[k] * vel[i][k];
                force[i][k] += f;
                total[k] += f * vol[i];
            }
        }
        self.spring_force = total;
    }

    /// Reaction: the force the constraint exerts on the body, `−Σ (f + b) V` over the prescribed
    /// components (quasi-static: the inertia of the constrained particles is not included); for a
    /// spring, the springs' total force.
    pub fn reaction(&self, force: &[[f64; 3]], vol: &[f64]) -> [f64; 3] {
        if self.spring.is_some() {
            return self.spring_force;
        }
        let mut r = [0.0; 3];
        for &i in &self.indices {
            let i = i as usize;
            for k in 0..3 {
                if self.mask[k] {
                    r[k] -= force[i][k] * vol[i];
                }
            }
        }
        r
    }
}
