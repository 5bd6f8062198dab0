//! Damping of explicit runs (docs/theory.md §16b): mass-proportional viscous damping and local
//! non-viscous damping (Cundall 1987), both off by default, on the components no boundary
//! prescribes, before structure contact (which sees them). Neither is in the history's energies:
//! kinetic plus strain energy falls by the work they do.

use rayon::prelude::*;

/// Add `−ρ α v` (viscous, α in 1/s) and then `−a |f_k| sign(v_k)` per component (local) to the
/// force densities of the components `free` marks (bit k: component k is not prescribed, so a
/// boundary's reaction stays the force the body needs); `density[b]` is body `b`'s.
pub fn add(
    viscous: f64,
    local: f64,
    density: &[f64],
    body: &[u16],
    free: &[u8],
    vel: &[[f64; 3]],
    force: &mut [[f64; 3]],
) {
    force.par_iter_mut().zip(vel).enumerate().with_min_len(1024).for_each(|(i, (f, v))| {
        let c = viscous * density[body[i] as usize];
        for k in 0..3 {
            if free[i] & (1 << k) == 0 {
                continue;
            }
            f[k] -= c * v[k];
            if local > 0.0 && v[k] != 0.0 {
                f[k] -= local * f[k].abs() * v[k].signum();
            }
        }
    });
}
