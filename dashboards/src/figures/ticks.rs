//! Axis tick labels: integers without a trailing `.0`, other values with at most 6 decimals and
//! no trailing zeros.

/// The label of tick value `v`.
#[must_use]
pub(crate) fn tick(v: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let s = if (v - v.round()).abs() <= 1e-9 * v.abs().max(1.0) {
        format!("{:.0}", v.round())
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    if s == "-0" { "0".to_owned() } else { s }
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn labels() {
        assert_eq!(tick(-1000.0), "-1000");
        assert_eq!(tick(20.0), "20");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1e-12), "0");
        assert_eq!(tick(1.5e-7), "0");
        assert_eq!(tick(f64::NAN), "NaN");
    }
}
