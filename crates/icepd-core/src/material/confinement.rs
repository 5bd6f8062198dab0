//! A tensile critical stretch that rises under compression (docs/theory.md §15d): a bond whose ends
//! are compressed breaks in tension only past `s0 + α max(0, −max(θ_i, θ_j))`, θ the volumetric
//! strain (the trace of the Green–Lagrange strain of the family gradient, gradient.rs) of each end,
//! so the less compressed end decides. A bond-based body splits under uniaxial compression because
//! its lateral bonds stretch by ν ε (docs/theory.md §9b); with α the splitting needs
//! `ν ε > s0 + α (1 − 2ν) ε`, and from α = ν/(1 − 2ν) (½ for PMB) it never comes: compression then
//! fails only where `compressive_strength` says. Tension and shear (θ ≥ 0) keep `s0`.
//!
//! The kernels test every bond against `s0`, the least of these; this pass then restores, in the
//! same step, the bonds they broke in tension that the raised stretch still holds, as crushing.rs
//! does for its rate law. Both ends of a bond see the same stretch and the same two θ, so both
//! decide alike, and no state is kept between steps.

use super::BondParams;
use crate::discretization::gradient::green_lagrange;
use crate::discretization::neighbors::{restore_broken, BondLengths, Families, BLOCK, GROUP};
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// Whether any body raises its critical stretch under compression (then `hold` runs after each
/// force pass).
pub fn any(params: &[BondParams]) -> bool {
    params.iter().any(|p| p.failure.alpha > 0.0)
}

/// The volumetric strain `tr E` of particle i with the bonds `alive` (0 where it has no family
/// gradient).
fn volumetric(i: usize, x0: &[[f64; 3]], cur: &[Rec], vol: &[f64], fam: &Families, alive: &[u8]) -> f64 {
    green_lagrange(i, x0, cur, vol, fam, alive).map_or(0.0, |e| e[0][0] + e[1][1] + e[2][2])
}

/// Whether bond (i, j) of elongation `e = r − l` and length `l`, broken by a kernel in tension,
/// holds at the raised stretch of its ends' volumetric strains.
#[inline]
pub fn holds(p: &BondParams, e: f64, l: f64, theta_i: f64, theta_j: f64) -> bool {
    let raised = p.failure.s0 + p.failure.alpha * (-theta_i.max(theta_j)).max(0.0);
    e <= raised * l
}

/// Restore the bonds of bodies with α > 0 that broke in tension since `before` (the alive bits
/// before the force pass) and that their raised critical stretch holds (`holds`); θ from the bonds
/// as they were before the pass.
pub fn hold(
    x0: &[[f64; 3]],
    cur: &[Rec],
    vol: &[f64],
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    before: &[u8],
) {
    if before == &fam.alive[..] {
        return;
    }
    let n = cur.len();
    let confined = |i: usize| params[body[i] as usize].failure.alpha > 0.0;
    let (nbr, gs) = (&fam.nbr, &fam.group_start);
    let lengths = BondLengths { class: &fam.class, table: &fam.lengths, len: &fam.len };
    let stretched = |i: usize, slot: usize| {
        let (yi, yj) = (cur[i], cur[nbr[slot] as usize]);
        let d = [yj[0] - yi[0], yj[1] - yi[1], yj[2] - yi[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() > lengths.get(slot)
    };
    // the ends of the bonds broken in tension, once each, ascending
    let mut ends: Vec<u32> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .flat_map_iter(|blk| {
            let mut v = Vec::new();
            for i in (blk * BLOCK..((blk + 1) * BLOCK).min(n)).filter(|&i| confined(i)) {
                for g in gs[i] as usize..gs[i + 1] as usize {
                    let gone = before[g] & !fam.alive[g];
                    for lane in (0..GROUP).filter(|lane| gone >> lane & 1 == 1) {
                        if stretched(i, g * GROUP + lane) {
                            v.extend([i as u32, nbr[g * GROUP + lane]]);
                        }
                    }
                }
            }
            v
        })
        .collect();
    if ends.is_empty() {
        return;
    }
    ends.sort_unstable();
    ends.dedup();
    let fam_ref = &*fam;
    let theta: Vec<f64> = ends.par_iter().map(|&i| volumetric(i as usize, x0, cur, vol, fam_ref, before)).collect();
    let theta_of = |i: usize| theta[ends.binary_search(&(i as u32)).expect("an end of a broken bond")];
    restore_broken(fam, cur, before, confined, |i, j, r, l| {
        r > l && holds(&params[body[i] as usize], r - l, l, theta_of(i), theta_of(j))
    });
}

#[cfg(test)]
mod tests {
    use super::holds;
    use crate::material::failure::tests::pmb;
    use crate::material::failure::Criterion;
    use crate::material::BondParams;

    fn params(alpha: f64) -> BondParams {
        pmb(Criterion { s0: 1e-4, alpha, ..Criterion::NEVER })
    }

    #[test]
    fn raised_by_the_less_compressed_end_only_under_compression() {
        let l = 2e-3;
        // θ = −4e-4 at both ends raises s0 = 1e-4 by α · 4e-4 = 2e-4 (α = ½)
        assert!(holds(&params(0.5), 2.9e-4 * l, l, -4e-4, -4e-4));
        assert!(!holds(&params(0.5), 3.1e-4 * l, l, -4e-4, -4e-4));
        // the less compressed end decides; a stretched end raises nothing
        assert!(!holds(&params(0.5), 2.9e-4 * l, l, -4e-4, -1e-4));
        assert!(holds(&params(0.5), 1.4e-4 * l, l, -4e-4, -1e-4));
        assert!(!holds(&params(0.5), 1.1e-4 * l, l, -4e-4, 3e-4));
        // symmetric in its ends, and α = 0 is the plain criterion
        assert_eq!(holds(&params(0.5), 1.4e-4 * l, l, -1e-4, -4e-4), holds(&params(0.5), 1.4e-4 * l, l, -4e-4, -1e-4));
        assert!(!holds(&params(0.0), 1.1e-4 * l, l, -4e-4, -4e-4));
    }
}
