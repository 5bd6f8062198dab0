//! Time functions: factors in [0, 1] (or tabulated) that scale loads and prescribed motions.

#[derive(Clone, Debug, PartialEq)]
pub enum TimeFn {
    Constant,
    /// Rises linearly from 0 at t = 0 to 1 at t = duration, then holds.
    Ramp { duration: f64 },
    /// sin(π t / duration) for 0 ≤ t ≤ duration, 0 afterwards (physics.md §8 with duration = T/2).
    HalfSine { duration: f64 },
    /// Piecewise linear through (t, factor) points with increasing t; end values held outside.
    Table { t: Vec<f64>, v: Vec<f64> },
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
}
