use super::frame::Frame;
use super::{bearing_residual, Bearing};
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::{Matrix3, Point2, Vector3};

/// How bearing residuals are weighted in [`resect`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loss {
    /// Plain least squares: the maximum-likelihood pose under Gaussian bearing noise.
    Squared,
    /// Cauchy loss with this scale in radians: residuals well past it barely count, so wrong
    /// correspondences do not drag the pose (iteratively reweighted least squares).
    Cauchy { scale: f64 },
}

impl Loss {
    fn weight(self, r: f64) -> f64 {
        match self {
            Self::Squared => 1.0,
            Self::Cauchy { scale } => 1.0 / (1.0 + (r / scale).powi(2)),
        }
    }
}

/// A pose fitted to bearings of known points.
#[derive(Debug, Clone, PartialEq)]
pub struct Resection {
    pub pose: Pose2,
    /// Measured minus predicted bearing per point, radians.
    pub residuals: Vec<f64>,
}

const MAX_ITERATIONS: usize = 30;
/// Step norm (metres-or-units and radians) at which Gauss–Newton stops: far below any
/// noise, and reached in two or three iterations from a predicted pose.
const CONVERGED: f64 = 1e-10;

/// Residuals past this many robust standard deviations (or Cauchy scales, whichever is
/// less) are dropped from the final least-squares pass.
const TRIM: f64 = 4.0;
/// ... but the trim never goes below this, radians (clean data has a tiny MAD).
const MIN_TRIM_RAD: f64 = 2e-3;

/// One point with its measured bearing.
#[derive(Debug, Clone, Copy)]
struct Pair {
    index: usize,
    point: Point2<f64>,
    measured: Bearing,
}

impl Frame {
    /// Measured minus predicted bearing.
    #[inline(always)]
    fn residual(&self, q: &Pair) -> f64 {
        bearing_residual(q.measured, self.local(&q.point))
    }

    /// The residual and the predicted bearing's gradient in (x, y, φ).
    #[inline(always)]
    fn linearize(&self, q: &Pair) -> (f64, Vector3<f64>) {
        let l = self.local(&q.point);
        (bearing_residual(q.measured, l), self.gradient(l))
    }
}

/// A pair's residual and its predicted bearing's gradient at the current pose.
type Row = (f64, Vector3<f64>);

/// Every pair's row at `pose`, into `rows` (cleared first).
fn linearize(pairs: &[Pair], pose: &Pose2, rows: &mut Vec<Row>) {
    let frame = Frame::new(pose);
    rows.clear();
    rows.extend(pairs.iter().map(|q| frame.linearize(q)));
}

/// The normal equations (JᵀWJ, JᵀWr) of `rows` under `loss`, and those of plain least
/// squares beside them: when the first pass takes no step, the last one starts from the
/// same rows, and one pass over them serves both.
fn normal_equations(rows: &[Row], loss: Loss) -> [(Matrix3<f64>, Vector3<f64>); 2] {
    // Weighted and summed in a loop of their own (see `linearize`): short loop bodies let
    // the processor overlap several points' divisions.
    let (mut weighted, mut plain) = (Sums::default(), Sums::default());
    for &(r, j) in rows {
        let w = loss.weight(r);
        let jj = Sums::outer(&j);
        weighted.add_scaled(&jj, &j, r, w);
        // A weight of 1 changes no bit: the plain system of the same rows.
        plain.add_scaled(&jj, &j, r, 1.0);
    }
    [weighted.system(), plain.system()]
}

/// JᵀWJ's lower triangle (all a Cholesky factorization reads; the products commute, so
/// each is the full matrix's to the bit) and JᵀWr, summed row by row.
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    /// (0,0), (1,0), (1,1), (2,0), (2,1), (2,2).
    h: [f64; 6],
    g: [f64; 3],
}

impl Sums {
    /// The lower triangle of j jᵀ.
    #[inline(always)]
    fn outer(j: &Vector3<f64>) -> [f64; 6] {
        [
            j.x * j.x,
            j.y * j.x,
            j.y * j.y,
            j.z * j.x,
            j.z * j.y,
            j.z * j.z,
        ]
    }

    #[inline(always)]
    fn add_scaled(&mut self, jj: &[f64; 6], j: &Vector3<f64>, r: f64, w: f64) {
        for (h, p) in self.h.iter_mut().zip(jj) {
            *h += p * w;
        }
        let rw = r * w;
        for (g, j) in self.g.iter_mut().zip(j.iter()) {
            *g += j * rw;
        }
    }

    fn system(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let [xx, yx, yy, zx, zy, zz] = self.h;
        (
            Matrix3::new(xx, yx, zx, yx, yy, zy, zx, zy, zz),
            Vector3::from(self.g),
        )
    }
}

/// Gauss–Newton from `pose`, where `rows` hold the pairs' linearization and `first` its
/// normal equations; on return `rows` hold the linearization at the returned pose. A step
/// below [`CONVERGED`] is not taken: the pose is then that close to the optimum, and its
/// rows serve the trim and the final residuals as they are, with no pass over the points
/// to recompute them.
fn gauss_newton(
    pairs: &[Pair],
    mut pose: Pose2,
    loss: Loss,
    rows: &mut Vec<Row>,
    first: Option<(Matrix3<f64>, Vector3<f64>)>,
) -> Option<Pose2> {
    let mut system = first;
    for _ in 0..MAX_ITERATIONS {
        let (h, g) = system.take().unwrap_or_else(|| {
            let mut sums = Sums::default();
            for &(r, j) in rows.iter() {
                sums.add_scaled(&Sums::outer(&j), &j, r, loss.weight(r));
            }
            sums.system()
        });
        let step = h.cholesky()?.solve(&g);
        if step.norm() < CONVERGED {
            break;
        }
        pose = Pose2::new(
            pose.x + step.x,
            pose.y + step.y,
            wrap_angle(pose.phi + step.z),
        );
        if !pose.is_finite() {
            return None;
        }
        linearize(pairs, &pose, rows);
    }
    Some(pose)
}

/// Each pair's residual from its row, at the pair's index in `residuals`.
fn scatter(pairs: &[Pair], rows: &[Row], residuals: &mut [f64]) {
    for (q, (r, _)) in pairs.iter().zip(rows) {
        residuals[q.index] = *r;
    }
}

/// The final pass's limit on |residual| (see [`TRIM`]): at most `TRIM` Cauchy scales.
fn trim_limit(residuals: impl ExactSizeIterator<Item = f64> + Clone, scale: f64) -> f64 {
    let scaled = |r: f64| TRIM * (1.4826 * r.abs());
    // Clean data: most residuals are under the floor, and the median need not be found.
    let mid = residuals.len() / 2;
    let small = residuals
        .clone()
        .filter(|&r| scaled(r) <= MIN_TRIM_RAD)
        .count();
    let limit = if small > mid {
        MIN_TRIM_RAD
    } else {
        let mut abs: Vec<f64> = residuals.map(f64::abs).collect();
        scaled(*abs.select_nth_unstable_by(mid, f64::total_cmp).1).max(MIN_TRIM_RAD)
    };
    limit.min(TRIM * scale)
}

/// The pose that best explains `bearings` of planar `points` (Gauss–Newton, from `start`,
/// reweighted by `loss`). `None` with fewer than 3 finite pairs, a singular system (points
/// all on one line through the camera) or no finite answer.
pub fn resect(
    points: &[Point2<f64>],
    bearings: &[Bearing],
    start: Pose2,
    loss: Loss,
) -> Option<Resection> {
    let mut resector = Resector::default();
    let pose = resector.resect(points, bearings, start, loss)?;
    Some(Resection {
        pose,
        residuals: resector.residuals,
    })
}

/// [`resect`] with its buffers kept from call to call: a localizer resects frame after frame,
/// and five allocations a call were a twentieth of a closed-loop run.
#[derive(Debug, Clone, Default)]
pub struct Resector {
    pairs: Vec<Pair>,
    rows: Vec<Row>,
    kept: Vec<Pair>,
    kept_rows: Vec<Row>,
    residuals: Vec<f64>,
}

impl Resector {
    /// Measured minus predicted bearing per point at the last pose returned (NaN for a
    /// point or bearing that is not finite), radians.
    pub fn residuals(&self) -> &[f64] {
        &self.residuals
    }

    /// As [`resect`]; the residuals are in [`Resector::residuals`] until the next call.
    pub fn resect(
        &mut self,
        points: &[Point2<f64>],
        bearings: &[Bearing],
        start: Pose2,
        loss: Loss,
    ) -> Option<Pose2> {
        let Self {
            pairs,
            rows,
            kept,
            kept_rows,
            residuals,
        } = self;
        residuals.clear();
        residuals.resize(points.len(), f64::NAN);
        pairs.clear();
        pairs.extend(
            points
                .iter()
                .zip(bearings)
                .enumerate()
                .filter(|(_, (p, b))| p.x.is_finite() && p.y.is_finite() && b.is_finite())
                .map(|(index, (point, b))| Pair {
                    index,
                    point: *point,
                    measured: *b,
                }),
        );
        if pairs.len() < 3 || !start.is_finite() {
            return None;
        }
        linearize(pairs, &start, rows);
        let [weighted, plain] = normal_equations(rows, loss);
        let pose = gauss_newton(pairs, start, loss, rows, Some(weighted))?;
        let Loss::Cauchy { scale } = loss else {
            scatter(pairs, rows, residuals);
            return Some(pose);
        };
        // The Cauchy loss never quite lets go of a wrong bearing: finish with plain least
        // squares on the bearings within TRIM robust standard deviations (MAD), at most TRIM
        // Cauchy scales.
        let limit = trim_limit(rows.iter().map(|(r, _)| *r), scale);
        if rows.iter().all(|(r, _)| r.abs() < limit) {
            // Nothing trimmed (clean data): the last pass runs on the pairs and rows as they
            // are, and its rows are every pair's residual at its pose.
            // No step taken: the rows, and so the plain system, are the start's.
            let first = (pose == start).then_some(plain);
            let last = gauss_newton(pairs, pose, Loss::Squared, rows, first)?;
            scatter(pairs, rows, residuals);
            return Some(last);
        }
        kept.clear();
        kept_rows.clear();
        for (q, row) in pairs.iter().zip(rows.iter()) {
            if row.0.abs() < limit {
                kept.push(*q);
                kept_rows.push(*row);
            }
        }
        if kept.len() < 3 {
            scatter(pairs, rows, residuals);
            return Some(pose);
        }
        let last = gauss_newton(kept, pose, Loss::Squared, kept_rows, None)?;
        if last == pose {
            // No step taken: the first pass's rows are every pair's residual at the pose.
            scatter(pairs, rows, residuals);
        } else {
            // The last pass's rows are the kept pairs' residuals there; the rest are computed.
            scatter(kept, kept_rows, residuals);
            let frame = Frame::new(&last);
            for (q, (r, _)) in pairs.iter().zip(rows.iter()) {
                if r.abs() >= limit || r.is_nan() {
                    residuals[q.index] = frame.residual(q);
                }
            }
        }
        Some(last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The direction of `point` from `pose` in the robot frame (right, forward), and the
    /// gradient of its bearing in (x, y, φ).
    fn bearing_gradient(pose: &Pose2, point: &Point2<f64>) -> (Vector2<f64>, Vector3<f64>) {
        let frame = Frame::new(pose);
        let l = frame.local(point);
        (l, frame.gradient(l))
    }

    fn scene(rng: &mut ChaCha8Rng, n: usize) -> Vec<Point2<f64>> {
        (0..n)
            .map(|_| Point2::new(rng.random_range(-12.0..12.0), rng.random_range(-22.0..8.0)))
            .collect()
    }

    #[test]
    fn the_gradient_matches_central_differences() {
        let (pose, p) = (Pose2::new(1.0, -3.0, 0.7), Point2::new(-4.0, 5.0));
        let (_, g) = bearing_gradient(&pose, &p);
        let h = 1e-6;
        for k in 0..3 {
            let mut d = [0.0; 3];
            d[k] = h;
            let at = |s: f64| {
                let (l, _) = bearing_gradient(
                    &Pose2::new(pose.x + s * d[0], pose.y + s * d[1], pose.phi + s * d[2]),
                    &p,
                );
                Bearing::from_local(l).radians()
            };
            let fd = (at(1.0) - at(-1.0)) / (2.0 * h);
            assert!((fd - g[k]).abs() < 1e-7, "component {k}: {fd} vs {}", g[k]);
        }
    }

    #[test]
    fn the_frame_sees_as_the_pose_and_measures_the_angle_between() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for p in scene(&mut rng, 50) {
            let pose = Pose2::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-9.0..0.0),
                rng.random_range(-3.1..3.1),
            );
            let b = rng.random_range(-3.1..3.1);
            let q = Pair {
                index: 0,
                point: p,
                measured: Bearing::new(b),
            };
            let frame = Frame::new(&pose);
            let l = pose.to_local(&p);
            assert_eq!(frame.local(&p), l);
            let theta = l.x.atan2(l.y);
            let (r, j) = frame.linearize(&q);
            assert!(
                (r - wrap_angle(b - theta)).abs() < 1e-12,
                "{r} vs {}",
                b - theta
            );
            assert_eq!(j, bearing_gradient(&pose, &p).1);
        }
    }

    proptest::proptest! {
        /// The shortcut for clean data gives what the median would.
        #[test]
        fn the_trim_limit_is_the_clamped_multiple_of_the_median(
            exponents in proptest::collection::vec((-6.0..-1.5f64, proptest::bool::ANY), 3..40),
            scale in 1e-4..0.05f64,
        ) {
            // Residuals over orders of magnitude: about half under the floor.
            let residuals: Vec<f64> = exponents
                .iter()
                .map(|&(e, negative)| if negative { -1.0 } else { 1.0 } * 10f64.powf(e))
                .collect();
            let mut sorted: Vec<f64> = residuals.iter().map(|r| r.abs()).collect();
            sorted.sort_by(f64::total_cmp);
            let median = sorted[sorted.len() / 2];
            let expected = (TRIM * 1.4826 * median).max(MIN_TRIM_RAD).min(TRIM * scale);
            let got = trim_limit(residuals.iter().copied(), scale);
            proptest::prop_assert!((got - expected).abs() <= 1e-15, "{got} vs {expected}");
        }
    }

    #[test]
    fn exact_bearings_give_the_pose_back() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let points = scene(&mut rng, 20);
        let truth = Pose2::new(2.0, -6.0, 0.5);
        let b: Vec<_> = points
            .iter()
            .map(|p| Bearing::of_point(&truth, p))
            .collect();
        let r = resect(&points, &b, Pose2::ORIGIN, Loss::Squared).unwrap();
        assert!((r.pose.x - truth.x).abs() < 1e-9 && (r.pose.y - truth.y).abs() < 1e-9);
        assert!((r.pose.phi - truth.phi).abs() < 1e-9);
    }

    #[test]
    fn the_cauchy_loss_shrugs_off_wrong_bearings() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let points = scene(&mut rng, 40);
        let truth = Pose2::new(-1.0, -4.0, -0.3);
        let mut b: Vec<_> = points
            .iter()
            .map(|p| Bearing::of_point(&truth, p))
            .collect();
        for x in b.iter_mut().take(12) {
            *x = Bearing::new(rng.random_range(-3.0..3.0));
        }
        let start = Pose2::new(-0.8, -4.3, -0.2);
        let r = resect(&points, &b, start, Loss::Cauchy { scale: 0.01 }).unwrap();
        assert!(
            (r.pose.position() - truth.position()).norm() < 1e-9,
            "{:?}",
            r.pose
        );
        let plain = resect(&points, &b, start, Loss::Squared).unwrap();
        assert!((plain.pose.position() - truth.position()).norm() > 1e-2);
    }

    /// The residuals handed back are those of the pose handed back, whichever pass's
    /// linearization they were read from (noise and wrong bearings, so that some are trimmed
    /// and the last pass steps).
    #[test]
    fn the_residuals_are_those_of_the_returned_pose() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        for trial in 0..40 {
            let points = scene(&mut rng, 30);
            let truth = Pose2::new(rng.random_range(-3.0..3.0), -5.0, 0.4);
            let mut b: Vec<_> = points
                .iter()
                .map(|p| Bearing::of_point(&truth, p).turned(rng.random_range(-2e-3..2e-3)))
                .collect();
            for x in b.iter_mut().take(trial % 8) {
                *x = Bearing::new(rng.random_range(-3.0..3.0));
            }
            let start = Pose2::new(truth.x + 0.05, truth.y - 0.05, truth.phi + 0.02);
            let r = resect(&points, &b, start, Loss::Cauchy { scale: 0.01 }).unwrap();
            let frame = Frame::new(&r.pose);
            for ((p, m), got) in points.iter().zip(&b).zip(&r.residuals) {
                let want = bearing_residual(*m, frame.local(p));
                assert!((got - want).abs() < 1e-12, "trial {trial}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn too_few_or_non_finite_points_give_none() {
        let p = [Point2::new(1.0, 1.0), Point2::new(2.0, 1.0)];
        let b = [Bearing::new(0.1), Bearing::new(0.2)];
        assert!(resect(&p, &b, Pose2::ORIGIN, Loss::Squared).is_none());
        let p = [Point2::new(f64::NAN, 1.0); 5];
        let b = [Bearing::new(0.1); 5];
        assert!(resect(&p, &b, Pose2::ORIGIN, Loss::Squared).is_none());
    }
}
