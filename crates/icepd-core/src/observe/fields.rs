//! Per-particle fields for the frames (docs/theory.md §17): the peridynamic stress, the nonlocal
//! Green–Lagrange strain and the dilatation. Each particle reads its own living bonds, so the
//! fields do not depend on the thread count.

use crate::discretization::gradient::green_lagrange;
use crate::discretization::neighbors::{partial_volume, BLOCK};
use crate::material::{self, lps, Model};
use crate::solver::simulation::Simulation;
use rayon::prelude::*;

/// `[xx, yy, zz, xy, yz, xz]` of every particle's stress, Pa.
pub fn stress(sim: &Simulation) -> Vec<[f64; 6]> {
    material::stress(&sim.cur, &sim.root_lambda, &sim.fam, &sim.body, sim.params(), &sim.lps_m)
}

/// The Green–Lagrange strain of every particle, `[xx, yy, zz, xy, yz, xz]` (tensor components, not
/// engineering shears), from its family's deformation gradient over its living bonds
/// (discretization/gradient.rs); NaN where those bonds span no volume (a particle with too few left).
pub fn strain(sim: &Simulation) -> Vec<[f64; 6]> {
    (0..sim.len())
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| match green_lagrange(i, &sim.x0, &sim.cur, &sim.vol, &sim.fam, &sim.fam.alive) {
            Some(e) => [e[0][0], e[1][1], e[2][2], e[0][1], e[1][2], e[0][2]],
            None => [f64::NAN; 6],
        })
        .collect()
}

/// The dilatation `θ_i = (3/m_i) Σ_j ω |ξ| e β V_j` (docs/physics.md §5) of every particle: an LPS
/// body's own, and for a PMB body the same sum with ω = 1 and m_i over its initial family.
pub fn dilatation(sim: &Simulation) -> Vec<f64> {
    let params = sim.params();
    (0..sim.len())
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| {
            let p = &params[sim.body[i] as usize];
            let m = if p.model == Model::Lps {
                sim.lps_m[i]
            } else {
                let mut m = 0.0;
                sim.fam.each_bond(i, |slot, _| {
                    let l = sim.fam.length(slot);
                    m += l * l * partial_volume(l, p.horizon, p.spacing) * sim.cur[sim.fam.nbr[slot] as usize][3];
                });
                m
            };
            lps::theta_row(i, &sim.cur, &sim.fam, p, m)
        })
        .collect()
}
