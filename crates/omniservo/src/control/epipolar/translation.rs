//! The translation step's measure from the feature points: on the target's axis, where the
//! epipoles are undefined near the target, the robot's heading φ and its distance to go s
//! (positive behind the target) are the two numbers that make the features' bearings
//! match: each feature triangulated from the initial and target bearings (units of the
//! initial distance), the pair fitted by Gauss–Newton on the bearing residuals with a
//! Cauchy loss, with the lateral offset the alignment left as a third unknown that the law
//! does not use (a translation cannot correct it; left out of the fit, it biased both). A first-order fit of the bearing differences to φ and s/r (no triangulation)
//! let the features' spread in depth and the far start leak into φ: the robot drifted 1–5 cm
//! sideways over 8 m of translation.

use crate::bearing::{bearing_residual, triangulate, Bearing, BearingTriplet};
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::{Matrix3, Point2, Vector3};

/// The robot on the target's axis: its heading (radians, counter-clockwise) and the
/// distance it has to go along the axis (units of the initial distance; positive when the
/// target is ahead).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisFit {
    pub heading: f64,
    pub to_go: f64,
    /// The offset from the axis to the robot's right, same units: fitted, not steered.
    pub offset: f64,
}

/// Gauss–Newton iterations; from the last frame's fit two or three suffice.
const ITERATIONS: usize = 10;
/// Cauchy scale, radians: a wrong correspondence is off by far more.
const SCALE: f64 = 0.01;
/// Step of the numerical Jacobian.
const H: f64 = 1e-7;
/// The fit must explain the bearings: a median residual past this (radians) is a fit that
/// found nothing (the Cauchy loss gives up on features all far off).
const MAX_MEDIAN_RESIDUAL: f64 = 0.01;

impl AxisFit {
    /// At the target, facing along its axis.
    pub const ZERO: Self = Self {
        heading: 0.0,
        to_go: 0.0,
        offset: 0.0,
    };

    fn pose(&self) -> Pose2 {
        Pose2::new(self.offset, -self.to_go, self.heading)
    }

    fn of(x: &Vector3<f64>) -> Self {
        Self {
            heading: x[0],
            to_go: x[1],
            offset: x[2],
        }
    }

    /// The fit over `triplets` from `guess`, the features triangulated from the target and
    /// the `initial` camera (target frame, unit distance); `None` with fewer than three
    /// features or a singular spread of bearings.
    pub fn fit(triplets: &[BearingTriplet], initial: &Pose2, guess: AxisFit) -> Option<Self> {
        let seen: Vec<(Point2<f64>, Bearing)> = triplets
            .iter()
            .filter_map(|t| {
                let p = triangulate((&Pose2::ORIGIN, t.target), (initial, t.initial))?;
                (p.depths[0] > 0.0 && p.depths[1] > 0.0).then_some((p.point, t.current))
            })
            .collect();
        if seen.len() < 3 {
            return None;
        }
        let residuals = |x: &Vector3<f64>| -> Vec<f64> {
            let pose = Self::of(x).pose();
            seen.iter()
                .map(|(p, b)| bearing_residual(*b, pose.to_local(p)))
                .collect()
        };
        let mut x = Vector3::new(guess.heading, guess.to_go, guess.offset);
        for _ in 0..ITERATIONS {
            let r0 = residuals(&x);
            let columns: Vec<Vec<f64>> = (0..3)
                .map(|k| residuals(&(x + Vector3::ith(k, H))))
                .collect();
            let (mut a, mut b) = (Matrix3::zeros(), Vector3::zeros());
            for i in 0..r0.len() {
                let j = Vector3::from_fn(|k, _| (columns[k][i] - r0[i]) / H);
                let w = 1.0 / (1.0 + (r0[i] / SCALE).powi(2));
                a += w * j * j.transpose();
                b -= w * r0[i] * j;
            }
            let step = a.lu().solve(&b)?;
            x += step;
            x[0] = wrap_angle(x[0]);
            if step.norm() < 1e-12 {
                break;
            }
        }
        let fit = Self::of(&x);
        let pose = fit.pose();
        let mut residuals: Vec<f64> = seen
            .iter()
            .map(|(p, b)| bearing_residual(*b, pose.to_local(p)).abs())
            .collect();
        residuals.sort_by(f64::total_cmp);
        let median = residuals[residuals.len() / 2];
        (x.iter().all(|v| v.is_finite()) && median < MAX_MEDIAN_RESIDUAL).then_some(fit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Vec<Point2<f64>> {
        (0..30)
            .map(|k| {
                let a = k as f64 * 0.21;
                Point2::new(6.0 * a.cos() + 0.5, 4.0 * a.sin() - 0.7)
            })
            .collect()
    }

    const INITIAL: Pose2 = Pose2::new(1.0, -5.0, 0.3);

    /// The initial camera at unit distance, as the law holds it.
    fn unit() -> Pose2 {
        let d = INITIAL.distance_to_origin();
        Pose2::new(INITIAL.x / d, INITIAL.y / d, INITIAL.phi)
    }

    fn triplets(pose: &Pose2) -> Vec<BearingTriplet> {
        ring()
            .iter()
            .map(|p| BearingTriplet::of_point(&INITIAL, pose, p))
            .collect()
    }

    /// Near the axis, behind or ahead of the target and turned, the fit gives back the
    /// heading, the distance to go and the offset (in units of the initial distance) from
    /// a guess at the target; at the target all are zero.
    #[test]
    fn the_fit_gives_back_the_distance_to_go_and_the_heading() {
        let d = INITIAL.distance_to_origin();
        for (x, y, phi) in [
            (0.0, -2.0, 0.0),
            (0.03, -0.05, 0.01),
            (-0.1, 0.3, -0.2),
            (0.0, 0.0, 0.0),
        ] {
            let pose = Pose2::new(x, y, phi);
            let fit = AxisFit::fit(&triplets(&pose), &unit(), AxisFit::ZERO).unwrap();
            assert!((fit.to_go * d + y).abs() < 1e-9, "{pose:?}: {fit:?}");
            assert!((fit.offset * d - x).abs() < 1e-9, "{pose:?}: {fit:?}");
            assert!((fit.heading - phi).abs() < 1e-9, "{pose:?}: {fit:?}");
        }
    }

    /// Too few features, or none at all: no fit, no panic.
    #[test]
    fn too_few_features_give_no_fit() {
        assert_eq!(AxisFit::fit(&[], &unit(), AxisFit::ZERO), None);
        assert_eq!(
            AxisFit::fit(&triplets(&Pose2::ORIGIN)[..2], &unit(), AxisFit::ZERO),
            None
        );
    }
}
