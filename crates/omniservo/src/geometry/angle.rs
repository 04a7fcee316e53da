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

/// 1 / (2k + 1) for the series of [`angle_atan2`].
const INVERSE_ODD: [f64; 8] = [
    1.0,
    1.0 / 3.0,
    1.0 / 5.0,
    1.0 / 7.0,
    1.0 / 9.0,
    1.0 / 11.0,
    1.0 / 13.0,
    1.0 / 15.0,
];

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
    // atan z = z Σ (−z²)^k / (2k + 1), to the first term below 2e-17 relative: k ≤ 7 for
    // |z| ≤ 1/8, fewer for the small residuals of a fit.
    let sum = if z2 < 1e-9 {
        series::<2>(z2)
    } else if z2 < 1e-6 {
        series::<3>(z2)
    } else if z2 < 1e-4 {
        series::<4>(z2)
    } else {
        series::<8>(z2)
    };
    z * sum
}

/// Σ_{k<T} (−z²)^k / (2k + 1) by Horner's rule; a fixed length, so the loop unrolls.
#[inline(always)]
fn series<const T: usize>(z2: f64) -> f64 {
    let mut sum = INVERSE_ODD[T - 1];
    for inv in INVERSE_ODD[..T - 1].iter().rev() {
        sum = inv - z2 * sum;
    }
    sum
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

        /// Each shortened series, on both sides of the |z| where it takes over.
        #[test]
        fn angle_atan2_is_exact_for_small_angles(exponent in -6.0..-0.9f64, sign in prop::bool::ANY, c in 0.1..10.0f64) {
            let z = if sign { 1.0 } else { -1.0 } * 10f64.powf(exponent);
            let exact = (z * c).atan2(c);
            prop_assert!((angle_atan2(z * c, c) - exact).abs() <= 2.0 * f64::EPSILON * exact.abs());
        }

        #[test]
        fn angle_atan2_is_exact_near_the_series_limit(z in 0.12..0.125f64, c in 0.1..10.0f64) {
            let exact = (z * c).atan2(c);
            prop_assert!((angle_atan2(z * c, c) - exact).abs() <= 4.0 * f64::EPSILON * exact);
        }
    }
}
