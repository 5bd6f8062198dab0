//! The particles of every body before the engine orders them: lattices over shapes less their
//! holes, or given points (docs/case-format.md "Lattice"), after a guard that the model fits in
//! memory.

use super::case::{BodyCase, BodyShape, CaseSpec};
use super::text::{g, quoted};
use crate::error::Error;
use crate::geometry::lattice::lattice;
use crate::geometry::shape::Shape;
use crate::geometry::vec3::V3;

/// Bytes per particle a model of lattice bodies holds at its peak (docs/performance.md: 1,356 B
/// measured on the 804k block), for the memory guard.
pub const PEAK_BYTES_PER_PARTICLE: f64 = 1400.0;
/// Beyond them where a body is given as points: an f32 length for every bond slot of the model
/// (discretization/neighbors.rs), about 128 slots per particle.
pub const POINTS_BYTES_PER_PARTICLE: f64 = 512.0;
/// Beyond them, the contact lists per particle (docs/performance.md "Memory estimate"): structure
/// candidates, and short-range pairs.
pub const STRUCTURE_BYTES_PER_PARTICLE: f64 = 24.0;
pub const SHORT_RANGE_BYTES_PER_PARTICLE: f64 = (24 + 12 + 16 + 8 + 8 + 32 + 12 + 8) as f64;

/// Positions, volumes and body ids of every body's particles, in case order.
pub struct Points {
    pub x: Vec<V3>,
    pub volume: Vec<f64>,
    pub body: Vec<u16>,
}

/// Bytes of memory available to a new allocation (`MemAvailable`), or `None` if unknown.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// The share of its bounding box a shape fills.
fn fill(shape: &Shape) -> f64 {
    match shape {
        Shape::Box { .. } => 1.0,
        Shape::Sphere { .. } => std::f64::consts::PI / 6.0,
        _ => std::f64::consts::PI / 4.0, // a cylinder (bodies are primitives: case.rs)
    }
}

/// The log of the lattice cells a body's shape spans, refused past 2^31, before generating it.
fn lattice_cells(b: &BodyCase, shape: &Shape) -> Result<f64, Error> {
    let spacing = b.model.body.spacing;
    let ext: V3 = match *shape {
        Shape::Box { min, max } => [max[0] - min[0], max[1] - min[1], max[2] - min[2]],
        Shape::Sphere { radius, .. } => [2.0 * radius; 3],
        Shape::Cylinder { axis, radius, length, .. } => {
            let axis = crate::geometry::shape::unit(axis).unwrap_or([0.0; 3]);
            let e = |k: usize| axis[k].abs() * length + 2.0 * radius * (1.0 - axis[k] * axis[k]).max(0.0).sqrt();
            [e(0), e(1), e(2)]
        }
        _ => [f64::INFINITY; 3], // not a body's shape (case.rs refuses it)
    };
    let log_cells: f64 = ext.iter().map(|e| (e / spacing).max(1.0).ln()).sum();
    if log_cells > 2f64.powi(31).ln() {
        let cells = log_cells.min(700.0).exp();
        return Err(Error::invalid(
            format!("bodies.{}", b.name),
            format!(
                "its shape spans {} lattice cells at spacing {} m, more than the engine takes (2^31); use a coarser spacing or a smaller shape",
                g(cells, 3),
                g(spacing, 6)
            ),
        ));
    }
    Ok(log_cells)
}

/// Refuse a model whose bodies, all together with their contact lists, could not be held in the
/// memory available, before any lattice is generated.
fn guard_memory(case: &CaseSpec) -> Result<(), Error> {
    let mut expected = Vec::with_capacity(case.bodies.len());
    for b in &case.bodies {
        expected.push(match &b.shape {
            BodyShape::Points(p) => p.len() as f64,
            BodyShape::Lattice(s) => lattice_cells(b, s)?.exp() * fill(s),
        });
    }
    let points = case.bodies.iter().any(|b| matches!(b.shape, BodyShape::Points(_)));
    let per = PEAK_BYTES_PER_PARTICLE
        + if points { POINTS_BYTES_PER_PARTICLE } else { 0.0 }
        + if case.structures.is_empty() { 0.0 } else { STRUCTURE_BYTES_PER_PARTICLE }
        + if case.contact.short_range { SHORT_RANGE_BYTES_PER_PARTICLE } else { 0.0 };
    let total: f64 = expected.iter().sum();
    let need = total * per;
    let Some(avail) = available_memory() else { return Ok(()) };
    if need > avail {
        // the first of the largest
        let big = (0..expected.len()).fold(0, |m, k| if expected[k] > expected[m] { k } else { m });
        let name = &case.bodies[big].name;
        let one = expected.len() == 1;
        let many = if one { String::new() } else { format!("{} bodies, ", expected.len()) };
        let gib = (1u64 << 30) as f64;
        return Err(Error::invalid(
            if one { format!("bodies.{name}") } else { "bodies".into() },
            format!(
                "{many}about {} particles need ~{:.1} GiB, more than the {:.1} GiB available (the largest, {}, has ~{}); use a coarser spacing or smaller shapes",
                g(total, 3),
                need / gib,
                avail / gib,
                quoted(name),
                g(expected[big], 3)
            ),
        ));
    }
    Ok(())
}

/// Every body's particles (`Points`), each body's lattice less its holes, in case order.
pub fn body_points(case: &CaseSpec) -> Result<Points, Error> {
    guard_memory(case)?;
    let mut out = Points { x: Vec::new(), volume: Vec::new(), body: Vec::new() };
    for (index, b) in case.bodies.iter().enumerate() {
        let spacing = b.model.body.spacing;
        let (mut x, mut v): (Vec<V3>, Vec<f64>) = match &b.shape {
            BodyShape::Points(p) => p.iter().map(|r| ([r[0], r[1], r[2]], r[3])).unzip(),
            BodyShape::Lattice(s) => {
                let x = lattice(s, spacing);
                let n = x.len();
                (x, vec![spacing.powf(3.0); n])
            }
        };
        for h in &b.holes {
            (x, v) = x.into_iter().zip(v).filter(|(p, _)| !h.contains(*p)).unzip();
        }
        if x.is_empty() {
            return Err(Error::invalid(
                format!("bodies.{}.shape", b.name),
                format!(
                    "holds no particle at spacing {} m (make the shape larger or the spacing smaller)",
                    g(spacing, 6)
                ),
            ));
        }
        if x.len() > 1 << 31 {
            return Err(Error::invalid(
                format!("bodies.{}", b.name),
                format!("has {} particles, more than the engine takes", x.len()),
            ));
        }
        out.body.extend(std::iter::repeat_n(index as u16, x.len()));
        out.x.extend(x);
        out.volume.extend(v);
    }
    Ok(out)
}

/// `Σ x` in pairwise order (blocks of 8 partial sums up to 128 terms, halves beyond): more accurate
/// than a running sum, and the order numpy's `sum` uses, so that region volumes are the ones the
/// package computed before the engine did.
pub fn pairwise_sum(x: &[f64]) -> f64 {
    let n = x.len();
    if n < 8 {
        return x.iter().fold(0.0, |s, &v| s + v);
    }
    if n <= 128 {
        let mut r = [0.0; 8];
        r.copy_from_slice(&x[..8]);
        let whole = n - n % 8;
        let mut i = 8;
        while i < whole {
            for j in 0..8 {
                r[j] += x[i + j];
            }
            i += 8;
        }
        let mut s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &x[whole..] {
            s += v;
        }
        return s;
    }
    let half = n / 2;
    let half = half - half % 8;
    pairwise_sum(&x[..half]) + pairwise_sum(&x[half..])
}

#[cfg(test)]
mod tests {
    use super::pairwise_sum;

    #[test]
    fn pairwise_sum_takes_numpys_order() {
        // numpy 2.4: np.full(n, 0.1).sum() and (np.arange(n) * 1e-3 + 0.37).sum(); a running sum of
        // 1000 tenths gives 99.9999999999986
        for (n, tenths, ramp) in [
            (7, 0.7, 2.6109999999999998),
            (100, 9.999999999999998, 41.95000000000001),
            (1000, 100.00000000000001, 869.4999999999999),
            (12345, 1234.5, 80760.98999999999),
        ] {
            assert_eq!(pairwise_sum(&vec![0.1; n]), tenths, "{n} tenths");
            let r: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3 + 0.37).collect();
            assert_eq!(pairwise_sum(&r), ramp, "{n} ramp");
        }
    }
}
