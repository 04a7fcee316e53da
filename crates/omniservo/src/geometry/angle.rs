//! Angles: wrapping, and the small angle between two directions without a libm call.

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    if a > -PI && a <= PI {
        return a;
    }
    let r = a.rem_euclid(TAU);
    if r > PI {
        r - TAU
    } else {
        r
    }
}

/// Above this |s/c| [`angle_atan2`] calls libm; below, its series is exact to 1e-17.
const SERIES_LIMIT: f64 = 0.125;

/// atan2(s, c), the same to a few ulps, but a short polynomial when the angle is small
/// (|s| ≤ c/8): bearing residuals near a fit are, and libm's atan2 was a quarter of a
/// closed-loop run. Written by hand: no crate offers a fast accurate small-angle atan2.
#[inline]
pub fn angle_atan2(s: f64, c: f64) -> f64 {
    if !(c > 0.0 && s.abs() <= SERIES_LIMIT * c) {
        return s.atan2(c);
    }
    let z = s / c;
    let z2 = z * z;
    // atan z = z Σ (−z²)^k / (2k + 1); k ≤ 7 leaves z^17/17 < 2e-17 for |z| ≤ 1/8.
    let mut sum = 0.0;
    for k in (0..8).rev() {
        sum = 1.0 / (2 * k + 1) as f64 - z2 * sum;
    }
    z * sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wrapping_keeps_the_range_and_the_angle() {
        for a in [-10.0, -PI, -3.0, -1e-300, 0.0, 2.0, PI, 3.2, 7.0, 100.0] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} → {w}");
            assert!(
                ((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-12,
                "{a} → {w}"
            );
        }
        assert_eq!(wrap_angle(-PI), PI);
    }

    proptest! {
        #[test]
        fn angle_atan2_is_libm_atan2(a in -PI..PI, scale in 1e-3..1e3f64) {
            let (s, c) = a.sin_cos();
            let (s, c) = (s * scale, c * scale);
            let exact = s.atan2(c);
            prop_assert!((angle_atan2(s, c) - exact).abs() <= 4.0 * f64::EPSILON * exact.abs().max(1e-300));
        }

        #[test]
        fn angle_atan2_is_exact_near_the_series_limit(z in 0.12..0.125f64, c in 0.1..10.0f64) {
            let exact = (z * c).atan2(c);
            prop_assert!((angle_atan2(z * c, c) - exact).abs() <= 4.0 * f64::EPSILON * exact);
        }
    }
}
