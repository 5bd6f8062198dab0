//! Material models: one file per formulation, and the force evaluation that dispatches to them.
//! Rows use the AVX-512 kernels (`avx512/`) where the processor has them, else the AVX2 ones
//! (`avx2/`) where it has those, else the portable ones (`pmb.rs`, `lps.rs`).

#[cfg(target_arch = "x86_64")]
pub mod avx2;
#[cfg(target_arch = "x86_64")]
pub mod avx512;
pub mod bending_pairs;
pub mod calibrate;
pub mod confinement;
pub mod crushing;
pub mod failure;
pub mod lps;
pub mod pmb;
pub mod surface_failure;

use crate::discretization::neighbors::{alive_blocks, BondLengths, Families, BLOCK};
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// The material model of a body (`model = "pmb" | "lps"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// Bond-based prototype microelastic brittle (docs/physics.md §2).
    Pmb,
    /// Ordinary state-based linear peridynamic solid (docs/physics.md §5).
    Lps,
}

/// Per-body constants the force kernels need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondParams {
    pub model: Model,
    /// PMB micromodulus (also the stable-step stiffness of an LPS body, integrate.rs).
    pub c: f64,
    /// LPS bulk and shear moduli.
    pub bulk: f64,
    pub shear: f64,
    /// LPS influence function: false ω = 1, true ω = δ/|ξ|.
    pub inverse_length: bool,
    pub horizon: f64,
    pub spacing: f64,
    /// When a bond breaks (failure.rs).
    pub failure: failure::Criterion,
}

/// The read-only inputs of one force evaluation.
pub struct Inputs<'a> {
    /// `[x, y, z, V sqrt(λ)]` per particle.
    pub cur: &'a [Rec],
    /// `sqrt(λ_i)` per particle, applied to the row sum (surface.rs).
    pub scale: &'a [f64],
    /// LPS per-particle factors `[θ(3K − 5G)/m, 15G/m]` of this step (lps.rs), if any body is LPS.
    pub lps: Option<&'a [[f64; 2]]>,
    pub group_start: &'a [u32],
    pub nbr: &'a [u32],
    pub lengths: BondLengths<'a>,
    pub body: &'a [u16],
    pub params: &'a [BondParams],
}

/// Internal force density of every particle (docs/physics.md §1–2), writing `force[i]`; bonds whose
/// stretch passes a critical value still act in this call and are dead from the next call on.
/// Each particle sums its own row in a fixed order, so results do not depend on the thread count.
/// Uses the widest kernel the processor has (detected at run time, `Kernel::detect`).
pub fn forces(
    cur: &[Rec],
    scale: &[f64],
    lps: Option<&[[f64; 2]]>,
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    force: &mut [[f64; 3]],
) {
    forces_with(cur, scale, lps, fam, body, params, force, Kernel::detect())
}

/// Which implementation of the row kernels to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Portable,
    /// AVX2 and FMA (`avx2/`).
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Kernel {
    /// The widest kernel this processor runs; `ICEPD_KERNEL=portable` or `avx2` asks for a narrower
    /// one (to compare them; `ICEPD_PORTABLE` set also means portable). Found once per process.
    pub fn detect() -> Kernel {
        static CHOSEN: std::sync::OnceLock<Kernel> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            let asked = std::env::var("ICEPD_KERNEL").ok();
            if std::env::var_os("ICEPD_PORTABLE").is_some() || asked.as_deref() == Some("portable") {
                return Kernel::Portable;
            }
            let avail = Kernel::available();
            #[cfg(target_arch = "x86_64")]
            if asked.as_deref() == Some("avx2") && avail.contains(&Kernel::Avx2) {
                return Kernel::Avx2;
            }
            *avail.last().unwrap()
        })
    }

    /// The kernels this processor runs, narrowest first.
    pub fn available() -> Vec<Kernel> {
        #[allow(unused_mut)]
        let mut v = vec![Kernel::Portable];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
                v.push(Kernel::Avx2);
            }
            if std::is_x86_feature_detected!("avx512f") {
                v.push(Kernel::Avx512);
            }
        }
        v
    }

    /// The name `icepd bench` and `performance.md` report.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Portable => "portable",
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => "avx2",
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => "avx512",
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub fn forces_with(
    cur: &[Rec],
    scale: &[f64],
    lps: Option<&[[f64; 2]]>,
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    force: &mut [[f64; 3]],
    kernel: Kernel,
) {
    let inp = Inputs {
        cur,
        scale,
        lps,
        group_start: &fam.group_start,
        nbr: &fam.nbr,
        // field by field: the alive bits are borrowed apart
        lengths: BondLengths { class: &fam.class, table: &fam.lengths, len: &fam.len },
        body,
        params,
    };
    let alive_blocks = alive_blocks(&mut fam.alive, inp.group_start);
    alive_blocks.into_par_iter().zip(force.par_chunks_mut(BLOCK)).enumerate().for_each(|(blk, (alive, fblk))| {
        match kernel {
            Kernel::Portable if lps_block(&inp, blk) => lps::block_portable(&inp, blk * BLOCK, alive, fblk),
            Kernel::Portable => pmb::block_portable(&inp, blk * BLOCK, alive, fblk),
            #[cfg(target_arch = "x86_64")]
            // SAFETY (both): Avx2 is only chosen when the processor reports avx2 and fma.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 if lps_block(&inp, blk) => unsafe { avx2::lps::block_avx2(&inp, blk * BLOCK, alive, fblk) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { avx2::pmb::block_avx2(&inp, blk * BLOCK, alive, fblk) },
            // SAFETY (both): Avx512 is only chosen when the processor reports avx512f.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 if lps_block(&inp, blk) => unsafe {
                avx512::lps::block_avx512(&inp, blk * BLOCK, alive, fblk)
            },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { avx512::pmb::block_avx512(&inp, blk * BLOCK, alive, fblk) },
        }
    });
}

impl Inputs<'_> {
    /// The reference length of the bond in `slot`.
    #[inline(always)]
    pub fn length(&self, slot: usize) -> f64 {
        self.lengths.get(slot)
    }
}

/// Whether a block starts with an LPS particle (bodies are contiguous, so a block that straddles
/// two bodies is handled row by row in `lps::block_portable`, which falls back to PMB rows).
fn lps_block(inp: &Inputs, blk: usize) -> bool {
    let first = blk * BLOCK;
    let last = ((blk + 1) * BLOCK).min(inp.body.len()) - 1;
    inp.lps.is_some()
        && (inp.params[inp.body[first] as usize].model == Model::Lps
            || inp.params[inp.body[last] as usize].model == Model::Lps)
}

/// Calls `f(q, r, l)` for every living bond of particle i: the neighbour's record, the current and
/// the reference bond length (for the scalar observation passes; the kernels inline their own loop).
#[inline]
pub fn each_living_bond(i: usize, cur: &[Rec], fam: &Families, mut f: impl FnMut(&Rec, f64, f64)) {
    each_living_neighbour(i, cur, fam, |_, q, r, l| f(q, r, l))
}

/// As `each_living_bond`, with the neighbour's index first: `f(j, q, r, l)`.
#[inline]
pub fn each_living_neighbour(i: usize, cur: &[Rec], fam: &Families, mut f: impl FnMut(usize, &Rec, f64, f64)) {
    let xi = cur[i];
    for g in fam.groups(i) {
        let a = fam.alive[g];
        for lane in 0..crate::discretization::neighbors::GROUP {
            if a >> lane & 1 == 0 {
                continue;
            }
            let slot = g * crate::discretization::neighbors::GROUP + lane;
            let j = fam.nbr[slot] as usize;
            let q = &cur[j];
            let r = ((q[0] - xi[0]).powi(2) + (q[1] - xi[1]).powi(2) + (q[2] - xi[2]).powi(2)).sqrt();
            f(j, q, r, fam.length(slot));
        }
    }
}

/// Adds `w · ½ d⊗d` to a symmetric tensor stored `[xx, yy, zz, xy, yz, xz]` (the pair-force stress
/// of docs/theory.md §17: a pair force density `w d` along the current bond `d`).
#[inline]
pub(crate) fn add_pair_stress(s: &mut [f64; 6], w: f64, d: [f64; 3]) {
    let h = 0.5 * w;
    s[0] += h * d[0] * d[0];
    s[1] += h * d[1] * d[1];
    s[2] += h * d[2] * d[2];
    s[3] += h * d[0] * d[1];
    s[4] += h * d[1] * d[2];
    s[5] += h * d[0] * d[2];
}

/// The peridynamic stress of every particle (Pa, `[xx, yy, zz, xy, yz, xz]`, docs/theory.md §17),
/// each by its body's model, from the bonds alone (interfaces and contact not included).
pub fn stress(
    cur: &[Rec],
    scale: &[f64],
    fam: &Families,
    body: &[u16],
    params: &[BondParams],
    m: &[f64],
) -> Vec<[f64; 6]> {
    let pb = if params.iter().any(|p| p.model == Model::Lps) {
        let mut pb = vec![[0.0; 2]; cur.len()];
        lps::dilatation_with(cur, fam, body, params, m, &mut pb, Kernel::Portable);
        pb
    } else {
        Vec::new()
    };
    per_particle(body, params, |i, p| match p.model {
        Model::Pmb => pmb::stress_row(i, cur, scale[i], fam, p),
        Model::Lps => lps::stress_row(i, cur, fam, p, &pb),
    })
}

/// `f(i, its body's params)` for every particle, in parallel blocks.
fn per_particle<T: Send>(body: &[u16], params: &[BondParams], f: impl Fn(usize, &BondParams) -> T + Sync) -> Vec<T> {
    (0..body.len()).into_par_iter().with_min_len(BLOCK).map(|i| f(i, &params[body[i] as usize])).collect()
}

/// Strain energy density of every particle (J/m³), each by its body's model.
pub fn energy_density(
    cur: &[Rec],
    scale: &[f64],
    fam: &Families,
    body: &[u16],
    params: &[BondParams],
    m: &[f64],
) -> Vec<f64> {
    per_particle(body, params, |i, p| match p.model {
        Model::Pmb => pmb::energy_row(i, cur, scale[i], fam, p),
        Model::Lps => lps::energy_row(i, cur, fam, p, m[i]),
    })
}
