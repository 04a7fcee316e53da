//! The initial and current poses refined against the bearings themselves: the tensor's
//! decomposition is algebraic and ill-conditioned when the three centres are nearly
//! collinear (a double root), while the geometry they describe is not.

use super::{triangulate, BearingTriplet};
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::{Matrix2, Point2, SMatrix, SVector};

/// Poses of the initial and current cameras in the target frame, the initial one at unit
/// distance, with the information (inverse covariance, per rad² of bearing noise) of the
/// initial pose's two free parameters (its direction from the target, its heading).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreeView {
    pub initial: Pose2,
    pub current: Pose2,
    pub information: Matrix2<f64>,
}

type P5 = SVector<f64, 5>;

const ITERATIONS: usize = 10;
const STEP: f64 = 1e-6;
/// Rays closer than this (|sin|) to parallel triangulate no point.
const MIN_RAY_SIN: f64 = 0.03;

fn unpack(p: &P5) -> (Pose2, Pose2) {
    let (s, c) = p[0].sin_cos();
    (Pose2::new(c, s, p[1]), Pose2::new(p[2], p[3], p[4]))
}

/// The current-view residual of one triplet: its point triangulated from the target and
/// initial rays, seen from the current pose.
fn residual(p: &P5, t: &BearingTriplet) -> Option<f64> {
    let (initial, current) = unpack(p);
    let x = triangulate((&Pose2::ORIGIN, t.target), (&initial, t.initial))?;
    let a = super::ray_direction(&Pose2::ORIGIN, t.target);
    let b = super::ray_direction(&initial, t.initial);
    if x.depths[0] <= 0.0 || x.depths[1] <= 0.0 || (a.x * b.y - a.y * b.x).abs() < MIN_RAY_SIN {
        return None;
    }
    let seen = super::Bearing::of_point(&current, &Point2::from(x.point.coords));
    Some(wrap_angle(t.current.radians() - seen.radians()))
}

/// Gauss–Newton (numerical Jacobian, Cauchy weights of scale `cauchy_rad`) on the current
/// bearings from the given poses. `None` when fewer than 6 triplets triangulate or the
/// system is singular.
pub fn refine_three_view(
    initial: &Pose2,
    current: &Pose2,
    triplets: &[BearingTriplet],
    cauchy_rad: f64,
) -> Option<ThreeView> {
    let mut p = P5::new(
        initial.y.atan2(initial.x),
        initial.phi,
        current.x / initial.distance_to_origin(),
        current.y / initial.distance_to_origin(),
        current.phi,
    );
    let used: Vec<&BearingTriplet> = triplets
        .iter()
        .filter(|t| residual(&p, t).is_some())
        .collect();
    if used.len() < 6 {
        return None;
    }
    let mut info = Matrix2::zeros();
    for _ in 0..ITERATIONS {
        let mut h = SMatrix::<f64, 5, 5>::zeros();
        let mut g = P5::zeros();
        for t in &used {
            let Some(r) = residual(&p, t) else { continue };
            let mut j = P5::zeros();
            for k in 0..5 {
                let mut d = P5::zeros();
                d[k] = STEP;
                let (Some(a), Some(b)) = (residual(&(p + d), t), residual(&(p - d), t)) else {
                    continue;
                };
                // r = measured − predicted: J of the prediction is −dr/dp.
                j[k] = -(a - b) / (2.0 * STEP);
            }
            let w = 1.0 / (1.0 + (r / cauchy_rad).powi(2));
            h += j * j.transpose() * w;
            g += j * (r * w);
        }
        let step = h.cholesky()?.solve(&g);
        p += step;
        // Information of (β, φ1) with the current pose marginalized out (Schur complement).
        let a = h.fixed_view::<2, 2>(0, 0).into_owned();
        let b = h.fixed_view::<2, 3>(0, 2).into_owned();
        let c = h.fixed_view::<3, 3>(2, 2).into_owned();
        info = a - b * c.try_inverse()? * b.transpose();
        if step.norm() < 1e-10 {
            break;
        }
    }
    let (initial, current) = unpack(&p);
    (initial.is_finite() && current.is_finite()).then_some(ThreeView {
        initial: Pose2::new(initial.x, initial.y, wrap_angle(initial.phi)),
        current: Pose2::new(current.x, current.y, wrap_angle(current.phi)),
        information: info,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::Bearing;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn triplets(p1: &Pose2, p2: &Pose2) -> Vec<BearingTriplet> {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        (0..30)
            .map(|_| Point2::new(rng.random_range(-12.0..12.0), rng.random_range(-22.0..8.0)))
            .map(|p| {
                BearingTriplet::new(
                    Bearing::of_point(p1, &p),
                    Bearing::of_point(p2, &p),
                    Bearing::of_point(&Pose2::ORIGIN, &p),
                )
            })
            .collect()
    }

    #[test]
    fn a_perturbed_geometry_is_refined_to_the_truth() {
        let (p1, p2) = (Pose2::new(3.0, -10.0, 0.2), Pose2::new(-2.0, -5.0, -0.1));
        let k = 1.0 / p1.distance_to_origin();
        let guess_i = Pose2::new(p1.x * k + 0.03, p1.y * k - 0.02, 0.25);
        let guess_c = Pose2::new(p2.x * k - 0.02, p2.y * k + 0.03, -0.05);
        let r = refine_three_view(&guess_i, &guess_c, &triplets(&p1, &p2), 0.01).unwrap();
        assert!((r.initial.x - p1.x * k).abs() < 1e-7 && (r.initial.y - p1.y * k).abs() < 1e-7);
        assert!((r.initial.phi - 0.2).abs() < 1e-7);
        assert!((r.current.x - p2.x * k).abs() < 1e-7 && (r.current.y - p2.y * k).abs() < 1e-7);
        assert!((r.current.phi + 0.1).abs() < 1e-7);
    }

    #[test]
    fn collinear_centres_leave_the_initial_pose_weak_but_the_current_one_sharp() {
        let (p1, p2) = (Pose2::new(0.0, -10.0, 0.2), Pose2::new(0.0, -5.0, -0.1));
        let guess_i = Pose2::new(0.05, -1.0, 0.25);
        let guess_c = Pose2::new(0.03, -0.45, -0.05);
        let r = refine_three_view(&guess_i, &guess_c, &triplets(&p1, &p2), 0.01).unwrap();
        assert!(r.current.x.abs() < 1e-3 && (r.current.y + 0.5).abs() < 1e-3);
        assert!((r.current.phi + 0.1).abs() < 1e-3);
        let e = r.information.symmetric_eigenvalues();
        assert!(e.min() < 1e-3 * e.max(), "eigenvalues {e:?}");
    }
}
