//! Compressive strength that rises with strain rate (docs/theory.md §15): a bond breaks in
//! compression at `s < −σ_c(ε̇)/E`, with the rate law `σ_c(ε̇) = σ_0 (ε̇/ε̇_0)^m` (Jones 1997 for ice)
//! held to its range `[ε̇_lo, ε̇_hi]`. `ε̇` is the mean rate at which the material has been loaded:
//! the compressive principal strain of the two ends' families (Green–Lagrange, so a rotation adds
//! none) over the time since each end was first compressed, `(c_i + c_j)/(T_i + T_j)`. A test at a
//! constant rate gives that rate, and the lattice's ringing, which averages out in a strain, does
//! not bias it (a rate taken at the moment samples the ringing's slowest moments; one accumulated
//! from instantaneous principal rates is biased up by it).

//! The kernels test every bond against the lowest strength the law gives (their `s0c`); this pass
//! then restores, in the same step, the bonds they broke in compression that the law still holds at
//! their rate. A bond's stretch and rate are the same from both ends, so both ends decide alike.

use super::BondParams;
use crate::discretization::gradient::green_lagrange;
use crate::discretization::neighbors::{restore_broken, Families, BLOCK};
use crate::discretization::record::Rec;
use rayon::prelude::*;

/// `σ_c(ε̇)/E` as a compressive critical stretch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateLaw {
    /// `σ_0/E` at the reference rate.
    pub stretch: f64,
    /// `m`.
    pub exponent: f64,
    /// `ε̇_0`, 1/s.
    pub reference: f64,
    /// The rates beyond which the law is held at its end values, 1/s.
    pub lowest: f64,
    pub highest: f64,
}

impl RateLaw {
    /// The compressive critical stretch at a shortening rate `rate` (1/s).
    #[inline]
    pub fn stretch_at(&self, rate: f64) -> f64 {
        self.stretch * (rate.clamp(self.lowest, self.highest) / self.reference).powf(self.exponent)
    }

    /// The least of them, which the kernels test against.
    pub fn least(&self) -> f64 {
        self.stretch_at(self.lowest).min(self.stretch_at(self.highest))
    }
}

/// Whether any body has a rate law (then `hold` runs after each force pass).
pub fn any(params: &[BondParams]) -> bool {
    params.iter().any(|p| p.failure.rate.is_some())
}

/// The compressive principal strain of particle i, `−λ_min(½(FᵀF − I))` (0 where it has no family
/// gradient, negative where it is stretched every way).
fn compression(i: usize, x0: &[[f64; 3]], cur: &[Rec], vol: &[f64], fam: &Families, alive: &[u8]) -> f64 {
    green_lagrange(i, x0, cur, vol, fam, alive).map_or(0.0, |e| -least_eigenvalue(e))
}

/// The least eigenvalue of a symmetric 3 × 3 matrix (the closed form).
fn least_eigenvalue(d: [[f64; 3]; 3]) -> f64 {
    let q = (d[0][0] + d[1][1] + d[2][2]) / 3.0;
    let off = d[0][1].powi(2) + d[0][2].powi(2) + d[1][2].powi(2);
    let p2 = (d[0][0] - q).powi(2) + (d[1][1] - q).powi(2) + (d[2][2] - q).powi(2) + 2.0 * off;
    if !(p2 > 1e-30 * q * q) {
        return q; // isotropic
    }
    let p = (p2 / 6.0).sqrt();
    let b = |a: usize, c: usize| (d[a][c] - if a == c { q } else { 0.0 }) / p;
    let det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
        + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    // the least of q + 2p cos(φ + 2πk/3)
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

/// A particle's compression counts as loading once it passes this share of its law's least
/// critical stretch (below, the clock has not started).
const START: f64 = 0.01;

/// Start the clock `T` of each rate-law particle not yet loaded whose compression passes `START`
/// of the law's least stretch: `start[i] = t − dt`, the compression having come within the step
/// (infinite until then; a clock started at `t` would read 0 and give the slowest rate to the
/// fastest loading).
#[allow(clippy::too_many_arguments)]
pub fn record_loading(
    x0: &[[f64; 3]],
    cur: &[Rec],
    vol: &[f64],
    fam: &Families,
    body: &[u16],
    params: &[BondParams],
    t: f64,
    dt: f64,
    start: &mut [f64],
) {
    start.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, t0)| {
        let Some(law) = params[body[i] as usize].failure.rate else { return };
        if t0.is_infinite() && compression(i, x0, cur, vol, fam, &fam.alive) > START * law.least() {
            *t0 = t - dt;
        }
    });
}

/// Restore the bonds that broke in compression since `before` (the alive bits before the force
/// pass) but that their body's rate law holds at the bond's mean loading rate
/// `(c_i + c_j)/((t − t0_i) + (t − t0_j))` (`compression`, `record_loading`; the law's lowest rate
/// while neither end has been loaded).
#[allow(clippy::too_many_arguments)]
pub fn hold(
    x0: &[[f64; 3]],
    cur: &[Rec],
    vol: &[f64],
    t: f64,
    start: &[f64],
    fam: &mut Families,
    body: &[u16],
    params: &[BondParams],
    before: &[u8],
) {
    // nothing broke in this step: nothing to look at (groups compare eight bonds at a time)
    if before == &fam.alive[..] {
        return;
    }
    let n = cur.len();
    // each loaded rate-law particle's compression, once (with the bonds as they were before the pass)
    let c: Vec<f64> = {
        let fam = &*fam;
        (0..n)
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|i| {
                let rated = params[body[i] as usize].failure.rate.is_some();
                if rated && start[i].is_finite() {
                    compression(i, x0, cur, vol, fam, before)
                } else {
                    0.0
                }
            })
            .collect()
    };
    let rated = |i: usize| params[body[i] as usize].failure.rate.is_some();
    restore_broken(fam, cur, before, rated, |i, j, r, l| {
        let Some(law) = params[body[i] as usize].failure.rate else { return false };
        if r >= l {
            return false; // broken in tension: final
        }
        let time = [i, j].iter().map(|&k| if start[k].is_finite() { t - start[k] } else { 0.0 }).sum::<f64>();
        let rate = if time > 0.0 { (c[i] + c[j]) / time } else { law.lowest };
        r - l >= -law.stretch_at(rate) * l
    });
}

#[cfg(test)]
mod tests {
    use super::{least_eigenvalue, RateLaw};

    #[test]
    fn least_eigenvalue_closed_form() {
        assert!((least_eigenvalue([[2.5, 0.0, 0.0], [0.0, 2.5, 0.0], [0.0, 0.0, -10.0]]) + 10.0).abs() < 1e-12);
        // a shear of 4 has eigenvalues ±4 and 0
        assert!((least_eigenvalue([[0.0, 4.0, 0.0], [4.0, 0.0, 0.0], [0.0, 0.0, 0.0]]) + 4.0).abs() < 1e-12);
        assert!((least_eigenvalue([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]]) - 1.0).abs() < 1e-12);
        assert!((least_eigenvalue([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]) + 1.0).abs() < 1e-12);
        // a general one against its characteristic polynomial
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let l = least_eigenvalue(m);
        let det = |a: [[f64; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let shifted =
            [[m[0][0] - l, m[0][1], m[0][2]], [m[1][0], m[1][1] - l, m[1][2]], [m[2][0], m[2][1], m[2][2] - l]];
        assert!(det(shifted).abs() < 1e-12 && l < 2.0, "{l}");
    }

    #[test]
    fn law_and_its_range() {
        // Jones (1997), fresh-water ice: σ = 8.9 MPa ε̇^0.15; at E = 9 GPa σ_0/E ≈ 9.9e-4
        let law = RateLaw { stretch: 8.9e6 / 9e9, exponent: 0.15, reference: 1.0, lowest: 0.1, highest: 10.0 };
        assert!((law.stretch_at(1.0) * 9e9 - 8.9e6).abs() < 1e-3);
        assert!((law.stretch_at(10.0) * 9e9 / 1e6 - 8.9 * 10f64.powf(0.15)).abs() < 1e-9);
        // held at the ends of the range, and the least at the lowest rate
        assert_eq!(law.stretch_at(1e3), law.stretch_at(10.0));
        assert_eq!(law.stretch_at(-5.0), law.stretch_at(0.1));
        assert_eq!(law.least(), law.stretch_at(0.1));
        let falling = RateLaw { exponent: -0.1, ..law };
        assert_eq!(falling.least(), falling.stretch_at(10.0));
    }
}
