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

    /// One triplet's point triangulated from the target and initial rays (Cramer's rule):
    /// its depth along the target ray, the initial ray's world direction and the system's
    /// determinant; `None` for rays too close to parallel or meeting behind a camera.
    fn triangulate(&self, r: &Rays) -> Option<(f64, Vector2<f64>, f64)> {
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
        (lambda_t > 0.0 && lambda_i > 0.0).then_some((lambda_t, d, det))
    }

    /// The point at depth `lambda_t` on the target ray, seen from the current pose.
    fn seen(&self, r: &Rays, lambda_t: f64) -> Vector2<f64> {
        let local = r.target * lambda_t - self.current.position().coords;
        let (cr, cf) = self.current_axes;
        Vector2::new(local.dot(&cr), local.dot(&cf))
    }

    /// The current-view residual of one triplet: its point triangulated from the target and
    /// initial rays, seen from the current pose.
    fn residual(&self, r: &Rays) -> Option<f64> {
        let (lambda_t, _, _) = self.triangulate(r)?;
        Some(super::bearing_residual(r.current, self.seen(r, lambda_t)))
    }

    /// The residual and the gradient of the predicted bearing in the parameters (β, φ1 of
    /// the initial pose; x, y, φ of the current one), by the chain rule through the depth.
    fn linearize(&self, r: &Rays) -> Option<(f64, P5)> {
        let (lambda_t, d, det) = self.triangulate(r)?;
        let l = self.seen(r, lambda_t);
        let (cr, cf) = self.current_axes;
        // The bearing's gradient in the current camera's position (as in the resection);
        // in the point's, its opposite.
        let camera = -(cr * l.y - cf * l.x) / l.norm_squared();
        let along = -camera.dot(&r.target);
        // ∂λ_t/∂β = (q·d)/det; ∂λ_t/∂φ1 = (λ_t (d·t) − q·d)/det (d turns with φ1).
        let qd = self.initial.coords.dot(&d);
        let d_beta = qd / det;
        let d_phi = (lambda_t * d.dot(&r.target) - qd) / det;
        let j = P5::new(along * d_beta, along * d_phi, camera.x, camera.y, 1.0);
        Some((super::bearing_residual(r.current, l), j))
    }
}

/// Gauss–Newton (analytic Jacobian, Cauchy weights of scale `cauchy_rad`, then plain least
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
        for (res, j) in used.iter().filter_map(|r| at.linearize(r)) {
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
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn triplets(p1: &Pose2, p2: &Pose2) -> Vec<BearingTriplet> {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        (0..30)
            .map(|_| Point2::new(rng.random_range(-12.0..12.0), rng.random_range(-22.0..8.0)))
            .map(|p| BearingTriplet::of_point(p1, p2, &p))
            .collect()
    }

    /// The chain rule through the triangulated depth against central differences of the
    /// residual, in all five parameters.
    #[test]
    fn the_jacobian_matches_central_differences() {
        let (p1, p2) = (Pose2::new(3.0, -10.0, 0.2), Pose2::new(-2.0, -5.0, -0.1));
        let p = P5::new(-1.2, 0.3, -0.25, -0.4, -0.05);
        let at = Frames::of(&p);
        let h = 1e-6;
        let mut checked = 0;
        for t in triplets(&p1, &p2) {
            let r = Rays::of(&t);
            let Some((res, j)) = at.linearize(&r) else {
                continue;
            };
            assert_eq!(Some(res), at.residual(&r));
            for k in 0..5 {
                let mut d = P5::zeros();
                d[k] = h;
                let (a, b) = (
                    Frames::of(&(p + d)).residual(&r),
                    Frames::of(&(p - d)).residual(&r),
                );
                let fd = -wrap_angle(a.unwrap() - b.unwrap()) / (2.0 * h);
                assert!(
                    (fd - j[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{k}: {fd} vs {}",
                    j[k]
                );
            }
            checked += 1;
        }
        assert!(checked > 15, "{checked} triplets triangulate");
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
