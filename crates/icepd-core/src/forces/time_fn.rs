//! Time functions: factors in [0, 1] (or tabulated) that scale loads and prescribed motions.

#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(try_from = "crate::spec::records::TimeRecord")]
pub enum TimeFn {
    Constant,
    /// Rises linearly from 0 at t = 0 to 1 at t = duration, then holds.
    Ramp {
        duration: f64,
    },
    /// sin(π t / duration) for 0 ≤ t ≤ duration, 0 afterwards (docs/physics.md §8 with duration = T/2).
    HalfSine {
        duration: f64,
    },
    /// Piecewise linear through (t, factor) points with increasing t; end values held outside.
    Table {
        t: Vec<f64>,
        v: Vec<f64>,
    },
}

impl TimeFn {
    pub fn value(&self, t: f64) -> f64 {
        match self {
            TimeFn::Constant => 1.0,
            TimeFn::Ramp { duration } => {
                if *duration <= 0.0 {
                    1.0
                } else {
                    (t / duration).clamp(0.0, 1.0)
                }
            }
            TimeFn::HalfSine { duration } => {
                if t < 0.0 || t > *duration {
                    0.0
                } else {
                    (std::f64::consts::PI * t / duration).sin()
                }
            }
            TimeFn::Table { t: ts, v } => {
                if ts.is_empty() {
                    return 0.0;
                }
                if t <= ts[0] {
                    return v[0];
                }
                let k = ts.partition_point(|&x| x <= t);
                if k >= ts.len() {
                    return v[ts.len() - 1];
                }
                let (t0, t1) = (ts[k - 1], ts[k]);
                v[k - 1] + (v[k] - v[k - 1]) * (t - t0) / (t1 - t0)
            }
        }
    }

    /// `∫_0^t value(τ) dτ` in closed form (0 for t ≤ 0), so prescribed motions need no stored state.
    pub fn integral(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        match self {
            TimeFn::Constant => t,
            TimeFn::Ramp { duration: d } => {
                if *d <= 0.0 {
                    t
                } else if t < *d {
                    0.5 * t * t / d
                } else {
                    t - 0.5 * d
                }
            }
            TimeFn::HalfSine { duration: d } => {
                let pi = std::f64::consts::PI;
                d / pi * (1.0 - (pi * t.min(*d) / d).cos())
            }
            TimeFn::Table { t: ts, v } => {
                if ts.is_empty() {
                    return 0.0;
                }
                // held first value before ts[0], trapezoids between points, held last value after
                let mut acc = v[0] * t.min(ts[0]).max(0.0);
                for k in 1..ts.len() {
                    if t <= ts[k - 1] {
                        return acc;
                    }
                    let b = t.min(ts[k]);
                    let a = ts[k - 1].max(0.0);
                    if b > a {
                        acc += 0.5 * (self.value(a) + self.value(b)) * (b - a);
                    }
                }
                let last = ts[ts.len() - 1];
                if t > last {
                    acc += v[ts.len() - 1] * (t - last.max(0.0));
                }
                acc
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values() {
        assert_eq!(TimeFn::Constant.value(5.0), 1.0);
        let r = TimeFn::Ramp { duration: 2.0 };
        assert_eq!(r.value(1.0), 0.5);
        assert_eq!(r.value(3.0), 1.0);
        let h = TimeFn::HalfSine { duration: 1e-3 };
        assert!((h.value(0.5e-3) - 1.0).abs() < 1e-15);
        assert_eq!(h.value(1.5e-3), 0.0);
        let tb = TimeFn::Table { t: vec![0.0, 1.0, 3.0], v: vec![0.0, 2.0, 0.0] };
        assert_eq!(tb.value(0.5), 1.0);
        assert_eq!(tb.value(2.0), 1.0);
        assert_eq!(tb.value(1.0), 2.0);
        assert_eq!(tb.value(9.0), 0.0);
        assert_eq!(tb.value(-1.0), 0.0);
    }

    /// The closed-form integrals match a fine midpoint sum of `value`.
    #[test]
    fn integrals() {
        let fns = [
            TimeFn::Constant,
            TimeFn::Ramp { duration: 2.0 },
            TimeFn::HalfSine { duration: 1.5 },
            TimeFn::Table { t: vec![0.5, 1.0, 3.0], v: vec![1.0, 2.0, 0.5] },
        ];
        for f in &fns {
            for &t in &[0.3, 1.2, 2.5, 4.0] {
                let n = 200_000;
                let h = t / n as f64;
                let num: f64 = (0..n).map(|k| f.value((k as f64 + 0.5) * h) * h).sum();
                assert!((f.integral(t) - num).abs() < 1e-6, "{f:?} at {t}: {} vs {num}", f.integral(t));
            }
        }
    }
}
