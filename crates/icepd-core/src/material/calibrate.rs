//! A body's kernel constants from its material and discretisation: the micromodulus, the moduli,
//! the critical stretch or bond energy (docs/physics.md §2, §5; docs/theory.md §8, §9 and
//! "Lattice-calibrated micromodulus"). The one place these are derived.

use super::crushing::RateLaw;
use super::failure::{self, Criterion};
use super::{lps, pmb, BondParams, Model};
use crate::error::Error;
use crate::solver::simulation::BodyParams;
use crate::spec::{BodyModel, BondConstant, Failure, FlexuralFailure, Influence};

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
    let rate = mat.compressive_strength.map(|sc| {
        let r = mat.compressive_strength_rate;
        RateLaw {
            stretch: sc / mat.youngs_modulus,
            exponent: r.map_or(0.0, |r| r.exponent),
            reference: r.map_or(1.0, |r| r.reference_rate),
            lowest: r.map_or(1.0, |r| r.lowest_rate),
            highest: r.map_or(1.0, |r| r.highest_rate),
        }
    });
    if mat.compressive_strength_rate.is_some() && rate.is_none() {
        return Err(Error::invalid(mat.key(), "compressive_strength_rate needs compressive_strength"));
    }
    if rate.is_some() && mat.compressive_critical_stretch.is_some() {
        return Err(Error::invalid(mat.key(), "give compressive_strength or compressive_critical_stretch, not both"));
    }
    let s0c = rate.map_or(mat.compressive_critical_stretch.unwrap_or(f64::INFINITY), |r| r.least());
    // a rate-independent strength needs no second look
    let rate = rate.filter(|r| r.exponent != 0.0);
    let alpha = mat.pressure_hardening;
    if !(alpha >= 0.0 && alpha.is_finite()) {
        return Err(Error::invalid(mat.key(), format!("pressure_hardening must be a number >= 0, got {alpha}")));
    }
    if mat.flexural_failure == FlexuralFailure::Surface {
        if mat.flexural_strength.is_none() || mat.critical_stretch.is_some() {
            return Err(Error::invalid(mat.key(), "flexural_failure = \"surface\" needs flexural_strength"));
        }
        if alpha > 0.0 {
            return Err(Error::invalid(
                mat.key(),
                "flexural_failure = \"surface\" is not combined with pressure_hardening",
            ));
        }
    }
    if alpha > 0.0 && mat.failure == Failure::Energy {
        return Err(Error::invalid(
            mat.key(),
            "pressure_hardening raises the critical stretch: not with failure = \"energy\"",
        ));
    }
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
            failure: Criterion { s0, s0c, wc, rate, alpha, surface: f64::INFINITY },
        },
        surface_correction: b.surface_correction,
        thin: b.thin,
        flexural: mat.flexural_strength.is_some() && mat.critical_stretch.is_none(),
        at_surface: mat.flexural_failure == FlexuralFailure::Surface,
    })
}
