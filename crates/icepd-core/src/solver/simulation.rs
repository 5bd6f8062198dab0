//! A model ready to advance: particles (sorted along a Morton curve, bodies contiguous), their
//! families, boundary conditions and loads, and the velocity-Verlet loop.

use crate::contact::short_range::ShortRange;
use crate::contact::structure::Structure;
use crate::contact::structures::{ParticleView, StructureContact};
use crate::discretization::neighbors::{survey, BodyRange, Families};
use crate::discretization::record::Rec;
use crate::discretization::thin;
use crate::error::Error;
use crate::forces::boundary::Constraint;
use crate::forces::buoyancy::Buoyancy;
use crate::forces::damping;
use crate::forces::face_clamp::{FaceBonds, View as FaceView};
use crate::forces::gravity;
use crate::forces::interface::{Calibration, Interface, InterfaceSpec, Side};
use crate::forces::load::Load;
use crate::forces::water::Water;
use crate::geometry::morton;
use crate::material::bending_pairs::BendingPairs;
use crate::material::{self, confinement, crushing, lps, surface_failure, BondParams, Model};
use crate::solver::integrate::{auto_contact_stiffness, kick, kick_drift, stable_dt, stable_dt_with_contact};
use crate::solver::relaxation::Relaxed;
use crate::spec::{SolverKind, SolverSpec};
use rayon::prelude::*;

/// One body's material and discretisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyParams {
    pub density: f64,
    pub bond: BondParams,
    /// Scale bonds near free surfaces (surface.rs).
    pub surface_correction: bool,
    /// Correct bending where the body is a few layers thick (thin.rs).
    pub thin: bool,
    /// `bond.failure.s0` is the outer-fibre strain of a flexural strength, to be scaled by the
    /// body's layer count (`strength_for_layers`).
    pub flexural: bool,
    /// The flexural strength is held at the face (`FlexuralFailure::Surface`).
    pub at_surface: bool,
}

/// Per body: its layer count (thin.rs `layers`) where `wanted`, 0 elsewhere.
fn body_layers(p: &Prepared, bodies: &[BodyParams], wanted: impl Fn(&BodyParams) -> bool) -> Vec<usize> {
    p.body_ranges
        .iter()
        .zip(bodies)
        .map(|(r, b)| if wanted(b) { thin::layers(&p.x0[r.clone()], b.bond.spacing) } else { 0 })
        .collect()
}

/// Bodies with their flexural critical stretch scaled to their layer count (`body_layers`): the
/// outermost bonds sit at `z = ±(h − Δx)/2` and see `1 − 1/n` of the outer-fibre strain
/// (docs/theory.md §6b).
fn strength_for_layers(bodies: &[BodyParams], layers: &[usize]) -> Result<Vec<BodyParams>, Error> {
    bodies
        .iter()
        .zip(layers)
        .enumerate()
        .map(|(k, (b, &n))| {
            let mut b = *b;
            if b.flexural {
                if n == 1 {
                    let why = "a flexural strength needs at least 2 layers: the bonds of one layer lie on its \
                               mid-surface and do not stretch in bending (docs/theory.md §6c)";
                    return Err(Error::invalid("bodies", format!("body {k}: {why}")));
                }
                if (2..=thin::MAX_LAYERS).contains(&n) {
                    if b.at_surface {
                        b.bond.failure.surface = b.bond.failure.s0;
                    }
                    b.bond.failure.s0 *= 1.0 - 1.0 / n as f64;
                }
                b.flexural = false;
            }
            Ok(b)
        })
        .collect()
}

pub struct Simulation {
    /// Current position and kernel weight `V sqrt(λ)` per particle (surface.rs; `V` without correction).
    pub(crate) cur: Vec<Rec>,
    /// Particle volumes.
    pub(crate) vol: Vec<f64>,
    /// `sqrt(λ_i)`, the particle's surface-correction factor (1 without correction).
    pub(crate) root_lambda: Vec<f64>,
    pub(crate) x0: Vec<[f64; 3]>,
    pub(crate) vel: Vec<[f64; 3]>,
    /// Total force density (internal + loads) at the current step.
    pub(crate) force: Vec<[f64; 3]>,
    pub(crate) body: Vec<u16>,
    pub(crate) bodies: Vec<BodyParams>,
    pub(crate) body_ranges: Vec<std::ops::Range<usize>>,
    /// Directed bonds per body at the start.
    pub(crate) body_bonds: Vec<u64>,
    pub(crate) fam: Families,
    /// The bending pairs of one- and two-layer thin bodies (bending_pairs.rs), if any.
    pub(crate) bending: Option<BendingPairs>,
    /// The bonds between held and free particles of `at_face` boundaries (face_clamp.rs), and which
    /// particles those boundaries hold (empty: none).
    pub(crate) faces: FaceBonds,
    pub(crate) face_held: Vec<bool>,
    /// Whether a boundary was added since `faces` was found (setup.rs `settle_faces`).
    pub(crate) faces_stale: bool,
    /// `order[k]` is the input index of sorted particle k.
    pub(crate) order: Vec<u32>,
    pub(crate) constraints: Vec<Constraint>,
    pub(crate) loads: Vec<Load>,
    /// Floating bodies' weight and buoyancy (buoyancy.rs).
    pub(crate) buoyancy: Vec<Buoyancy>,
    /// `[gravity]` on every body, m/s² (zero: none).
    pub(crate) gravity: [f64; 3],
    /// `[water]` (water.rs), if any.
    pub(crate) water: Option<Water>,
    /// Per particle `1/ρ_eff` with the added mass of water (empty without added mass).
    pub(crate) inv_rho_particle: Vec<f64>,
    pub(crate) dt: f64,
    pub(crate) step: u64,
    /// Stable time step estimate (docs/physics.md §3), minimum over particles.
    pub(crate) stable_dt: f64,
    /// A speed above this counts as a runaway (instability).
    pub(crate) speed_limit: f64,
    params: Vec<BondParams>,
    /// The same bonds that never break: a dynamic-relaxation step relaxes with them (relaxation.rs).
    intact: Vec<BondParams>,
    pub(crate) inv_rho: Vec<f64>,
    /// Whether the forces of the current step have been computed.
    pub(crate) initialised: bool,
    /// LPS weighted volumes (0 for PMB particles; empty without LPS bodies).
    pub(crate) lps_m: Vec<f64>,
    /// LPS per-particle factors of the current step (lps.rs).
    lps_pb: Vec<[f64; 2]>,
    /// Rigid structures and their contact with the particles (contact/structures.rs).
    pub(crate) contact: StructureContact,
    /// Repulsion between unbonded particles (short_range.rs), when switched on.
    pub(crate) short_range: Option<ShortRange>,
    /// Bonds across bodies' shared surfaces (interface.rs).
    pub(crate) interfaces: Vec<Interface>,
    /// Per body: the largest stiffness sum `Σ β V_j/|ξ|` (with surface factors) and smallest volume,
    /// for contact stiffness defaults and the stable step with contact.
    pub(crate) body_stiffness: Vec<f64>,
    pub(crate) body_volume: Vec<f64>,
    /// Per body: contact radius (half the spacing) and density, as the contact pass reads them.
    contact_radius: Vec<f64>,
    pub(crate) body_density: Vec<f64>,
    /// The alive bits before the force pass, where a rate law, pressure hardening or a flexural
    /// strength held at the face needs them (material/crushing.rs, confinement.rs, surface_failure.rs).
    alive_before: Vec<u8>,
    /// The outermost layers of the bodies whose flexural strength is held at the face
    /// (material/surface_failure.rs); none where no body's is.
    outer_layers: Option<surface_failure::Faces>,
    /// When each particle was first compressed (infinite: not yet), where a rate law needs it
    /// (material/crushing.rs).
    pub(crate) loading: Vec<f64>,
    /// Wall-clock seconds spent in structure contact and short-range forces (for `icepd bench`).
    pub(crate) contact_seconds: f64,
    /// `[solver]`: explicit (with any damping) or dynamic relaxation (spec/solver.rs).
    pub(crate) solver: SolverSpec,
    /// How the last dynamic-relaxation load step went.
    pub(crate) relaxed: Relaxed,
    /// Whether forces are computed with the bonds held (dynamic relaxation between failure tests).
    pub(crate) hold_bonds: bool,
    /// Per particle, the bits (x, y, z) of the components no boundary prescribes (empty: not yet
    /// derived; relaxation.rs `free_components`).
    pub(crate) free: Vec<u8>,
    /// Σ |f V| over the free components in the reference configuration: the noise of the lattice's
    /// stored bond lengths, below which a relaxation cannot go (relaxation.rs; None: not yet measured).
    pub(crate) noise: Option<f64>,
    /// Dynamic relaxation: the converged load steps' external loads summed, and their count.
    pub(crate) load_sum: [f64; 2],
}

/// Verlet skin of the structure candidate lists, in lattice spacings of the finest body.
const SKIN_SPACINGS: f64 = 0.3;
/// Verlet skin of the short-range pair lists, in lattice spacings of the finest body.
const SHORT_RANGE_SKIN_SPACINGS: f64 = 0.5;

/// Particles sorted by (body, Morton code), with each body's contiguous range.
struct Prepared {
    order: Vec<u32>,
    x0: Vec<[f64; 3]>,
    vols: Vec<f64>,
    body: Vec<u16>,
    body_ranges: Vec<std::ops::Range<usize>>,
    ranges: Vec<BodyRange>,
}

fn prepare(points: &[[f64; 3]], volumes: &[f64], body: &[u16], bodies: &[BodyParams]) -> Prepared {
    let h = bodies.iter().map(|b| b.bond.spacing).fold(f64::INFINITY, f64::min);
    let order = morton::order(points, body, h);
    let x0: Vec<[f64; 3]> = order.iter().map(|&k| points[k as usize]).collect();
    let vols: Vec<f64> = order.iter().map(|&k| volumes[k as usize]).collect();
    let body: Vec<u16> = order.iter().map(|&k| body[k as usize]).collect();
    let mut body_ranges = vec![0..0; bodies.len()];
    let mut start = 0;
    for (b, r) in body_ranges.iter_mut().enumerate() {
        let end = start + body[start..].iter().take_while(|&&x| x as usize == b).count();
        *r = start..end;
        start = end;
    }
    let ranges = body_ranges
        .iter()
        .zip(bodies)
        .map(|(r, b)| BodyRange { range: r.clone(), horizon: b.bond.horizon, spacing: b.bond.spacing })
        .collect();
    Prepared { order, x0, vols, body, body_ranges, ranges }
}

/// Neighbour counts, stable-step stiffness sums (bending pairs included) and surface factors of
/// prepared particles, and their bending pairs.
struct Families0 {
    counts: Vec<u32>,
    stiffness: Vec<f64>,
    root_lambda: Vec<f64>,
    pairs: Option<BendingPairs>,
    /// Per body: whether its bond lengths are coded (neighbors.rs).
    coded: Vec<bool>,
}

fn families0(p: &Prepared, bodies: &[BodyParams]) -> Result<Families0, Error> {
    let sv = survey(&p.x0, &p.vols, None, &p.ranges);
    if !bodies.iter().any(|b| b.surface_correction || b.thin) {
        let root_lambda = vec![1.0; p.x0.len()];
        return Ok(Families0 { root_lambda, counts: sv.counts, stiffness: sv.stiffness, pairs: None, coded: sv.coded });
    }
    let mut root = vec![1.0; p.x0.len()];
    for (b, r) in p.body_ranges.iter().enumerate() {
        let bp = &bodies[b];
        if bp.surface_correction || bp.thin {
            surface_weights(&p.x0[r.clone()], &sv.moment[r.clone()], bp, &mut root[r.clone()])
                .map_err(|reason| Error::invalid("bodies", format!("body {b}: {reason}")))?;
        }
    }
    let weighted = survey(&p.x0, &p.vols, Some(&root), &p.ranges);
    let mut stiffness: Vec<f64> = weighted.stiffness.iter().zip(&root).map(|(k, r)| k * r).collect();
    let pairs = BendingPairs::build(&p.x0, &p.body_ranges, bodies).map_err(|r| Error::invalid("bodies", r))?;
    if let Some(pairs) = &pairs {
        add_pair_stiffness(pairs, bodies, &p.body, &p.vols, &mut stiffness);
    }
    Ok(Families0 { counts: sv.counts, stiffness, root_lambda: root, pairs, coded: sv.coded })
}

/// One body's particle weights `sqrt(λ_i)`: the thin correction where its runs are 1 to 16 layers
/// (thin.rs; 1-2 only where the body bends through bending pairs), the surface correction
/// elsewhere (surface.rs).
fn surface_weights(x0: &[[f64; 3]], moment: &[f64], bp: &BodyParams, out: &mut [f64]) -> Result<(), String> {
    let (m, h) = (bp.bond.horizon / bp.bond.spacing, bp.bond.spacing);
    let runs = if bp.thin {
        Some(thin::runs(x0, h).ok_or("thin needs particles on the body's lattice (a body built from a shape)")?)
    } else {
        None
    };
    // runs of 1-2 layers get their weights only where the body bends through pairs (thin::paired)
    let paired = runs.as_ref().is_some_and(|r| thin::paired(&r.iter().map(|r| r.0).collect::<Vec<u8>>()));
    let mut tables = thin::Tables::new(m, h);
    for (i, w) in out.iter_mut().enumerate() {
        let run = runs.as_ref().map(|r| r[i]).filter(|&(n, _)| paired || n as usize > thin::PAIR_LAYERS);
        *w = tables.particle_weight(run, moment[i]);
    }
    Ok(())
}

/// Add the bending pairs' stiffness to each member's stiffness sum `Σ β V_j/|ξ|`, as the bond sum
/// that has half their Gershgorin row sum (docs/theory.md §6c), so that the stable step and every
/// bound built on the sums (contact, interfaces, springs) take them in.
fn add_pair_stiffness(pairs: &BendingPairs, bodies: &[BodyParams], body: &[u16], vol: &[f64], stiffness: &mut [f64]) {
    for (i, r) in pairs.row_stiffness() {
        stiffness[i] += 0.5 * r / (vol[i] * bodies[body[i] as usize].bond.c);
    }
}

/// What `icepd check` needs without storing bonds: per-body directed bond counts, the stable time
/// step and the bytes a full model would hold.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModelSurvey {
    pub body_bonds: Vec<u64>,
    /// Per body: largest stiffness sum and smallest particle volume (for contact, see Simulation).
    pub body_stiffness: Vec<f64>,
    pub body_volume: Vec<f64>,
    /// Per body: the default contact stiffness (N/m) and the stable step with that penalty spring (s).
    pub contact_stiffness: Vec<f64>,
    pub contact_stable_dt: Vec<f64>,
    /// Per body: the layers through its thinnest dimension (thin.rs `layers`) and, where that is at
    /// most `thin::MAX_LAYERS`, the membrane and bending moduli of a plate of that many layers with
    /// the body's weights, relative to the continuum (`thin::plate_moduli`).
    pub layers: Vec<usize>,
    pub plate_moduli: Vec<Option<[f64; 2]>>,
    /// Per body: the tensile critical stretch as built (a flexural strength scaled to the layers).
    pub critical_stretch: Vec<f64>,
    pub stable_dt: f64,
    pub bytes: usize,
}

pub fn survey_model(
    points: &[[f64; 3]],
    volumes: &[f64],
    body: &[u16],
    bodies: &[BodyParams],
) -> Result<ModelSurvey, Error> {
    let p = prepare(points, volumes, body, bodies);
    let layers = body_layers(&p, bodies, |_| true);
    let bodies = &strength_for_layers(bodies, &layers)?;
    let sv = families0(&p, bodies)?;
    let mut body_bonds = vec![0u64; bodies.len()];
    let mut body_stiffness = vec![0.0f64; bodies.len()];
    let mut body_volume = vec![f64::INFINITY; bodies.len()];
    let mut groups = 0usize;
    let mut stable = f64::INFINITY;
    for i in 0..p.x0.len() {
        let b = p.body[i] as usize;
        body_bonds[b] += sv.counts[i] as u64;
        body_stiffness[b] = body_stiffness[b].max(sv.stiffness[i]);
        body_volume[b] = body_volume[b].min(p.vols[i]);
        groups += (sv.counts[i] as usize).div_ceil(crate::discretization::neighbors::GROUP);
        stable = stable.min(stable_dt(bodies[b].density, &bodies[b].bond, sv.stiffness[i]));
    }
    let n = p.x0.len();
    let lps = if bodies.iter().any(|b| b.bond.model == Model::Lps) { n * 24 } else { 0 }; // m, [P, B]
    let slot = crate::discretization::neighbors::slot_bytes(&sv.coded);
    let mut bytes =
        groups * (crate::discretization::neighbors::GROUP * slot + 1) + (n + 1) * 4 + n * PARTICLE_BYTES + lps;
    if let Some(pairs) = &sv.pairs {
        // with their bond slots (not recorded by a survey) and the work space of a step (s d per pair,
        // the force per member)
        bytes += pairs.bytes() + pairs.len() * (8 + 24) + pairs.members() * 24;
    }
    let contact_stiffness: Vec<f64> =
        (0..bodies.len()).map(|b| auto_contact_stiffness(&bodies[b].bond, body_stiffness[b], body_volume[b])).collect();
    let contact_stable_dt = (0..bodies.len())
        .map(|b| {
            let bp = &bodies[b];
            stable_dt_with_contact(bp.density, &bp.bond, body_stiffness[b], body_volume[b], contact_stiffness[b])
        })
        .collect();
    let plate_moduli = layers
        .iter()
        .zip(bodies)
        .map(|(&n, b)| thin::corrected_moduli(b.bond.horizon / b.bond.spacing, n, b.surface_correction, b.thin))
        .collect();
    Ok(ModelSurvey {
        body_bonds,
        body_stiffness,
        body_volume,
        contact_stiffness,
        contact_stable_dt,
        layers,
        plate_moduli,
        critical_stretch: bodies.iter().map(|b| b.bond.failure.s0).collect(),
        stable_dt: stable,
        bytes,
    })
}

/// Bytes of per-particle state: position+weight, reference position, velocity, force, volume,
/// surface factor, body id.
const PARTICLE_BYTES: usize = 32 + 24 + 24 + 24 + 8 + 8 + 2;

/// How many steps pass between instability checks inside `advance`.
const CHECK_EVERY: u64 = 32;

impl Simulation {
    /// Build from points in any order; `body[i]` indexes `bodies`.
    pub fn new(points: &[[f64; 3]], volumes: &[f64], body: &[u16], bodies: &[BodyParams]) -> Result<Self, Error> {
        let n = points.len();
        if volumes.len() != n || body.len() != n {
            return Err(Error::invalid("bodies", "points, volumes and body ids differ in length"));
        }
        if n == 0 {
            return Err(Error::invalid("bodies", "the model has no particles"));
        }
        if n > u32::MAX as usize {
            return Err(Error::invalid("bodies", "more than 2^32 particles"));
        }
        if let Some(&b) = body.iter().find(|&&b| b as usize >= bodies.len()) {
            return Err(Error::invalid("bodies", format!("body id {b} has no parameters")));
        }
        let prep = prepare(points, volumes, body, bodies);
        let bodies = &strength_for_layers(bodies, &body_layers(&prep, bodies, |b| b.flexural))?;
        let mut sv = families0(&prep, bodies)?;
        let bending = sv.pairs.take();
        let Prepared { order, x0, vols, body, body_ranges, ranges } = prep;
        let fam = Families::build(&x0, &sv.counts, &sv.coded, &ranges);
        let bending = bending.map(|b| b.with_slots(&fam)).transpose().map_err(|r| Error::invalid("bodies", r))?;
        let body_bonds = body_ranges.iter().map(|r| sv.counts[r.clone()].iter().map(|&c| c as u64).sum()).collect();
        let stable = (0..n)
            .map(|i| {
                let b = &bodies[body[i] as usize];
                stable_dt(b.density, &b.bond, sv.stiffness[i])
            })
            .fold(f64::INFINITY, f64::min);
        let cur: Vec<Rec> =
            x0.iter().zip(&vols).zip(&sv.root_lambda).map(|((p, &v), &r)| Rec([p[0], p[1], p[2], v * r])).collect();
        let mut body_stiffness = vec![0.0f64; bodies.len()];
        let mut body_volume = vec![f64::INFINITY; bodies.len()];
        for i in 0..n {
            let b = body[i] as usize;
            body_stiffness[b] = body_stiffness[b].max(sv.stiffness[i]);
            body_volume[b] = body_volume[b].min(vols[i]);
        }
        let inv_rho = bodies.iter().map(|b| 1.0 / b.density).collect();
        let h = bodies.iter().map(|b| b.bond.spacing).fold(f64::INFINITY, f64::min);
        let params: Vec<BondParams> = bodies.iter().map(|b| b.bond).collect();
        let intact = params.iter().map(|p| BondParams { failure: material::failure::Criterion::NEVER, ..*p }).collect();
        let contact_radius = params.iter().map(|p| 0.5 * p.spacing).collect();
        let has_lps = params.iter().any(|p| p.model == Model::Lps);
        let lps_m = if has_lps { lps::weighted_volume(&vols, &fam, &body, &params) } else { vec![0.0; n] };
        let lps_pb = if has_lps { vec![[0.0; 2]; n] } else { Vec::new() };
        let outer_layers = if surface_failure::any(&params) {
            Some(surface_failure::Faces::build(&x0, &body_ranges, &params).map_err(|r| Error::invalid("bodies", r))?)
        } else {
            None
        };
        Ok(Simulation {
            cur,
            vol: vols,
            root_lambda: sv.root_lambda,
            x0,
            vel: vec![[0.0; 3]; n],
            force: vec![[0.0; 3]; n],
            body,
            params,
            intact,
            lps_m,
            lps_pb,
            bodies: bodies.to_vec(),
            body_ranges,
            body_bonds,
            fam,
            bending,
            outer_layers,
            faces: FaceBonds::default(),
            face_held: Vec::new(),
            faces_stale: false,
            order,
            constraints: Vec::new(),
            loads: Vec::new(),
            buoyancy: Vec::new(),
            gravity: [0.0; 3],
            water: None,
            inv_rho_particle: Vec::new(),
            dt: 0.0,
            step: 0,
            stable_dt: stable,
            speed_limit: f64::INFINITY,
            inv_rho,
            initialised: false,
            contact: StructureContact::new(SKIN_SPACINGS * h),
            short_range: None,
            interfaces: Vec::new(),
            body_stiffness,
            body_volume,
            contact_radius,
            body_density: bodies.iter().map(|b| b.density).collect(),
            alive_before: Vec::new(),
            loading: Vec::new(),
            contact_seconds: 0.0,
            solver: SolverSpec::default(),
            relaxed: Relaxed::default(),
            hold_bonds: false,
            free: Vec::new(),
            noise: None,
            load_sum: [0.0; 2],
        })
    }

    pub fn len(&self) -> usize {
        self.cur.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cur.is_empty()
    }

    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// The body bonds' forces alone, none breaking, into `force` (relaxation.rs `reference_noise`).
    pub(crate) fn held_bond_forces(&mut self) {
        let lps = if self.lps_pb.is_empty() {
            None
        } else {
            lps::dilatation(&self.cur, &self.fam, &self.body, &self.intact, &self.lps_m, &mut self.lps_pb);
            Some(self.lps_pb.as_slice())
        };
        material::forces(&self.cur, &self.root_lambda, lps, &mut self.fam, &self.body, &self.intact, &mut self.force);
        self.add_bending();
        self.add_faces();
    }

    /// The `at_face` boundaries' extra bond forces (face_clamp.rs), after the bonds'.
    fn add_faces(&mut self) {
        if !self.faces.is_empty() {
            let v = FaceView {
                cur: &self.cur,
                scale: &self.root_lambda,
                fam: &self.fam,
                params: &self.params,
                body: &self.body,
            };
            self.faces.add_forces(v, &mut self.force);
        }
    }

    /// What the face bonds' passes read (face_clamp.rs).
    pub(crate) fn face_view(&self) -> FaceView<'_> {
        FaceView { cur: &self.cur, scale: &self.root_lambda, fam: &self.fam, params: &self.params, body: &self.body }
    }

    /// The bending pairs' forces (bending_pairs.rs), added after the bonds' (which write `force`).
    fn add_bending(&mut self) {
        if let Some(b) = &mut self.bending {
            b.add_forces(&self.cur, &self.x0, &self.vol, &self.fam.alive, &mut self.force);
        }
    }

    pub(crate) fn compute_forces(&mut self, t: f64) {
        let lps = if self.lps_pb.is_empty() {
            None
        } else {
            lps::dilatation(&self.cur, &self.fam, &self.body, &self.params, &self.lps_m, &mut self.lps_pb);
            Some(self.lps_pb.as_slice())
        };
        let rated = crushing::any(&self.params);
        let confined = confinement::any(&self.params);
        let at_face = self.outer_layers.is_some();
        if rated || confined || at_face {
            self.alive_before.clone_from(&self.fam.alive);
        }
        if rated {
            if self.loading.len() != self.len() {
                self.loading = vec![f64::INFINITY; self.len()];
            }
            let (x0, cur, vol) = (&self.x0, &self.cur, &self.vol);
            crushing::record_loading(x0, cur, vol, &self.fam, &self.body, &self.params, t, self.dt, &mut self.loading);
        }
        let params = if self.hold_bonds { &self.intact } else { &self.params };
        material::forces(&self.cur, &self.root_lambda, lps, &mut self.fam, &self.body, params, &mut self.force);
        if rated {
            let (x0, cur, vol, start) = (&self.x0, &self.cur, &self.vol, &self.loading);
            crushing::hold(x0, cur, vol, t, start, &mut self.fam, &self.body, &self.params, &self.alive_before);
        }
        if confined && !self.hold_bonds {
            confinement::hold(
                &self.x0,
                &self.cur,
                &self.vol,
                &mut self.fam,
                &self.body,
                &self.params,
                &self.alive_before,
            );
        }
        if let (Some(faces), false) = (&self.outer_layers, self.hold_bonds) {
            surface_failure::hold(
                &self.x0,
                &self.cur,
                faces,
                &mut self.fam,
                &self.body,
                &self.params,
                &self.alive_before,
            );
        }
        self.add_bending(); // with the alive bits a rate law has kept
        self.add_faces();
        // a relaxation's velocities are fictitious and its step a load step: no look-ahead there
        let relaxing = self.solver.kind == SolverKind::DynamicRelaxation;
        let dt_ahead = if relaxing { 0.0 } else { self.dt };
        for itf in &mut self.interfaces {
            itf.add_forces(&self.cur, &self.vel, dt_ahead, self.hold_bonds, &mut self.force);
        }
        for load in &self.loads {
            let b = load.density_at(t);
            for &i in &load.indices {
                let f = &mut self.force[i as usize];
                for k in 0..3 {
                    f[k] += b[k];
                }
            }
        }
        for b in &self.buoyancy {
            let cur = &self.cur;
            b.add(|i| cur[i][2], &self.x0, &mut self.force);
        }
        if self.gravity != [0.0; 3] {
            gravity::add(self.gravity, &self.body_ranges, &self.body_density, &mut self.force);
        }
        if let Some(w) = &self.water {
            w.add(&self.cur, &self.vel, &self.fam, &mut self.force);
        }
        self.set_inertia();
        for c in &mut self.constraints {
            c.add_spring(&self.cur, &self.x0, &self.vel, &self.vol, &mut self.force);
        }
        let t0 = std::time::Instant::now();
        if let Some(sr) = &mut self.short_range {
            sr.apply(&self.cur, &self.vel, &self.x0, &self.vol, &self.body, &self.fam, &mut self.force);
        }
        let mut spent = t0.elapsed().as_secs_f64();
        let (v, a) = (self.solver.viscous_damping, self.solver.local_damping);
        if v > 0.0 || a > 0.0 {
            if self.free.len() != self.len() {
                self.free = self.free_components();
            }
            damping::add(v, a, &self.body_density, &self.body, &self.free, &self.vel, &mut self.force);
        }
        let t0 = std::time::Instant::now();
        // structures last: friction and the constraint contact see every other force
        if !self.contact.is_empty() {
            let view = ParticleView {
                cur: &self.cur,
                vel: &self.vel,
                vol: &self.vol,
                body: &self.body,
                radius: &self.contact_radius,
                density: &self.body_density,
            };
            self.contact.apply(&view, t, self.dt, self.step, &mut self.force);
        }
        spent += t0.elapsed().as_secs_f64();
        if !self.contact.is_empty() || self.short_range.is_some() {
            self.contact_seconds += spent;
        }
    }

    /// The added mass of water at the current positions (water.rs), where the water has any.
    pub(crate) fn set_inertia(&mut self) {
        if let (Some(w), false) = (&self.water, self.inv_rho_particle.is_empty()) {
            w.set_inertia(&self.cur, &mut self.inv_rho_particle);
        }
    }

    /// Stable step of a particle of `body` that also carries a spring of `k` N/m⁴ (a force density
    /// per displacement): `sqrt(2ρ/(c Σ β V_j/|ξ| + k))`.
    pub(crate) fn spring_stable_dt(&self, body: usize, k: f64) -> f64 {
        let denom = self.params[body].c * self.body_stiffness[body] + k;
        (2.0 * self.bodies[body].density / denom).sqrt()
    }

    /// The default penalty stiffness per particle (N/m) of each body (case-format.md
    /// `contact_stiffness = "auto"`): a share of the particle's own bond stiffness.
    pub fn auto_contact_stiffness(&self) -> Vec<f64> {
        self.params
            .iter()
            .zip(&self.body_stiffness)
            .zip(&self.body_volume)
            .map(|((p, &s), &v)| auto_contact_stiffness(p, s, v))
            .collect()
    }

    /// Add a structure; the stable step shrinks to account for its penalty springs
    /// (`Δt < sqrt(2 ρ / (c Σ β V_j/|ξ| + k/V))`, docs/physics.md §3 with the contact spring added).
    /// Fails if particles start inside it, or pressed into it (`StartOverlap::refusal`).
    pub fn add_structure(&mut self, s: Structure) -> Result<usize, Error> {
        if s.stiffness.len() != self.bodies.len() {
            return Err(Error::invalid(&s.spec.key, "one contact stiffness per body is needed"));
        }
        for (b, (&k, bp)) in s.stiffness.iter().zip(&self.bodies).enumerate() {
            // a constraint has no spring to bound the step (contact/structure.rs)
            if self.body_ranges[b].is_empty() || s.spec.constraint {
                continue;
            }
            let dt = stable_dt_with_contact(bp.density, &bp.bond, self.body_stiffness[b], self.body_volume[b], k);
            self.stable_dt = self.stable_dt.min(dt);
        }
        let (name, key) = (s.spec.name.clone(), format!("{}.shape", s.spec.key));
        self.contact.push(s);
        let k = self.contact.structures.len() - 1;
        let (cur, n) = (&self.cur, self.cur.len());
        let radius = |i: usize| self.contact_radius[self.body[i] as usize];
        let meet =
            self.contact.structures[k].start_overlap(self.time(), n, |i| [cur[i][0], cur[i][1], cur[i][2]], radius);
        if let Some(why) = meet.refusal(&name, &self.x0) {
            self.contact.structures.pop();
            self.contact.resultant.pop();
            return Err(Error::invalid(key, why));
        }
        self.initialised = false;
        Ok(k)
    }

    /// Bond two bodies across their shared surface (docs/physics.md §7); the stable step shrinks to what
    /// the interface particles allow (their body bonds, at the body's largest stiffness sum, plus the
    /// interface bonds).
    pub fn add_interface(&mut self, spec: &InterfaceSpec) -> Result<Calibration, Error> {
        for &b in &spec.bodies {
            if b as usize >= self.bodies.len() {
                return Err(Error::invalid(&spec.key, format!("interface {:?}: no body {b}", spec.name)));
            }
        }
        if self.interfaces.iter().any(|i| i.bodies.contains(&spec.bodies[0]) && i.bodies.contains(&spec.bodies[1])) {
            return Err(Error::invalid(
                &spec.key,
                format!("interface {:?}: these two bodies already have an interface", spec.name),
            ));
        }
        let side = |b: u16| {
            let p = &self.params[b as usize];
            Side { c: p.c, horizon: p.horizon, spacing: p.spacing }
        };
        let itf = Interface::build(
            spec,
            &self.x0,
            &self.vol,
            &self.body_ranges,
            [side(spec.bodies[0]), side(spec.bodies[1])],
        )?;
        for i in itf.particles() {
            let b = self.body[i] as usize;
            let (bp, p) = (&self.bodies[b], &self.params[b]);
            let denom = p.c * self.body_stiffness[b]
                + self.interfaces.iter().map(|o| o.stiffness(i)).sum::<f64>()
                + itf.stiffness(i);
            self.stable_dt = self.stable_dt.min((2.0 * bp.density / denom).sqrt());
        }
        let cal = itf.calibration.clone();
        self.interfaces.push(itf);
        self.initialised = false;
        Ok(cal)
    }

    /// Switch on short-range repulsion with `c_S = factor · c` and contact distance
    /// `d = min(reference_factor |x_j − x_i|, 1.35 (r_i + r_j))` across bodies (docs/physics.md §4: 0.9,
    /// kept within a body).
    pub fn enable_short_range(&mut self, factor: f64, reference_factor: f64) {
        let stiffness = self.params.iter().map(|p| factor * p.c / p.horizon).collect();
        let radius = self.params.iter().map(|p| 0.5 * p.spacing).collect();
        let h = self.params.iter().map(|p| p.spacing).fold(f64::INFINITY, f64::min);
        let horizon: Vec<f64> = self.params.iter().map(|p| p.horizon).collect();
        self.short_range =
            Some(ShortRange::new(stiffness, radius, &horizon, reference_factor, SHORT_RANGE_SKIN_SPACINGS * h));
        self.initialised = false;
    }

    /// Forget derived contact lists (after the state was replaced).
    pub fn invalidate_contact(&mut self) {
        self.contact.invalidate();
        if let Some(sr) = &mut self.short_range {
            sr.invalidate();
        }
    }

    fn initialise(&mut self) {
        self.settle_faces();
        if !self.initialised {
            let t = self.time();
            for c in &self.constraints {
                c.set_velocity(t, &mut self.vel);
            }
            self.compute_forces(t);
            self.initialised = true;
        }
    }

    /// Advance `steps` velocity-Verlet steps of `self.dt`.
    pub fn advance(&mut self, steps: u64) -> Result<(), Error> {
        if !(self.dt > 0.0) {
            return Err(Error::invalid("time.dt", "time step not set"));
        }
        if self.solver.kind == SolverKind::DynamicRelaxation {
            return self.relax(steps);
        }
        self.initialise();
        let dt = self.dt;
        for s in 0..steps {
            let t = self.time();
            let (body, inv_rho, per) = (&self.body, &self.inv_rho, &self.inv_rho_particle);
            let inv_rho_of = |i: usize| if per.is_empty() { inv_rho[body[i] as usize] } else { per[i] };
            self.cur
                .par_iter_mut()
                .zip(&mut self.vel)
                .zip(&self.force)
                .enumerate()
                .with_min_len(1024)
                .for_each(|(i, ((c, v), f))| kick_drift(c, v, f, inv_rho_of(i), dt));
            for c in &mut self.constraints {
                c.drift(t + 0.5 * dt, dt, &self.x0, &mut self.cur, &mut self.vel);
            }
            self.step += 1;
            let t1 = self.time();
            self.compute_forces(t1);
            self.contact.accumulate(dt);
            let (body, inv_rho, per) = (&self.body, &self.inv_rho, &self.inv_rho_particle);
            let inv_rho_of = |i: usize| if per.is_empty() { inv_rho[body[i] as usize] } else { per[i] };
            self.vel
                .par_iter_mut()
                .zip(&self.force)
                .enumerate()
                .with_min_len(1024)
                .for_each(|(i, (v, f))| kick(v, f, inv_rho_of(i), dt));
            for c in &self.constraints {
                c.set_velocity(t1, &mut self.vel);
            }
            // a penetration stops the run at its own step (the state kept is the one it names)
            if (s + 1) % CHECK_EVERY == 0 || s + 1 == steps || self.contact.penetration.is_some() {
                self.check_stability()?;
            }
        }
        Ok(())
    }

    /// The first particle (in sorted order) with a non-finite or runaway velocity, as an error.
    pub fn check_stability(&self) -> Result<(), Error> {
        if let Some(p) = &self.contact.penetration {
            let b = self.body[p.particle] as usize;
            return Err(Error::Penetration {
                step: p.step,
                time: p.step as f64 * self.dt,
                particle: self.order[p.particle] as usize,
                position: self.x0[p.particle],
                structure: self.contact.structures[p.structure].spec.name.clone(),
                depth: p.depth,
                radius: 0.5 * self.params[b].spacing,
            });
        }
        let lim2 = self.speed_limit * self.speed_limit;
        let bad = self.vel.par_iter().zip(&self.cur).position_first(|(v, c)| {
            let v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            !(v2 <= lim2) || !c[0].is_finite() || !c[1].is_finite() || !c[2].is_finite()
        });
        match bad {
            None => Ok(()),
            Some(i) => {
                let v = self.vel[i];
                Err(Error::Unstable {
                    step: self.step,
                    time: self.time(),
                    particle: self.order[i] as usize,
                    position: self.x0[i],
                    speed: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                })
            }
        }
    }

    pub fn params(&self) -> &[BondParams] {
        &self.params
    }

    /// Bytes held by the model's arrays.
    pub fn bytes(&self) -> usize {
        let n = self.cur.capacity();
        self.fam.bytes()
            + n * PARTICLE_BYTES
            + self.lps_m.capacity() * 8
            + self.lps_pb.capacity() * 16
            + self.contact.bytes()
            + self.short_range.as_ref().map_or(0, |s| s.bytes())
            + self.interfaces.iter().map(|i| i.bytes()).sum::<usize>()
            + self.bending.as_ref().map_or(0, |b| b.bytes())
            + self.faces.bytes()
            + self.face_held.capacity()
    }
}
