//! A body's kernel constants from its material and discretisation: the micromodulus, the moduli,
//! the critical stretch or bond energy (docs/physics.md §2, §5; docs/theory.md §8, §9 and
//! "Lattice-calibrated micromodulus"). The one place these are derived.

use super::failure::{self, Criterion};
use super::{lps, pmb, BondParams, Model};
use crate::error::Error;
use crate::solver::simulation::BodyParams;
use crate::spec::{BodyModel, BondConstant, Failure, Influence};

/// The PMB micromodulus of a P-wave modulus `K + 4G/3` (1.8 k for ν = 1/4) bounds the stable step
/// of an LPS body (docs/physics.md §3, docs/theory.md §8).
const LPS_STEP_RATIO: f64 = 1.8;

/// The constants of one body (its material with its lattice).
pub fn body_params(m: &BodyModel) -> Result<BodyParams, Error> {
    let (mat, b) = (&m.material, &m.body);
    let delta = b.horizon * b.spacing;
    let k = pmb::bulk_modulus(mat.youngs_modulus, mat.poissons_ratio);
    let mut g = mat.youngs_modulus / (2.0 * (1.0 + mat.poissons_ratio));
    let calibrated = b.bond_constant == BondConstant::Calibrated;
    let inverse_length = mat.influence == Influence::InverseLength;
    let energy =
        || mat.fracture_energy.ok_or_else(|| Error::invalid(mat.key(), "needs fracture_energy or critical_stretch"));
    let (mut c, mut s0) = match mat.model {
        Model::Pmb => {
            let s0 = match (mat.critical_stretch, mat.flexural_strength) {
                (Some(s), _) => s,
                (None, Some(f)) => f / mat.youngs_modulus, // scaled by the layer count at build
                (None, None) => pmb::critical_stretch(energy()?, k, delta),
            };
            (pmb::bond_constant(k, delta), s0)
        }
        Model::Lps => {
            if calibrated {
                g /= lps::lattice_shear_ratio(b.horizon, inverse_length);
            }
            let s0 = match (mat.critical_stretch, mat.flexural_strength) {
                (Some(s), _) => s,
                (None, Some(f)) => f / mat.youngs_modulus,
                (None, None) => lps::critical_stretch(energy()?, k, g, delta),
            };
            (pmb::bond_constant((k + 4.0 * g / 3.0) / LPS_STEP_RATIO, delta), s0)
        }
    };
    if calibrated {
        c /= pmb::lattice_modulus_ratio(b.horizon);
    }
    let mut wc = f64::INFINITY;
    if mat.failure == Failure::Energy {
        wc = failure::critical_bond_energy(energy()?, b.horizon, b.spacing);
        s0 = f64::INFINITY;
    }
    let s0c = mat.compressive_critical_stretch.unwrap_or(f64::INFINITY);
    Ok(BodyParams {
        density: mat.density,
        bond: BondParams {
            model: mat.model,
            c,
            bulk: k,
            shear: g,
            inverse_length,
            horizon: delta,
            spacing: b.spacing,
            failure: Criterion { s0, s0c, wc },
        },
        surface_correction: b.surface_correction,
        thin: b.thin,
        flexural: mat.flexural_strength.is_some() && mat.critical_stretch.is_none(),
    })
}
