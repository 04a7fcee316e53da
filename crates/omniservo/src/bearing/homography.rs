//! The 1D homography of a plane: how the points of a line of the floor plan (a vertical
//! plane, a wall) map from one camera's retina to another's. For a camera b at position c
//! with axes Q in camera a's frame, and the plane's points p (a's frame) with gᵀp = 1,
//! m_b ∝ Qᵀ (I − c gᵀ) m_a (docs/peers.md, "`homography`"). A 2×2 matrix up to scale has
//! three degrees of freedom, one short of the pose and the plane's direction together:
//! the plane comes from a known motion ([`Plane::from_motion`]), after which every
//! homography gives the pose ([`Homography1D::pose`]).

use super::{bearing_residual, Bearing};
use crate::geometry::{angle_atan2, Pose2};
use crate::tensor::robust::SplitMix64;
use nalgebra::{Matrix2, Matrix4, SymmetricEigen, Vector2, Vector4};

/// A plane of the scene in one camera's frame, as g = n / d: its points p satisfy gᵀp = 1,
/// n its unit normal, d > 0 the camera centre's distance to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub g: Vector2<f64>,
}

/// A pair of bearings of one point: (camera a's, camera b's).
pub type BearingPair = (Bearing, Bearing);

/// Samples drawn by the robust fits: with a third of the points on the plane, a minimal
/// sample of three is all on it once in 27 draws, and 200 draws miss with odds below 10⁻³.
const SAMPLES: usize = 200;

/// Refit-and-rescore rounds after the best sample.
const REFITS: usize = 3;

/// (a × b): the sine of the angle from a to b, counter-clockwise, times their lengths.
fn cross(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The rotation matrix of `pose`: its (right, forward) axes as columns.
fn axes_matrix(pose: &Pose2) -> Matrix2<f64> {
    let (r, f) = pose.axes();
    Matrix2::from_columns(&[r, f])
}

impl Plane {
    /// The camera's distance to the plane, in the units of g.
    pub fn distance(&self) -> f64 {
        1.0 / self.g.norm()
    }

    /// The plane in the frame of a camera at `pose` (given in this plane's frame): None
    /// when the camera is on the plane or beyond it.
    pub fn seen_from(&self, pose: &Pose2) -> Option<Plane> {
        let side = 1.0 - self.g.dot(&pose.position().coords);
        let g = axes_matrix(pose).transpose() * self.g / side;
        (side > 1e-9 && g.iter().all(|v| v.is_finite())).then_some(Plane { g })
    }

    /// The plane that explains `pairs` (camera a, camera b) for camera b at the known
    /// `motion` in a's frame, by least squares on the linear constraint each pair gives,
    /// cross(m_b, Qᵀ m_a) = (gᵀ m_a) cross(m_b, Qᵀ c); `None` with fewer than two pairs or
    /// none that tell (a pair along the motion does not).
    pub fn from_motion(pairs: &[BearingPair], motion: &Pose2) -> Option<Plane> {
        let qt = axes_matrix(motion).transpose();
        let qc = qt * motion.position().coords;
        let (mut n, mut r) = (Matrix2::zeros(), Vector2::zeros());
        for (a, b) in pairs {
            let (ma, mb) = (a.retina(), b.retina());
            let row = ma * cross(&mb, &qc);
            n += row * row.transpose();
            r += row * cross(&mb, &(qt * ma));
        }
        let g = n.lu().solve(&r)?;
        (pairs.len() >= 2 && g.iter().all(|v| v.is_finite()) && g.norm() > 0.0)
            .then_some(Plane { g })
    }

    /// [`Plane::from_motion`] robust to the points off the plane: minimal samples of two,
    /// scored by MSAC on the angular residual with `gate` (radians), refitted on the
    /// inliers. Returns the plane and which pairs lie on it.
    pub fn from_motion_robust(
        pairs: &[BearingPair],
        motion: &Pose2,
        gate: f64,
        seed: u64,
    ) -> Option<(Plane, Vec<bool>)> {
        let pick = |idx: &[usize]| -> Vec<BearingPair> { idx.iter().map(|&i| pairs[i]).collect() };
        msac::<2, _>(
            pairs.len(),
            gate,
            seed,
            |idx| Plane::from_motion(&pick(idx), motion),
            |g, i| Homography1D::of_plane(g, motion).residual(pairs[i]),
        )
    }
}

/// A plane's homography from camera a to camera b, m_b ∝ H m_a, with the sign that maps
/// a's directions onto b's (not their opposites).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homography1D(pub Matrix2<f64>);

impl Homography1D {
    /// What `plane` (camera a's frame) induces toward a camera at `pose` (a's frame):
    /// Qᵀ (I − c gᵀ).
    pub fn of_plane(plane: &Plane, pose: &Pose2) -> Self {
        let qt = axes_matrix(pose).transpose();
        Self(qt * (Matrix2::identity() - pose.position().coords * plane.g.transpose()))
    }

    /// The measured bearing of camera b minus where H sends a's, radians.
    pub fn residual(&self, (a, b): BearingPair) -> f64 {
        bearing_residual(b, self.0 * a.retina())
    }

    /// The least-squares homography of three or more pairs (DLT: the algebraic error
    /// cross(m_b, H m_a) over ‖H‖ = 1), signed to map the pairs' directions; `None` when
    /// the pairs do not fix one.
    pub fn fit(pairs: &[BearingPair]) -> Option<Self> {
        if pairs.len() < 3 {
            return None;
        }
        let mut n = Matrix4::zeros();
        for (a, b) in pairs {
            let (ma, mb) = (a.retina(), b.retina());
            let row = Vector4::new(-mb.y * ma.x, -mb.y * ma.y, mb.x * ma.x, mb.x * ma.y);
            n += row * row.transpose();
        }
        let eig = SymmetricEigen::new(n);
        let (k, _) = eig.eigenvalues.argmin();
        let h = eig.eigenvectors.column(k);
        let mut m = Matrix2::new(h[0], h[1], h[2], h[3]);
        let agree: f64 = pairs
            .iter()
            .map(|(a, b)| b.retina().dot(&(m * a.retina())))
            .sum();
        if agree < 0.0 {
            m = -m;
        }
        m.iter().all(|v| v.is_finite()).then_some(Self(m))
    }

    /// [`Homography1D::fit`] robust to points off the plane and wrong matches: minimal
    /// samples of three, MSAC on the angular residual with `gate` (radians), refitted on
    /// the inliers. Returns the homography and which pairs it explains.
    pub fn fit_robust(pairs: &[BearingPair], gate: f64, seed: u64) -> Option<(Self, Vec<bool>)> {
        let pick = |idx: &[usize]| -> Vec<BearingPair> { idx.iter().map(|&i| pairs[i]).collect() };
        msac::<3, _>(
            pairs.len(),
            gate,
            seed,
            |idx| Self::fit(&pick(idx)),
            |h, i| h.residual(pairs[i]),
        )
    }

    /// The pose of camera b in a's frame, the plane known in a's frame: the scale is that
    /// which keeps the plane's own direction w ⊥ g at its length (Qᵀ is a rotation), the
    /// heading turns w onto H w, and c = (I − Q A) g / ‖g‖² for A = H at that scale. `None`
    /// when b would be beyond the plane (det A ≤ 0) or the numbers are not finite.
    pub fn pose(&self, plane: &Plane) -> Option<Pose2> {
        let g = plane.g;
        let w = Vector2::new(-g.y, g.x);
        let hw = self.0 * w;
        let a = self.0 * (w.norm() / hw.norm());
        let aw = a * w;
        let phi = angle_atan2(cross(&aw, &w), aw.dot(&w));
        let q = axes_matrix(&Pose2::new(0.0, 0.0, phi));
        let c = (Matrix2::identity() - q * a) * g / g.norm_squared();
        let pose = Pose2::new(c.x, c.y, phi);
        (a.determinant() > 0.0 && pose.is_finite()).then_some(pose)
    }
}

/// MSAC over minimal samples of `K` of `n` items: `fit` makes a model of a set of items,
/// `residual` is an item's under it (radians); the best sample's model is refitted on its
/// inliers. Returns the model and which items it explains.
fn msac<const K: usize, M>(
    n: usize,
    gate: f64,
    seed: u64,
    fit: impl Fn(&[usize]) -> Option<M>,
    residual: impl Fn(&M, usize) -> f64,
) -> Option<(M, Vec<bool>)> {
    if n < K || gate.is_nan() || gate <= 0.0 {
        return None;
    }
    let cost = |m: &M| -> f64 {
        (0..n)
            .map(|i| residual(m, i).powi(2).min(gate * gate))
            .sum()
    };
    let mut rng = SplitMix64::new(seed ^ n as u64);
    let mut best: Option<(f64, M)> = None;
    for _ in 0..SAMPLES {
        let Some(m) = fit(&rng.sample::<K>(n)) else {
            continue;
        };
        let c = cost(&m);
        if c.is_finite() && best.as_ref().is_none_or(|(b, _)| c < *b) {
            best = Some((c, m));
        }
    }
    let (_, mut model) = best?;
    let inliers =
        |m: &M| -> Vec<usize> { (0..n).filter(|&i| residual(m, i).abs() < gate).collect() };
    for _ in 0..REFITS {
        match fit(&inliers(&model)) {
            Some(m) => model = m,
            None => break,
        }
    }
    let on: Vec<bool> = (0..n).map(|i| residual(&model, i).abs() < gate).collect();
    Some((model, on))
}

/// A plane seen in three views: the initial camera's (a), one after a known motion, and
/// the target's. Each point's two pairs must both fit: the motion's alone is short and
/// lets points off the plane through, and a 1D homography alone bends to fit almost any
/// few points (three fit it exactly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneInThreeViews {
    /// The plane in the initial camera's frame.
    pub plane: Plane,
    /// The target camera in the initial camera's frame.
    pub target: Pose2,
}

impl PlaneInThreeViews {
    /// The plane and target of `(initial, moved)` and `(initial, target)` pairs of the
    /// same points, the moved camera at `motion` in the initial frame: least squares.
    pub fn fit(moved: &[BearingPair], to_target: &[BearingPair], motion: &Pose2) -> Option<Self> {
        let plane = Plane::from_motion(moved, motion)?;
        let target = Homography1D::fit(to_target)?.pose(&plane)?;
        Some(Self { plane, target })
    }

    /// A point's residual: the larger of its two pairs', radians.
    pub fn residual(&self, motion: &Pose2, moved: BearingPair, to_target: BearingPair) -> f64 {
        let a = Homography1D::of_plane(&self.plane, motion).residual(moved);
        let b = Homography1D::of_plane(&self.plane, &self.target).residual(to_target);
        a.abs().max(b.abs())
    }

    /// [`PlaneInThreeViews::fit`] robust to the points off the plane (the dominant plane's
    /// are kept) and to wrong matches: MSAC over samples of three points.
    pub fn fit_robust(
        moved: &[BearingPair],
        to_target: &[BearingPair],
        motion: &Pose2,
        gate: f64,
        seed: u64,
    ) -> Option<(Self, Vec<bool>)> {
        if moved.len() != to_target.len() {
            return None;
        }
        let pick = |pairs: &[BearingPair], idx: &[usize]| -> Vec<BearingPair> {
            idx.iter().map(|&i| pairs[i]).collect()
        };
        msac::<3, _>(
            moved.len(),
            gate,
            seed,
            |idx| Self::fit(&pick(moved, idx), &pick(to_target, idx), motion),
            |m, i| m.residual(motion, moved[i], to_target[i]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    /// A wall 6 m ahead of camera a, slanted, with points along it.
    fn wall() -> (Plane, Vec<Point2<f64>>) {
        let n = Vector2::new(0.3, 1.0).normalize();
        let d = 6.0;
        let along = Vector2::new(-n.y, n.x);
        let points = (0..9)
            .map(|i| Point2::from(n * d + along * (f64::from(i) - 4.0) * 1.3))
            .collect();
        (Plane { g: n / d }, points)
    }

    fn pairs(a: &Pose2, b: &Pose2, points: &[Point2<f64>]) -> Vec<BearingPair> {
        points
            .iter()
            .map(|p| (Bearing::of_point(a, p), Bearing::of_point(b, p)))
            .collect()
    }

    /// The homography a plane induces maps every one of its points' bearings exactly.
    #[test]
    fn the_plane_s_homography_maps_its_points() {
        let (plane, points) = wall();
        let b = Pose2::new(1.2, -2.0, 0.7);
        let h = Homography1D::of_plane(&plane, &b);
        for p in pairs(&Pose2::ORIGIN, &b, &points) {
            assert!(h.residual(p).abs() < 1e-12, "{}", h.residual(p));
        }
    }

    /// Round trip: bearings → fitted homography → pose, for poses on every side.
    #[test]
    fn the_fit_s_pose_is_the_camera_s() {
        let (plane, points) = wall();
        for b in [
            Pose2::new(1.2, -2.0, 0.7),
            Pose2::new(-3.0, 1.0, -2.5),
            Pose2::new(0.0, 0.0, 0.3),
            Pose2::new(0.01, -0.02, 0.0),
        ] {
            let h = Homography1D::fit(&pairs(&Pose2::ORIGIN, &b, &points)).unwrap();
            let got = h.pose(&plane).unwrap();
            let err = (got.position() - b.position()).norm() + (got.phi - b.phi).abs();
            assert!(err < 1e-9, "{got:?} for {b:?}");
        }
    }

    /// A known motion gives the plane back, and the plane carried to another camera is
    /// the one that camera's homographies decompose with.
    #[test]
    fn a_known_motion_gives_the_plane() {
        let (plane, points) = wall();
        let drive = Pose2::new(0.0, 1.0, 0.0);
        let got = Plane::from_motion(&pairs(&Pose2::ORIGIN, &drive, &points), &drive).unwrap();
        assert!((got.g - plane.g).norm() < 1e-12, "{got:?}");
        let target = Pose2::new(2.0, 3.0, -0.4);
        let there = plane.seen_from(&target).unwrap();
        let b = Pose2::new(0.5, -1.0, 1.0);
        let b_from_target = target.inverse().compose(&b);
        let h = Homography1D::fit(&pairs(&target, &b, &points)).unwrap();
        let pose = h.pose(&there).unwrap();
        assert!((pose.position() - b_from_target.position()).norm() < 1e-9);
        assert!((pose.phi - b_from_target.phi).abs() < 1e-9);
    }

    /// Off-plane points and a wrong match leave the robust fits on the plane's points.
    #[test]
    fn the_robust_fits_find_the_plane_among_other_points() {
        let (plane, mut points) = wall();
        let n_wall = points.len();
        points.extend(
            [(-5.0, 2.0), (4.0, 1.0), (2.0, -6.0), (-3.0, -4.0)].map(|(x, y)| Point2::new(x, y)),
        );
        let drive = Pose2::new(0.0, 1.0, 0.0);
        let mut seen = pairs(&Pose2::ORIGIN, &drive, &points);
        seen[0].1 = seen[0].1.turned(0.2);
        let (got, inliers) = Plane::from_motion_robust(&seen, &drive, 0.005, 1).unwrap();
        assert!((got.g - plane.g).norm() < 1e-9, "{got:?}");
        let expected: Vec<bool> = (0..points.len()).map(|i| i > 0 && i < n_wall).collect();
        assert_eq!(inliers, expected);
        let b = Pose2::new(1.0, -2.0, 0.5);
        let mut seen = pairs(&Pose2::ORIGIN, &b, &points);
        seen[1].1 = seen[1].1.turned(-0.3);
        let (h, inliers) = Homography1D::fit_robust(&seen, 0.005, 1).unwrap();
        assert_eq!(inliers.iter().filter(|i| **i).count(), n_wall - 1);
        let pose = h.pose(&plane).unwrap();
        assert!((pose.position() - b.position()).norm() < 1e-9, "{pose:?}");
    }

    /// Too few pairs, and no plane to be seen from beyond it, are refused, not guessed.
    #[test]
    fn degenerate_input_is_refused() {
        let (plane, points) = wall();
        let b = Pose2::new(0.5, 0.5, 0.0);
        let two = &pairs(&Pose2::ORIGIN, &b, &points)[..2];
        assert!(Homography1D::fit(two).is_none());
        assert!(Homography1D::fit_robust(two, 0.01, 1).is_none());
        assert!(Plane::from_motion(&two[..1], &b).is_none());
        let beyond = Pose2::new(0.0, 20.0, 0.0);
        assert!(plane.seen_from(&beyond).is_none());
        let nan = [(Bearing::new(f64::NAN), Bearing::new(0.1)); 4];
        assert!(Homography1D::fit(&nan).is_none());
        assert!(Plane::from_motion(&nan, &b).is_none());
    }
}
