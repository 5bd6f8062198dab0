//! Simple cubic lattice generation (case-format.md "Lattice"): one particle per cell, at the cell
//! centre, of volume spacing³.

use crate::geometry::shape::Shape;

/// Cell centres of the lattice of `spacing` over the shape's bounding box that lie inside the shape.
/// A box holds round((max − min)/spacing) cells per axis; other shapes use their bounding box.
pub fn lattice(shape: &Shape, spacing: f64) -> Vec<[f64; 3]> {
    let (lo, hi) = shape.bounds();
    let n: Vec<usize> = (0..3).map(|k| ((hi[k] - lo[k]) / spacing).round().max(0.0) as usize).collect();
    let is_box = matches!(shape, Shape::Box { .. });
    let mut pts = Vec::with_capacity(if is_box { n[0] * n[1] * n[2] } else { 0 });
    for i in 0..n[0] {
        let x = lo[0] + (i as f64 + 0.5) * spacing;
        for j in 0..n[1] {
            let y = lo[1] + (j as f64 + 0.5) * spacing;
            for k in 0..n[2] {
                let p = [x, y, lo[2] + (k as f64 + 0.5) * spacing];
                if is_box || shape.contains(p) {
                    pts.push(p);
                }
            }
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_counts_follow_rounding() {
        let b = Shape::Box { min: [0.0; 3], max: [0.70, 0.07, 0.07] };
        let p = lattice(&b, 0.005);
        assert_eq!(p.len(), 140 * 14 * 14);
        assert!((p[0][0] - 0.0025).abs() < 1e-15);
    }

    #[test]
    fn sphere_volume_converges() {
        let r = 0.01;
        let dx = 0.0005;
        let p = lattice(&Shape::Sphere { center: [0.0; 3], radius: r }, dx);
        let vol = p.len() as f64 * dx * dx * dx;
        let exact = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        assert!((vol / exact - 1.0).abs() < 0.01, "{vol} vs {exact}");
    }
}
