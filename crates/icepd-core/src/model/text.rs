//! Numbers and names in refusal messages as the case format prints them: `%g` with a precision (C's
//! and Python's general format) and quoted names.

/// `x` in general format with `p` significant digits: fixed-point where the decimal exponent lies
/// in `[-4, p)`, scientific otherwise (two-digit exponent at least), trailing zeros removed.
pub fn g(x: f64, p: usize) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "nan".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let p = p.max(1);
    let sci = format!("{:.*e}", p - 1, x);
    let (mantissa, exp) = sci.split_once('e').expect("exponent");
    let exp: i32 = exp.parse().expect("exponent digits");
    if exp >= -4 && exp < p as i32 {
        trim(&format!("{:.*}", (p as i32 - 1 - exp) as usize, x)).to_string()
    } else {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mantissa), exp.abs())
    }
}

/// Without the trailing zeros of a fraction, and without a trailing point.
fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// A name quoted as the case parser's messages quote it: `'name'` (`"name"` if it holds a `'`).
pub fn quoted(name: &str) -> String {
    if name.contains('\'') && !name.contains('"') {
        format!("\"{name}\"")
    } else {
        format!("'{}'", name.replace('\\', "\\\\").replace('\'', "\\'"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn general_format_matches_printf() {
        // values checked against Python's format(x, '.Ng')
        let cases: &[(f64, usize, &str)] = &[
            (0.0, 3, "0"),
            (1.0, 6, "1"),
            (0.5, 3, "0.5"),
            (123456.0, 3, "1.23e+05"),
            (123456.0, 6, "123456"),
            (1234567.0, 6, "1.23457e+06"),
            (0.0001, 3, "0.0001"),
            (0.00001234, 3, "1.23e-05"),
            (-2.5e-7, 4, "-2.5e-07"),
            (1e12, 1, "1e+12"),
            (999.95, 4, "1000"),
            (9999.5, 4, "1e+04"),
            (1.5e300, 3, "1.5e+300"),
            (2.0f64.powi(31), 3, "2.15e+09"),
            (0.0025, 6, "0.0025"),
            (f64::INFINITY, 3, "inf"),
        ];
        for &(x, p, want) in cases {
            assert_eq!(g(x, p), want, "{x} at {p}");
        }
    }

    #[test]
    fn names_quoted_like_repr() {
        assert_eq!(quoted("ice"), "'ice'");
        assert_eq!(quoted("it's"), "\"it's\"");
    }
}
