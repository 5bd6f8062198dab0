//! `[solver]`: how the case's time is stepped (docs/case-format.md, docs/theory.md §16): explicit
//! dynamics (the default), with optional damping, or adaptive dynamic relaxation, in which the
//! case's time is a pseudo-time of load steps each relaxed to static equilibrium.

use serde::Deserialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    #[default]
    Explicit,
    DynamicRelaxation,
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct SolverSpec {
    #[serde(default)]
    pub kind: SolverKind,
    /// Explicit: mass-proportional viscous damping `f −= ρ α v`, in 1/s; 0 (none) by default.
    #[serde(default)]
    pub viscous_damping: f64,
    /// Explicit: local non-viscous damping `f_k −= a |f_k| sign(v_k)` (Cundall), 0 ≤ a < 1; 0 by default.
    #[serde(default)]
    pub local_damping: f64,
    /// Dynamic relaxation: a load step has converged when the out-of-balance force (`Σ |f V|` over
    /// the particles' free components, N) is at most this share of the external load (theory §16);
    /// 1e-4 by default.
    #[serde(default = "tolerance")]
    pub tolerance: f64,
    /// Dynamic relaxation: iterations one load step may take, all its rounds together; 100000 by
    /// default.
    #[serde(default = "max_iterations")]
    pub max_iterations: u64,
    /// Dynamic relaxation: times a load step may re-equilibrate after bonds broke; 10000 by default.
    #[serde(default = "max_rounds")]
    pub max_rounds: u64,
    /// Dynamic relaxation: the fictitious step as a share of the stable step (the case's
    /// `time.safety`); 0.7 by default.
    #[serde(default = "safety")]
    pub safety: f64,
    /// Dynamic relaxation: equal load steps over the case's time; 100 by default.
    #[serde(default = "load_steps")]
    pub load_steps: u64,
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            kind: SolverKind::Explicit,
            viscous_damping: 0.0,
            local_damping: 0.0,
            tolerance: tolerance(),
            max_iterations: max_iterations(),
            max_rounds: max_rounds(),
            safety: safety(),
            load_steps: load_steps(),
        }
    }
}

impl SolverSpec {
    /// Refusal of values the solver cannot use, naming the key.
    pub fn check(&self) -> Result<(), (String, String)> {
        let bad = |k: &str, why: String| Err((format!("solver.{k}"), why));
        if !(self.viscous_damping >= 0.0 && self.viscous_damping.is_finite()) {
            return bad("viscous_damping", format!("must be a finite rate ≥ 0 in 1/s, got {}", self.viscous_damping));
        }
        if !(0.0..1.0).contains(&self.local_damping) {
            return bad("local_damping", format!("must lie in [0, 1), got {}", self.local_damping));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", format!("must lie between 0 and 1, got {}", self.tolerance));
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "must be at least 1".into());
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return bad("safety", format!("must lie in (0, 1], got {}", self.safety));
        }
        Ok(())
    }
}

fn tolerance() -> f64 {
    1e-4
}
fn max_iterations() -> u64 {
    100_000
}
fn max_rounds() -> u64 {
    10_000
}
fn load_steps() -> u64 {
    100
}
fn safety() -> f64 {
    0.7
}
