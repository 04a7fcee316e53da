//! The initial and current poses refined against the bearings themselves: the tensor's
//! decomposition is algebraic and ill-conditioned when the three centres are nearly
//! collinear (a double root), while the geometry they describe is not.

use super::{Bearing, BearingTriplet};
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::{Matrix2, Point2, SMatrix, SVector, Vector2};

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

/// A triplet's fixed parts: the target ray (world) and the initial and current rays in their
/// own camera frames, so that a residual needs one rotation and no trigonometry.
struct Rays {
    target: Vector2<f64>,
    initial: Vector2<f64>,
    current: Bearing,
}

impl Rays {
    fn of(t: &BearingTriplet) -> Self {
        Self {
            target: super::ray_direction(&Pose2::ORIGIN, t.target),
            initial: t.initial.retina(),
            current: t.current,
        }
    }
}

/// The geometry of one parameter vector, computed once for all triplets.
struct Frames {
    initial: Point2<f64>,
    initial_axes: (Vector2<f64>, Vector2<f64>),
    current: Pose2,
    current_axes: (Vector2<f64>, Vector2<f64>),
}

impl Frames {
    fn of(p: &P5) -> Self {
        let (i, c) = unpack(p);
        Self {
            initial: i.position(),
            initial_axes: i.axes(),
            current: c,
            current_axes: c.axes(),
        }
    }

    /// The current-view residual of one triplet: its point triangulated from the target and
    /// initial rays (Cramer's rule), seen from the current pose.
    fn residual(&self, r: &Rays) -> Option<f64> {
        let (right, fwd) = self.initial_axes;
        let d = right * r.initial.x + fwd * r.initial.y;
        let det = d.x * r.target.y - d.y * r.target.x;
        if det.abs() < MIN_RAY_SIN {
            return None;
        }
        // λ_t t = I + λ_i d  ⇒  solve [t, −d] (λ_t, λ_i) = I.
        let q = self.initial.coords;
        let lambda_t = (q.y * d.x - q.x * d.y) / det;
        let lambda_i = (r.target.x * q.y - r.target.y * q.x) / det;
        if lambda_t <= 0.0 || lambda_i <= 0.0 {
            return None;
        }
        let local = r.target * lambda_t - self.current.position().coords;
        let (cr, cf) = self.current_axes;
        let seen = Vector2::new(local.dot(&cr), local.dot(&cf));
        Some(super::bearing_residual(r.current, seen))
    }
}

/// Gauss–Newton (numerical Jacobian, Cauchy weights of scale `cauchy_rad`, then plain least
/// squares on the triplets within four robust standard deviations, as in [`super::resect`])
/// on the current bearings from the given poses. `None` when fewer than 6 triplets
/// triangulate or the system is singular.
pub fn refine_three_view(
    initial: &Pose2,
    current: &Pose2,
    triplets: &[BearingTriplet],
    cauchy_rad: f64,
) -> Option<ThreeView> {
    let p = P5::new(
        initial.y.atan2(initial.x),
        initial.phi,
        current.x / initial.distance_to_origin(),
        current.y / initial.distance_to_origin(),
        current.phi,
    );
    let rays: Vec<Rays> = triplets.iter().map(Rays::of).collect();
    let frames = Frames::of(&p);
    let used: Vec<&Rays> = rays
        .iter()
        .filter(|r| frames.residual(r).is_some())
        .collect();
    if used.len() < 6 {
        return None;
    }
    let (p, _) = gauss_newton(&used, p, Some(cauchy_rad))?;
    let at = Frames::of(&p);
    let mut abs: Vec<f64> = used
        .iter()
        .filter_map(|r| at.residual(r))
        .map(f64::abs)
        .collect();
    abs.sort_by(f64::total_cmp);
    let sigma = 1.4826 * abs.get(abs.len() / 2).copied().unwrap_or(0.0);
    // Never past TRIM Cauchy scales, even where they are under the floor.
    let limit = (TRIM * sigma).max(MIN_TRIM_RAD).min(TRIM * cauchy_rad);
    let kept: Vec<&Rays> = used
        .iter()
        .copied()
        .filter(|r| at.residual(r).is_some_and(|x| x.abs() < limit))
        .collect();
    let (p, information) = if kept.len() >= 6 {
        gauss_newton(&kept, p, None)?
    } else {
        gauss_newton(&used, p, Some(cauchy_rad))?
    };
    let (initial, current) = unpack(&p);
    (initial.is_finite() && current.is_finite()).then_some(ThreeView {
        initial: Pose2::new(initial.x, initial.y, wrap_angle(initial.phi)),
        current: Pose2::new(current.x, current.y, wrap_angle(current.phi)),
        information,
    })
}

/// Residuals past this many robust standard deviations (at most this many Cauchy scales,
/// at least [`MIN_TRIM_RAD`]) leave the final least-squares pass.
const TRIM: f64 = 4.0;
const MIN_TRIM_RAD: f64 = 2e-3;

/// Gauss–Newton from `p` (Cauchy weights when a scale is given); the parameters and the
/// information of (β, φ1) with the current pose marginalized out (Schur complement).
fn gauss_newton(used: &[&Rays], mut p: P5, cauchy: Option<f64>) -> Option<(P5, Matrix2<f64>)> {
    let mut info = Matrix2::zeros();
    for _ in 0..ITERATIONS {
        let mut h = SMatrix::<f64, 5, 5>::zeros();
        let mut g = P5::zeros();
        let at = Frames::of(&p);
        let shifted: Vec<(Frames, Frames)> = (0..5)
            .map(|k| {
                let mut d = P5::zeros();
                d[k] = STEP;
                (Frames::of(&(p + d)), Frames::of(&(p - d)))
            })
            .collect();
        for r in used {
            let Some(res) = at.residual(r) else { continue };
            let mut j = P5::zeros();
            for (k, (plus, minus)) in shifted.iter().enumerate() {
                let (Some(a), Some(b)) = (plus.residual(r), minus.residual(r)) else {
                    continue;
                };
                // r = measured − predicted: J of the prediction is −dr/dp.
                j[k] = -wrap_angle(a - b) / (2.0 * STEP);
            }
            let w = cauchy.map_or(1.0, |c| 1.0 / (1.0 + (res / c).powi(2)));
            h += j * j.transpose() * w;
            g += j * (res * w);
        }
        let step = h.cholesky()?.solve(&g);
        p += step;
        let a = h.fixed_view::<2, 2>(0, 0).into_owned();
        let b = h.fixed_view::<2, 3>(0, 2).into_owned();
        let c = h.fixed_view::<3, 3>(2, 2).into_owned();
        info = a - b * c.try_inverse()? * b.transpose();
        if step.norm() < 1e-10 {
            break;
        }
    }
    Some((p, info))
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
