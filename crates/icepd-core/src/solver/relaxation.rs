//! Adaptive dynamic relaxation (docs/theory.md §16; Kilic & Madenci 2010): the case's time is a
//! pseudo-time of load steps; each is relaxed to static equilibrium by damped fictitious dynamics
//! whose damping follows the lowest mode the local stiffness estimate sees. Bonds do not break while
//! a step relaxes; at equilibrium the failure test runs once, and a step whose bonds broke relaxes
//! again, until none breaks (past `UNSTABLE_ROUNDS` re-equilibrations, bonds break as evaluated).

use crate::error::Error;
use crate::solver::simulation::Simulation;
use rayon::prelude::*;

/// Re-equilibrations of one load step after which its crack counts as unstable: its further rounds
/// let bonds break as they are evaluated, so the crack crosses the body in a few relaxations instead
/// of one per row of bonds (theory §16).
const UNSTABLE_ROUNDS: u64 = 4;

/// An unloaded step counts as converged within this many times the out-of-balance force that the
/// lattice's single-precision bond lengths leave in the unloaded body (theory §16).
const NOISE_FACTOR: f64 = 10.0;

/// Particles per block of the fixed-order sums: the same sums on any number of threads.
const BLOCK: usize = 4096;

/// How the last load step went (for the progress line and `icepd` summaries).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Relaxed {
    /// Iterations of the last load step, all its rounds together.
    pub iterations: u64,
    /// Re-equilibrations after bonds broke in it.
    pub rounds: u64,
    /// Its out-of-balance force over the external load at the end.
    pub residual: f64,
    /// Iterations of every load step so far, in this process.
    pub total_iterations: u64,
}

/// `Σ_blocks f(block)` with the blocks summed in order (deterministic on any thread count).
fn fixed_sum<const N: usize>(n: usize, f: impl Fn(std::ops::Range<usize>) -> [f64; N] + Sync) -> [f64; N] {
    let parts: Vec<[f64; N]> =
        (0..n.div_ceil(BLOCK)).into_par_iter().map(|b| f(b * BLOCK..((b + 1) * BLOCK).min(n))).collect();
    parts.iter().fold([0.0; N], |mut a, p| {
        for k in 0..N {
            a[k] += p[k];
        }
        a
    })
}

impl Simulation {
    /// Advance `steps` load steps, each relaxed to equilibrium; a step that does not converge is
    /// undone (the model stays as the last converged step left it) and reported as `Error::NotConverged`.
    pub(crate) fn relax(&mut self, steps: u64) -> Result<(), Error> {
        if self.free.len() != self.len() {
            self.free = self.free_components();
        }
        let free = std::mem::take(&mut self.free);
        if self.noise.is_none() {
            self.noise = Some(self.reference_noise(&free));
        }
        if !self.initialised {
            // the forces of the state as it stands, for the first history row
            self.compute_forces(self.time());
            self.initialised = true;
        }
        let mut out = Ok(());
        for _ in 0..steps {
            // what a step that does not converge puts back: the dynamic state, and the resultants
            let (saved, resultant) = (self.state(), self.contact.resultant.clone());
            self.step += 1;
            let t = self.time();
            for c in &mut self.constraints {
                c.place(t);
            }
            self.predict();
            match self.relax_step(t, &free) {
                Ok(r) => {
                    self.relaxed = Relaxed { total_iterations: self.relaxed.total_iterations + r.iterations, ..r };
                    let load = self.external_load();
                    self.load_sum = [self.load_sum[0] + load, self.load_sum[1] + 1.0];
                    self.load_rate(&saved.cur, r.rounds == 0);
                }
                Err(e) => {
                    self.restore(saved).expect("a state of this model");
                    self.contact.resultant = resultant;
                    self.hold_bonds = false;
                    out = Err(e);
                    break;
                }
            }
            // one resultant per load step: the history's interval means are the converged forces
            self.contact.accumulate(self.dt);
        }
        self.free = free;
        out
    }

    /// `Σ |f V|` over the free components with every particle at its reference position: what the
    /// lattice's stored (single-precision) bond lengths leave of the forces in an unloaded body.
    fn reference_noise(&mut self, free: &[u8]) -> f64 {
        let cur = self.cur.clone();
        for (c, x) in self.cur.iter_mut().zip(&self.x0) {
            c.0[..3].copy_from_slice(x);
        }
        let force = self.force.clone();
        self.held_bond_forces();
        let noise = self.out_of_balance(free);
        self.cur = cur;
        self.force = force;
        noise
    }

    /// Relax the load step at pseudo-time `t` until no bond breaks at equilibrium.
    fn relax_step(&mut self, t: f64, free: &[u8]) -> Result<Relaxed, Error> {
        let spec = self.solver.clone();
        let mut out = Relaxed::default();
        loop {
            // past UNSTABLE_ROUNDS the crack runs unstably: bonds then break as they are evaluated
            let hold = out.rounds < UNSTABLE_ROUNDS;
            let budget = spec.max_iterations - out.iterations;
            let (converged, iterations, residual) = self.relax_round(t, free, budget, hold)?;
            out.iterations += iterations;
            out.residual = residual;
            if !converged {
                return Err(self.not_converged(t, out, "iterations", spec.max_iterations));
            }
            // the failure test, once, at equilibrium (the forces stay those of this state)
            let (alive, itf) = (self.fam.alive.clone(), self.interface_alive());
            self.hold_bonds = false;
            self.compute_forces(t);
            if self.fam.alive == alive && self.interface_alive() == itf {
                return Ok(out);
            }
            out.rounds += 1;
            if out.rounds > spec.max_rounds {
                return Err(self.not_converged(t, out, "rounds", spec.max_rounds));
            }
        }
    }

    /// The first guess of a load step: the last step's displacement rate along the load path
    /// carried on (`y += Δt_load v`, exact for a linear response to a proportional load).
    fn predict(&mut self) {
        let dt = self.dt;
        self.cur.par_iter_mut().zip(&self.vel).with_min_len(1024).for_each(|(y, v)| {
            for k in 0..3 {
                y[k] += dt * v[k];
            }
        });
    }

    /// After a load step: the velocity is its displacement rate along the load path, `(y − y⁻)/Δt_load`
    /// (the next step's first guess, and what the frames and the kinetic energy show); zero where
    /// bonds broke in it, whose jump is no guide to the next step.
    fn load_rate(&mut self, before: &[crate::discretization::record::Rec], smooth: bool) {
        let inv = if smooth { 1.0 / self.dt } else { 0.0 };
        self.vel.par_iter_mut().zip(&self.cur).zip(before).with_min_len(1024).for_each(|((v, y), y0)| {
            for k in 0..3 {
                v[k] = (y[k] - y0[k]) * inv;
            }
        });
    }

    fn not_converged(&self, t: f64, r: Relaxed, what: &str, limit: u64) -> Error {
        Error::NotConverged {
            step: self.step,
            time: t,
            residual: r.residual,
            tolerance: self.solver.tolerance,
            iterations: r.iterations,
            reason: if what == "rounds" {
                format!("bonds still broke after {limit} re-equilibrations (solver.max_rounds)")
            } else {
                format!("not in equilibrium after {limit} iterations (solver.max_iterations)")
            },
        }
    }

    /// One relaxation from rest, bonds held, with at most `budget` iterations: (converged,
    /// iterations, residual). The central-difference update with damping `c` (theory §16):
    /// `v⁺ = ((2 − c h) v⁻ + 2 h f/ρ) / (2 + c h)`, `y += h v⁺`.
    fn relax_round(&mut self, t: f64, free: &[u8], budget: u64, hold: bool) -> Result<(bool, u64, f64), Error> {
        let h = self.solver.safety * self.stable_dt;
        self.vel.iter_mut().for_each(|v| *v = [0.0; 3]);
        self.hold_bonds = hold;
        self.hold_constraints();
        self.compute_forces(t);
        let mut before = self.force.clone();
        let mut residual = self.residual(free);
        for n in 0..budget {
            if residual <= self.solver.tolerance {
                return Ok((true, n, residual));
            }
            let c = if n == 0 { 0.0 } else { self.adaptive_damping(&before, free, h) };
            let (a, b) = ((2.0 - c * h) / (2.0 + c * h), 2.0 * h / (2.0 + c * h));
            // the first half step from rest: v = h f / (2ρ)
            let (a, b) = if n == 0 { (0.0, 0.5 * h) } else { (a, b) };
            let (body, inv_rho) = (&self.body, &self.inv_rho);
            self.cur.par_iter_mut().zip(&mut self.vel).zip(&self.force).enumerate().with_min_len(1024).for_each(
                |(i, ((y, v), f))| {
                    let r = inv_rho[body[i] as usize];
                    for k in 0..3 {
                        v[k] = a * v[k] + b * f[k] * r;
                        y[k] += h * v[k];
                    }
                },
            );
            self.hold_constraints();
            before.copy_from_slice(&self.force);
            self.compute_forces(t);
            residual = self.residual(free);
            if n % 32 == 31 || self.contact.penetration.is_some() {
                self.check_stability()?;
            }
        }
        Ok((residual <= self.solver.tolerance, budget, residual))
    }

    /// Kilic & Madenci's damping `c = 2 sqrt(uᵀ K u / uᵀ M u)` with the diagonal local stiffness
    /// `K_kk = −(f_k − f⁻_k) / (h v_k)` per unit volume (theory §16), mass-weighted so bodies of
    /// different density count by their inertia; over the free components; capped below `2/h`.
    fn adaptive_damping(&self, before: &[[f64; 3]], free: &[u8], h: f64) -> f64 {
        let (x0, cur, vel, force, vol) = (&self.x0, &self.cur, &self.vel, &self.force, &self.vol);
        let (body, dens) = (&self.body, &self.body_density);
        let [num, den] = fixed_sum(self.len(), |r| {
            let mut s = [0.0; 2];
            for i in r {
                for k in 0..3 {
                    if free[i] & (1 << k) == 0 {
                        continue;
                    }
                    let u = cur[i][k] - x0[i][k];
                    let v = vel[i][k];
                    if v != 0.0 {
                        s[0] -= vol[i] * u * u * (force[i][k] - before[i][k]) / (h * v);
                    }
                    s[1] += vol[i] * dens[body[i] as usize] * u * u;
                }
            }
            s
        });
        if num > 0.0 && den > 0.0 {
            (2.0 * (num / den).sqrt()).min(1.9 / h)
        } else {
            0.0
        }
    }

    /// `Σ |f_k V|` over the free components (N).
    fn out_of_balance(&self, free: &[u8]) -> f64 {
        let (force, vol) = (&self.force, &self.vol);
        let [r1] = fixed_sum(self.len(), |r| {
            let mut s = 0.0;
            for i in r {
                for k in 0..3 {
                    if free[i] & (1 << k) != 0 {
                        s += (force[i][k] * vol[i]).abs();
                    }
                }
            }
            [s]
        });
        r1
    }

    /// The external load (N): the structures' forces, the boundaries' reactions, the loads and the
    /// weight, as magnitudes (theory §16).
    fn external_load(&self) -> f64 {
        let (force, vol) = (&self.force, &self.vol);
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let t = self.time();
        let mut load: f64 = self.contact.resultant.iter().map(|r| norm(&r[..3])).sum();
        load += self.constraints.iter().map(|c| norm(&c.reaction(force, vol))).sum::<f64>();
        for l in &self.loads {
            let v: f64 = l.indices.iter().map(|&i| vol[i as usize]).sum();
            load += norm(&l.density_at(t)) * v;
        }
        let g = norm(&self.gravity);
        if g > 0.0 {
            let weight = |(r, d): (&std::ops::Range<usize>, &f64)| d * vol[r.clone()].iter().sum::<f64>();
            load += g * self.body_ranges.iter().zip(&self.body_density).map(weight).sum::<f64>();
        }
        load
    }

    /// The out-of-balance force over the reference load: the external load, or its mean over the
    /// converged load steps where that is larger (Abaqus/Standard's time-averaged force: after a
    /// specimen fails, its small remaining load is judged on the scale of the test). Below
    /// `least_load` there is no load: the step has converged within `NOISE_FACTOR` times the
    /// lattice's own noise.
    fn residual(&self, free: &[u8]) -> f64 {
        let r1 = self.out_of_balance(free);
        let [sum, count] = self.load_sum;
        let load = self.external_load().max(if count > 0.0 { sum / count } else { 0.0 });
        let least = self.least_load();
        let load = if load >= least {
            load
        } else {
            least.max(NOISE_FACTOR * self.noise.unwrap_or(0.0) / self.solver.tolerance)
        };
        if r1 == 0.0 {
            0.0
        } else {
            r1 / load
        }
    }

    /// The load a residual is measured against where there is (almost) none: the force of a strain
    /// of 1e-6 across one particle of the stiffest body, `1e-6 Δx c Σ β V_j/|ξ| V` (theory §16).
    fn least_load(&self) -> f64 {
        let p = self.params();
        (0..p.len()).map(|b| p[b].c * self.body_stiffness[b] * self.body_volume[b] * p[b].spacing).fold(0.0, f64::max)
            * 1e-6
    }

    /// Per particle, the bits (x, y, z) of the components no boundary prescribes.
    pub(crate) fn free_components(&self) -> Vec<u8> {
        let mut free = vec![7u8; self.len()];
        for c in &self.constraints {
            for &i in &c.indices {
                for k in 0..3 {
                    if c.mask[k] {
                        free[i as usize] &= !(1 << k);
                    }
                }
            }
        }
        free
    }

    fn hold_constraints(&mut self) {
        for c in &self.constraints {
            c.hold(&self.x0, &mut self.cur, &mut self.vel);
        }
    }
}
