//! The time step and the start limits with physical meaning (docs/case-format.md "Limits"): what an
//! explicit peridynamic run with penalty contact can answer. Each refusal names the key and the
//! reason.

use super::case::CaseSpec;
use super::text::{g, quoted};
use crate::error::Error;
use crate::forces::time_fn::TimeFn;
use crate::geometry::shape::Shape;
use crate::geometry::vec3::{norm, sub, V3};
use crate::spec::StructureSpec;

/// A body, boundary or structure at half the slowest body's bar wave speed `sqrt(E/ρ)` is already a
/// hypervelocity impact (1.4 km/s in ice of E = 7 GPa): shocks, which linear bonds and penalty
/// contact do not model. Faster prescribed motion is refused.
pub const SPEED_SHARE: f64 = 0.5;
/// A structure may move at most this share of the finest body's contact radius (half its spacing)
/// in one step; further, it could pass through a particle between two contact evaluations.
pub const STEP_SHARE: f64 = 1.0;
/// A history row is held in memory as Python floats until the run ends (for the plots and the
/// summary): 40 B per value measured (tracemalloc, rows of 12 floats), plus the 8 B array copy the
/// plots make.
pub const ROW_VALUE_BYTES: f64 = 48.0;
/// A run of more steps could not finish (a trillion steps at a microsecond each is eleven days).
pub const MAX_STEPS: f64 = 1e12;

/// The largest `|f(t)|` of a time function: 1 but for tables.
pub fn peak_factor(f: &TimeFn) -> f64 {
    match f {
        TimeFn::Table { v, .. } => v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(x.abs())),
        _ => 1.0,
    }
}

/// A bound on the speed of a structure's points near the particles (also for the runaway limit).
pub fn structure_speed(s: &StructureSpec) -> f64 {
    let d = |a: V3| norm(sub(s.pivot, a));
    let reach = match &s.shape {
        Shape::Mesh { vertices, .. } => vertices.iter().map(|&v| d(v)).fold(0.0, f64::max),
        Shape::Sphere { center, radius } => radius + d(*center),
        Shape::Cylinder { base, radius, length, .. } => radius.hypot(*length) + d(*base),
        Shape::Box { min, max } => norm(sub(*max, *min)) + d(*min),
        Shape::Plane { .. } => 0.0,
    };
    peak_factor(&s.time) * (norm(s.velocity) + norm(s.angular_velocity) * reach)
}

/// The time step and the number of steps (docs/case-format.md `[time]`); under dynamic relaxation
/// the load step and the number of load steps (`[solver] load_steps`).
pub fn time_step(case: &CaseSpec, stable_dt: f64) -> Result<(f64, u64), Error> {
    let t = &case.time;
    if case.relaxation() {
        let n = case.solver.load_steps;
        return Ok((t.end / n as f64, n));
    }
    let dt = match t.dt {
        None if !(0.0 < stable_dt && stable_dt < f64::INFINITY) => {
            // no bond sets a stable step (bodies of single particles)
            return Err(Error::invalid(
                "time.dt",
                "no bond sets a stable time step (is every body a single particle?); give time.dt",
            ));
        }
        Some(dt) if dt > stable_dt => {
            // enough digits to tell the two apart, and advice rounded down (below the estimate)
            let mut digits = 4;
            while g(dt, digits) == g(stable_dt, digits) && digits < 17 {
                digits += 1;
            }
            let e = stable_dt.log10().floor() - digits as f64 + 1.0;
            let unit = 10f64.powf(e);
            let advice = (stable_dt / unit).floor() * unit;
            return Err(Error::invalid(
                "time.dt",
                format!(
                    "{} s exceeds the stable estimate {} s (docs/physics.md §3); use dt <= {} or omit dt for automatic (safety x estimate)",
                    g(dt, digits),
                    g(stable_dt, digits),
                    g(advice, digits)
                ),
            ));
        }
        Some(dt) => dt,
        None => t.safety * stable_dt,
    };
    if t.end / dt > MAX_STEPS {
        // before the whole count, which may not fit a number (end/dt = inf)
        return Err(Error::invalid(
            "time.end",
            format!(
                "{} s takes {} steps of {} s, more than the 1e+12 a run can finish; check time.end, time.dt and the materials' density and modulus (they set the step)",
                g(t.end, 6),
                g(t.end / dt, 3),
                g(dt, 3)
            ),
        ));
    }
    Ok((dt, step_count(t.end, dt)))
}

/// Steps of `dt` to reach `end`.
pub fn step_count(end: f64, dt: f64) -> u64 {
    ((end / dt - 1e-9).ceil()).max(1.0) as u64
}

/// Refuse prescribed speeds beyond `SPEED_SHARE` of the slowest wave speed (`wave_speed` per body)
/// and structures that move more than `STEP_SHARE` contact radii per step.
pub fn check_speeds(case: &CaseSpec, wave_speed: &[f64], dt: f64) -> Result<(), Error> {
    let Some(slow) = (0..wave_speed.len()).reduce(|m, k| if wave_speed[k] < wave_speed[m] { k } else { m }) else {
        return Ok(());
    };
    let limit = SPEED_SHARE * wave_speed[slow];
    let why = format!(
        "half the wave speed sqrt(E/rho) = {} m/s of body {}: faster motion is a shock, which this model does not describe",
        g(wave_speed[slow], 4),
        quoted(&case.bodies[slow].name)
    );
    let relaxation = case.relaxation();
    let refuse = |key: String, speed: f64| {
        // NaN too; a relaxation's time is pseudo-time
        if !(speed < limit) && !relaxation {
            return Err(Error::invalid(
                key,
                format!("moves at {} m/s, at or above {} m/s, {why}", g(speed, 3), g(limit, 4)),
            ));
        }
        Ok(())
    };
    for b in &case.bodies {
        refuse(format!("bodies.{}.velocity", b.name), norm(b.velocity))?;
    }
    for bc in &case.boundaries {
        refuse(format!("{}.velocity", bc.spec.key), norm(bc.spec.velocity) * peak_factor(&bc.spec.time))?;
    }
    let radius = 0.5 * case.bodies.iter().map(|b| b.model.body.spacing).fold(f64::INFINITY, f64::min);
    for s in &case.structures {
        let v = structure_speed(s);
        let rotates_only = s.angular_velocity.iter().any(|&w| w != 0.0) && s.velocity.iter().all(|&u| u == 0.0);
        let key = format!("{}.{}", s.key, if rotates_only { "angular_velocity" } else { "velocity" });
        refuse(key.clone(), v)?;
        if v * dt > STEP_SHARE * radius {
            return Err(Error::invalid(
                key,
                format!(
                    "moves up to {} m in one step of {} s, more than the contact radius {} m of the finest body: it could pass through particles between two contact evaluations; {}",
                    g(v * dt, 3),
                    g(dt, 3),
                    g(radius, 3),
                    if relaxation { "give more solver.load_steps" } else { "lower its speed or give a smaller time.dt" }
                ),
            ));
        }
    }
    Ok(())
}

/// Refuse an `output.history_every` that keeps more history rows than half the memory available.
pub fn check_history(case: &CaseSpec, dt: f64, steps: u64) -> Result<(), Error> {
    let o = &case.output;
    let Some(every) = o.history_every else { return Ok(()) };
    let stride = ((every / dt).round_ties_even() as u64).max(1);
    let rows = steps / stride + 2;
    let need = rows as f64 * o.history_columns as f64 * ROW_VALUE_BYTES;
    let Some(avail) = crate::model::points::available_memory() else { return Ok(()) };
    if need > avail / 2.0 {
        let gib = (1u64 << 30) as f64;
        return Err(Error::invalid(
            "output.history_every",
            format!(
                "{} s gives {} history rows of {} columns, ~{:.1} GiB held until the run ends, more than half the {:.1} GiB available; write rows less often",
                g(every, 6),
                g(rows as f64, 3),
                o.history_columns,
                need / gib,
                avail / gib
            ),
        ));
    }
    Ok(())
}

/// The speed beyond which a particle has run away (an instability): ten times the fastest wave
/// speed plus ten times the fastest prescribed speed.
pub fn runaway_speed(case: &CaseSpec, wave_speed: &[f64]) -> f64 {
    let prescribed = case
        .bodies
        .iter()
        .map(|b| norm(b.velocity))
        .chain(case.boundaries.iter().map(|bc| norm(bc.spec.velocity) * peak_factor(&bc.spec.time)))
        .chain(case.structures.iter().map(structure_speed))
        .fold(0.0, f64::max);
    10.0 * wave_speed.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 10.0 * prescribed
}

/// Refuse a viscous damping that would reverse the motion within one step (docs/theory.md §16b).
pub fn check_damping(case: &CaseSpec, dt: f64) -> Result<(), Error> {
    let alpha = case.solver.viscous_damping;
    if alpha * dt > 1.0 {
        return Err(Error::invalid(
            "solver.viscous_damping",
            format!(
                "{} 1/s times the time step {} s is {}; it must be at most 1 (a step would reverse the motion): use at most {} 1/s",
                g(alpha, 6),
                g(dt, 3),
                g(alpha * dt, 3),
                g(1.0 / dt, 4)
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_count_rounds_up_but_not_rounding_noise() {
        assert_eq!(step_count(1.0, 0.1), 10);
        assert_eq!(step_count(1.0, 0.3), 4);
        assert_eq!(step_count(1e-9, 1.0), 1);
    }

    #[test]
    fn tables_peak_at_their_largest_factor() {
        assert_eq!(peak_factor(&TimeFn::Table { t: vec![0.0, 1.0], v: vec![0.5, -2.0] }), 2.0);
        assert_eq!(peak_factor(&TimeFn::Ramp { duration: 1.0 }), 1.0);
    }
}
