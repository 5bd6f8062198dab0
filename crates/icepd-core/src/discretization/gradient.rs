//! The family deformation gradient and strain of a particle (docs/theory.md §15, §17): what the
//! crushing rate law and the frames' strain field read.

use crate::discretization::neighbors::{Families, GROUP};
use crate::discretization::record::Rec;

/// The deformation gradient of particle i's family, `F = (Σ V_j (y_j − y_i) ⊗ ξ_ij) K⁻¹` with the
/// shape tensor `K = Σ V_j ξ_ij ⊗ ξ_ij`, over its bonds intact in `alive` (the material it is still
/// part of); none where they span no volume (a single layer, a chain, a loose fragment).
pub fn deformation_gradient(
    i: usize,
    x0: &[[f64; 3]],
    cur: &[Rec],
    vol: &[f64],
    fam: &Families,
    alive: &[u8],
) -> Option<[[f64; 3]; 3]> {
    let (mut f, mut k) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    for g in fam.groups(i) {
        let m = alive[g];
        for lane in (0..GROUP).filter(|lane| m >> lane & 1 == 1) {
            let j = fam.nbr[g * GROUP + lane] as usize;
            let xi = [x0[j][0] - x0[i][0], x0[j][1] - x0[i][1], x0[j][2] - x0[i][2]];
            let y = [cur[j][0] - cur[i][0], cur[j][1] - cur[i][1], cur[j][2] - cur[i][2]];
            for a in 0..3 {
                for b in 0..3 {
                    f[a][b] += vol[j] * y[a] * xi[b];
                    k[a][b] += vol[j] * xi[a] * xi[b];
                }
            }
        }
    }
    let inv = inverse(k)?;
    let mut out = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            out[a][b] = (0..3).map(|c| f[a][c] * inv[c][b]).sum();
        }
    }
    Some(out)
}

/// The Green–Lagrange strain `½(FᵀF − I)` of particle i's family (`deformation_gradient`).
pub fn green_lagrange(
    i: usize,
    x0: &[[f64; 3]],
    cur: &[Rec],
    vol: &[f64],
    fam: &Families,
    alive: &[u8],
) -> Option<[[f64; 3]; 3]> {
    let f = deformation_gradient(i, x0, cur, vol, fam, alive)?;
    let mut e = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            e[a][b] = 0.5 * ((0..3).map(|c| f[c][a] * f[c][b]).sum::<f64>() - (a == b) as u8 as f64);
        }
    }
    Some(e)
}

/// The inverse of a symmetric positive semi-definite 3 × 3 matrix; none if (nearly) singular.
fn inverse(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |r: usize, s: usize| {
        let (r1, r2, s1, s2) = ((r + 1) % 3, (r + 2) % 3, (s + 1) % 3, (s + 2) % 3);
        m[r1][s1] * m[r2][s2] - m[r1][s2] * m[r2][s1]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    let trace = m[0][0] + m[1][1] + m[2][2];
    if !(det > 1e-9 * (trace / 3.0).powi(3)) {
        return None;
    }
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for s in 0..3 {
            out[s][r] = c(r, s) / det;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::inverse;

    #[test]
    fn inverse_of_a_shape_tensor() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let inv = inverse(m).unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let p: f64 = (0..3).map(|c| m[a][c] * inv[c][b]).sum();
                assert!((p - (a == b) as u8 as f64).abs() < 1e-14, "{a}{b}: {p}");
            }
        }
        // a single layer's shape tensor (no z extent) has none
        assert!(inverse([[2.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 0.0]]).is_none());
    }
}
