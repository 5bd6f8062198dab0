//! History quantities: energies, damage, broken bonds, reactions. Sums over particles run in fixed
//! blocks, then in block order, so they are bit-identical on any number of threads.

pub mod fields;
pub mod fragments;

use crate::discretization::neighbors::{BLOCK, GROUP};
use crate::material;
use crate::solver::simulation::Simulation;
use rayon::prelude::*;

/// Deterministic parallel sum of `f(i)` over `0..n`.
pub fn fixed_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let parts: Vec<f64> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| (b * BLOCK..((b + 1) * BLOCK).min(n)).map(&f).sum::<f64>())
        .collect();
    parts.iter().sum()
}

pub fn kinetic_energy(sim: &Simulation) -> f64 {
    fixed_sum(sim.len(), |i| {
        let v = sim.vel[i];
        let m = sim.bodies[sim.body[i] as usize].density * sim.vol[i];
        0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    })
}

/// Strain energy density per particle (J/m³).
pub fn energy_density(sim: &Simulation) -> Vec<f64> {
    let mut w = material::energy_density(&sim.cur, &sim.root_lambda, &sim.fam, &sim.body, sim.params(), &sim.lps_m);
    for itf in &sim.interfaces {
        itf.add_energy_density(&sim.cur, &mut w);
    }
    if let Some(b) = &sim.bending {
        b.add_energy_density(&sim.cur, &sim.x0, &sim.vol, &sim.fam.alive, &mut w);
    }
    sim.faces.add_energy_density(sim.face_view(), &mut w);
    w
}

pub fn strain_energy(sim: &Simulation) -> f64 {
    let w = energy_density(sim);
    fixed_sum(sim.len(), |i| w[i] * sim.vol[i])
}

/// Damage index per particle, `φ_i = 1 − Σ μ V_j / Σ V_j` (docs/physics.md §2).
pub fn damage(sim: &Simulation) -> Vec<f64> {
    let fam = &sim.fam;
    (0..sim.len())
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| {
            let (mut all, mut alive) = (0.0, 0.0);
            fam.each_bond(i, |slot, j| {
                let v = sim.vol[j];
                all += v;
                if fam.alive[slot / GROUP] >> (slot % GROUP) & 1 == 1 {
                    alive += v;
                }
            });
            if all > 0.0 {
                1.0 - alive / all
            } else {
                0.0
            }
        })
        .collect()
}

pub fn broken_bond_fraction(sim: &Simulation) -> f64 {
    if sim.fam.bonds == 0 {
        return 0.0;
    }
    1.0 - sim.fam.alive_bonds() as f64 / sim.fam.bonds as f64
}

/// Total momentum Σ ρ V v.
pub fn momentum(sim: &Simulation) -> [f64; 3] {
    let mut p = [0.0; 3];
    for k in 0..3 {
        p[k] = fixed_sum(sim.len(), |i| sim.bodies[sim.body[i] as usize].density * sim.vol[i] * sim.vel[i][k]);
    }
    p
}

/// The history quantities of one step (docs/case-format.md "history.csv").
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Observation {
    /// J.
    pub kinetic_energy: f64,
    /// J.
    pub strain_energy: f64,
    pub broken_bond_fraction: f64,
    /// Mean damage index over the particles.
    pub damage_mean: f64,
    /// Reaction force (N) of each constraint.
    pub reactions: Vec<[f64; 3]>,
    /// Force and moment (N, N m) of the particles on each structure.
    pub structures: Vec<[f64; 6]>,
    /// Stripping rate of each interface.
    pub interfaces: Vec<f64>,
    /// Short-range force (N) on each body from the others (empty for one body or none switched on).
    pub body_contact: Vec<[f64; 3]>,
}

pub fn observation(sim: &Simulation) -> Observation {
    let d = damage(sim);
    let damage_mean = if d.is_empty() { 0.0 } else { fixed_sum(d.len(), |i| d[i]) / d.len() as f64 };
    Observation {
        kinetic_energy: kinetic_energy(sim),
        strain_energy: strain_energy(sim),
        broken_bond_fraction: broken_bond_fraction(sim),
        damage_mean,
        reactions: sim.constraints.iter().map(|c| c.reaction(&sim.force, &sim.vol)).collect(),
        structures: sim.contact.resultant.clone(),
        interfaces: sim.interfaces.iter().map(|i| i.stripping_rate()).collect(),
        body_contact: match &sim.short_range {
            Some(sr) if sim.bodies.len() > 1 => sr.body_forces(&sim.vol, &sim.body_ranges),
            _ => Vec::new(),
        },
    }
}
