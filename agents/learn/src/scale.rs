//! Scaling state variables to `[0, 1]` from declared bounds, clamping values outside them.

/// `(x - low) / (high - low)` clamped to `[0, 1]`; a degenerate range (`high <= low`) maps to 0.
#[inline]
pub fn unit(x: f64, (low, high): (f64, f64)) -> f64 {
    let width = high - low;
    if width > 0.0 {
        ((x - low) / width).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_and_clamps() {
        assert_eq!(unit(0.5, (0.0, 1.0)), 0.5);
        assert_eq!(unit(0.0, (-1.0, 1.0)), 0.5);
        assert_eq!(unit(-3.0, (-1.0, 1.0)), 0.0);
        assert_eq!(unit(1.5, (-1.0, 1.0)), 1.0);
        assert!(unit(f64::NAN, (0.0, 1.0)).is_nan());
        assert_eq!(unit(4.0, (1.0, 1.0)), 0.0);
    }
}
