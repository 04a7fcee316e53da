//! Bundle adjustment on bearings with the points on their target rays: the initial camera
//! (two free parameters, at unit distance), any number of other views (three each) and each
//! point's depth along its target ray, fitted to the initial and other views' bearings.
//!
//! Written by hand (Gauss–Newton, the depths eliminated by the Schur complement): the usual
//! crates are for 3D cameras. Points stay on their target rays so that the resection against them
//! is zero exactly where a view matches the target image (see `control::localize`); the
//! depths come from every view at once, not from the initial ray alone, and the views'
//! poses are unknowns, so no belief feeds its own map.
//!
//! Optionally the projection centre's offset is two more unknowns: each bearing is read with
//! the offset through its [`CentreSensitivity`], the target rays too, so a centre a few
//! pixels off is fitted rather than absorbed into the poses (docs/robust-law.md).

use super::frame::Frame;
use super::{bearing_residual, ray_direction, Bearing, CentreSensitivity};
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::{DMatrix, DVector, Point2, Vector2};

/// One view of the scene: its pose (a starting guess; refined) and the bearing of each
/// point it saw (`None` where it saw none).
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    pub pose: Pose2,
    pub bearings: Vec<Option<Bearing>>,
    /// Each bearing's sensitivity to the centre (empty: the centre is not fitted to it).
    pub sensitivities: Vec<CentreSensitivity>,
}

/// The problem and its solution: the initial pose (unit distance), the views, and each
/// point's target ray (unit direction, fixed) and depth.
#[derive(Debug, Clone, PartialEq)]
pub struct Bundle {
    pub initial: Pose2,
    /// The initial view's bearing of each point.
    pub initial_bearings: Vec<Option<Bearing>>,
    pub views: Vec<View>,
    /// The target rays' unit directions, read with [`Bundle::centre`]'s offset.
    pub rays: Vec<Vector2<f64>>,
    pub depths: Vec<f64>,
    /// The centre's offset (pixels) and each initial and target bearing's sensitivity, when
    /// it is an unknown (see [`Bundle::fit_centre`]).
    pub centre: Option<CentreFit>,
}

/// The projection centre's offset as an unknown of a [`Bundle`].
#[derive(Debug, Clone, PartialEq)]
pub struct CentreFit {
    pub offset: Vector2<f64>,
    pub initial: Vec<CentreSensitivity>,
    pub targets: Vec<CentreSensitivity>,
    /// The target bearings as measured (the rays are read from them with the offset).
    pub measured_targets: Vec<Bearing>,
}

const ITERATIONS: usize = 8;
/// With the centre's offset an unknown: seen from a few headings only, the offset and the
/// poses share a shallow valley that the damped steps descend linearly (~0.8 a step).
const CENTRE_ITERATIONS: usize = 30;
const DAMPING: f64 = 1e-3;

/// A weak prior on the centre's offset (σ, pixels): it holds only where the views say
/// nothing about it.
const CENTRE_PRIOR_PX: f64 = 30.0;

impl Bundle {
    /// A bundle of points on the target rays `targets` at the given starting depths.
    pub fn new(
        initial: Pose2,
        initial_bearings: Vec<Option<Bearing>>,
        targets: &[Bearing],
        depths: Vec<f64>,
    ) -> Self {
        let rays = targets
            .iter()
            .map(|b| ray_direction(&Pose2::ORIGIN, *b))
            .collect();
        Self {
            initial,
            initial_bearings,
            views: Vec::new(),
            rays,
            depths,
            centre: None,
        }
    }

    /// Makes the centre's offset an unknown, from `offset` pixels, with the sensitivities of
    /// the initial and target bearings (the views' are in [`View::sensitivities`]); the
    /// target rays are read with it from now on.
    pub fn fit_centre(
        &mut self,
        offset: Vector2<f64>,
        initial: Vec<CentreSensitivity>,
        targets: Vec<CentreSensitivity>,
        measured_targets: Vec<Bearing>,
    ) {
        self.centre = Some(CentreFit {
            offset,
            initial,
            targets,
            measured_targets,
        });
        self.read_rays();
    }

    /// The target rays through the current offset.
    fn read_rays(&mut self) {
        if let Some(c) = &self.centre {
            for ((ray, b), s) in self
                .rays
                .iter_mut()
                .zip(&c.measured_targets)
                .zip(&c.targets)
            {
                *ray = ray_direction(&Pose2::ORIGIN, s.shift(*b, &c.offset));
            }
        }
    }

    /// The centre's offset, pixels (zero when it is not an unknown).
    pub fn centre_offset(&self) -> Vector2<f64> {
        self.centre.as_ref().map_or(Vector2::zeros(), |c| c.offset)
    }

    fn point(&self, j: usize) -> Point2<f64> {
        Point2::from(self.rays[j] * self.depths[j])
    }

    /// Index of the offset's first unknown, when it is one: after the cameras'.
    fn centre_column(&self) -> Option<usize> {
        self.centre.as_ref().map(|_| 2 + 3 * self.views.len())
    }

    fn cameras(&self) -> usize {
        2 + 3 * self.views.len() + if self.centre.is_some() { 2 } else { 0 }
    }

    fn unknowns(&self) -> usize {
        self.cameras() + self.depths.len()
    }

    fn params(&self) -> DVector<f64> {
        let mut p = DVector::zeros(self.unknowns());
        p[0] = self.initial.y.atan2(self.initial.x);
        p[1] = self.initial.phi;
        for (k, v) in self.views.iter().enumerate() {
            p[2 + 3 * k] = v.pose.x;
            p[3 + 3 * k] = v.pose.y;
            p[4 + 3 * k] = v.pose.phi;
        }
        if let (Some(col), Some(c)) = (self.centre_column(), &self.centre) {
            p[col] = c.offset.x;
            p[col + 1] = c.offset.y;
        }
        let d0 = self.cameras();
        for (j, d) in self.depths.iter().enumerate() {
            p[d0 + j] = *d;
        }
        p
    }

    fn set(&mut self, p: &DVector<f64>) {
        let (s, c) = p[0].sin_cos();
        self.initial = Pose2::new(c, s, wrap_angle(p[1]));
        for (k, v) in self.views.iter_mut().enumerate() {
            v.pose = Pose2::new(p[2 + 3 * k], p[3 + 3 * k], wrap_angle(p[4 + 3 * k]));
        }
        if let (Some(col), Some(c)) = (self.centre_column(), &mut self.centre) {
            c.offset = Vector2::new(p[col], p[col + 1]);
        }
        self.read_rays();
        let d0 = self.cameras();
        for (j, d) in self.depths.iter_mut().enumerate() {
            *d = p[d0 + j];
        }
    }

    /// The bearing measured as read with the offset, and the derivative in the offset of the
    /// prediction (the point's, through its target ray, less the reading's): for a point `j`
    /// seen with `sensitivity` where the prediction's gradient in the camera's position is `g`.
    fn read(
        &self,
        j: usize,
        b: Bearing,
        sensitivity: Option<&CentreSensitivity>,
        g: Vector2<f64>,
    ) -> (Bearing, Vector2<f64>) {
        let (Some(c), Some(s)) = (&self.centre, sensitivity) else {
            return (b, Vector2::zeros());
        };
        let ray = self.rays[j];
        // ∂prediction/∂point = −g; ∂ray/∂θ = (ray_y, −ray_x).
        let along = -(g.x * ray.y - g.y * ray.x) * self.depths[j];
        (
            s.shift(b, &c.offset),
            c.targets[j].slope(&c.offset) * along - s.slope(&c.offset),
        )
    }

    /// Calls `f` with each point the initial view saw: its index, its residual (measured −
    /// predicted bearing), the derivatives of the prediction in (β, φ1, depth) and in the
    /// centre's offset (zero when it is not an unknown).
    fn initial_rows(&self, mut f: impl FnMut(usize, f64, [f64; 3], Vector2<f64>)) {
        let (sb, cb) = self.initial.y.atan2(self.initial.x).sin_cos();
        let frame = Frame::new(&self.initial);
        let sensitivities = self.centre.as_ref().map(|c| &c.initial[..]);
        for (j, b) in self.initial_bearings.iter().enumerate() {
            let Some(b) = b else { continue };
            let seen = frame.local(&self.point(j));
            let g = frame.gradient(seen);
            // Rows hold the prediction's derivatives; Gauss–Newton steps by (JᵀWJ)⁻¹JᵀWr.
            let dbeta = g.x * -sb + g.y * cb;
            let dpoint = -(g.x * self.rays[j].x + g.y * self.rays[j].y);
            let s = sensitivities.and_then(|s| s.get(j));
            let (b, dc) = self.read(j, *b, s, g.xy());
            f(j, bearing_residual(b, seen), [dbeta, g.z, dpoint], dc);
        }
    }

    /// As [`Self::initial_rows`] for view `k`, the derivatives in (x, y, φ, depth).
    fn view_rows(&self, k: usize, mut f: impl FnMut(usize, f64, [f64; 4], Vector2<f64>)) {
        let v = &self.views[k];
        let frame = Frame::new(&v.pose);
        for (j, b) in v.bearings.iter().enumerate().take(self.depths.len()) {
            let Some(b) = b else { continue };
            let seen = frame.local(&self.point(j));
            let g = frame.gradient(seen);
            let dpoint = -(g.x * self.rays[j].x + g.y * self.rays[j].y);
            let (b, dc) = self.read(j, *b, v.sensitivities.get(j), g.xy());
            f(j, bearing_residual(b, seen), [g.x, g.y, g.z, dpoint], dc);
        }
    }

    /// Every residual, the initial view's then each view's, without the Jacobian rows (the
    /// median is taken twice per adjustment; through the rows a sweep takes 4 % longer).
    fn residuals(&self) -> Vec<f64> {
        let mut out = Vec::new();
        let initial = Frame::new(&self.initial);
        let read = |b: &Bearing, s: Option<&CentreSensitivity>| match (&self.centre, s) {
            (Some(c), Some(s)) => s.shift(*b, &c.offset),
            _ => *b,
        };
        let sensitivities = self.centre.as_ref().map(|c| &c.initial[..]);
        for (j, b) in self.initial_bearings.iter().enumerate() {
            if let Some(b) = b {
                let b = read(b, sensitivities.and_then(|s| s.get(j)));
                out.push(bearing_residual(b, initial.local(&self.point(j))));
            }
        }
        for v in &self.views {
            let frame = Frame::new(&v.pose);
            for (j, b) in v.bearings.iter().enumerate().take(self.depths.len()) {
                if let Some(b) = b {
                    let b = read(b, v.sensitivities.get(j));
                    out.push(bearing_residual(b, frame.local(&self.point(j))));
                }
            }
        }
        out
    }

    /// The median |residual| over every observation, radians: how well the bundle fits.
    pub fn median_residual(&self) -> f64 {
        let mut r: Vec<f64> = self.residuals().into_iter().map(f64::abs).collect();
        if r.is_empty() {
            return f64::NAN;
        }
        let mid = r.len() / 2;
        *r.select_nth_unstable_by(mid, f64::total_cmp).1
    }

    /// Gauss–Newton with Cauchy weights of scale `cauchy_rad`. `false` if the system is
    /// singular or the answer not finite; the bundle is then left as it was.
    pub fn adjust(&mut self, cauchy_rad: f64) -> bool {
        // The unknowns alone, to be put back as they were (the bearings never change).
        let before = self.params();
        let restore = |me: &mut Self| {
            me.set(&before);
            false
        };
        let iterations = if self.centre.is_some() {
            CENTRE_ITERATIONS
        } else {
            ITERATIONS
        };
        for _ in 0..iterations {
            let p = self.params();
            let Some(step) = self.normal_equations(cauchy_rad).solve() else {
                return restore(self);
            };
            let next = &p + &step;
            if !next.iter().all(|x| x.is_finite()) {
                return restore(self);
            }
            self.set(&next);
            if step.norm() < 1e-10 {
                break;
            }
        }
        true
    }

    /// The covariance of the centre's offset (pixels²) at the current solution: its block of
    /// the inverse Schur complement, scaled by the residuals' robust variance
    /// ((1.4826 × median |r|)²). `None` when the offset is not an unknown or the system is
    /// singular.
    pub fn centre_covariance(&self, cauchy_rad: f64) -> Option<nalgebra::Matrix2<f64>> {
        let cc = self.centre_column()?;
        let spread = 1.4826 * self.median_residual();
        let mut e = self.normal_equations(cauchy_rad);
        let (c, m) = (e.cameras.nrows(), e.depths.len());
        let floor = DAMPING * (e.cameras.trace() + e.depths.sum()) / (c + m) as f64 * 1e-6;
        for a in 0..c {
            e.cameras[(a, a)] += floor;
        }
        e.depths.iter_mut().for_each(|d| *d += floor);
        let (reduced, _) = e.reduced()?;
        let inverse = reduced.cholesky()?.inverse();
        let block = inverse.fixed_view::<2, 2>(cc, cc).into_owned() * spread * spread;
        block.iter().all(|x| x.is_finite()).then_some(block)
    }

    /// JᵀWJ and JᵀWr at the current parameters, split into the cameras' and the depths'.
    /// A camera's rows touch its own block and the depths only, so each block is summed on
    /// its own (in the rows' order, as the whole matrix would be) and stored once.
    fn normal_equations(&self, cauchy_rad: f64) -> Normal {
        let m = self.depths.len();
        let c = self.cameras();
        let mut e = Normal {
            cameras: DMatrix::zeros(c, c),
            coupling: DMatrix::zeros(c, m),
            depths: DVector::zeros(m),
            g_cameras: DVector::zeros(c),
            g_depths: DVector::zeros(m),
        };
        let weight = |r: f64| 1.0 / (1.0 + (r / cauchy_rad).powi(2));
        let centre = self.centre_column();
        let mut block = Block::<2>::default();
        self.initial_rows(|j, r, [db, dphi, dd], dc| {
            let w = weight(r);
            e.add_row(&mut block, 0, j, r, w, [db, dphi], dd);
            if let Some(cc) = centre {
                e.add_centre(cc, (0, &[db, dphi]), j, r * w, w, dd, dc);
            }
        });
        e.store(0, &block);
        for k in 0..self.views.len() {
            let col = 2 + 3 * k;
            let mut block = Block::<3>::default();
            self.view_rows(k, |j, r, [dx, dy, dphi, dd], dc| {
                let w = weight(r);
                e.add_row(&mut block, col, j, r, w, [dx, dy, dphi], dd);
                if let Some(cc) = centre {
                    e.add_centre(cc, (col, &[dx, dy, dphi]), j, r * w, w, dd, dc);
                }
            });
            e.store(col, &block);
        }
        if let Some(cc) = centre {
            // The prior pulls the offset toward zero, in the residuals' units (the Cauchy
            // scale stands for a residual's spread).
            let info = (cauchy_rad / CENTRE_PRIOR_PX).powi(2);
            let offset = self.centre_offset();
            for q in 0..2 {
                e.cameras[(cc + q, cc + q)] += info;
                e.g_cameras[cc + q] -= info * offset[q];
            }
        }
        e
    }
}

/// The normal equations of a [`Bundle`]: each depth is coupled to the cameras only, so its
/// block is diagonal and the depths are eliminated first (the Schur complement) — a system
/// the size of the cameras', however many points.
struct Normal {
    cameras: DMatrix<f64>,
    coupling: DMatrix<f64>,
    depths: DVector<f64>,
    g_cameras: DVector<f64>,
    g_depths: DVector<f64>,
}

/// One camera's block of JᵀWJ and JᵀWr, summed over its rows.
struct Block<const N: usize> {
    h: [[f64; N]; N],
    g: [f64; N],
}

impl<const N: usize> Default for Block<N> {
    fn default() -> Self {
        Self {
            h: [[0.0; N]; N],
            g: [0.0; N],
        }
    }
}

impl Normal {
    /// Adds one row of weight `w`: the derivatives `cam` in the camera's unknowns from `col`
    /// on (to its `block`) and `depth` in point `j`'s depth.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_row<const N: usize>(
        &mut self,
        block: &mut Block<N>,
        col: usize,
        j: usize,
        r: f64,
        w: f64,
        cam: [f64; N],
        depth: f64,
    ) {
        self.depths[j] += depth * depth * w;
        self.g_depths[j] += depth * r * w;
        for (a, ja) in cam.iter().enumerate() {
            block.g[a] += ja * r * w;
            self.coupling[(col + a, j)] += ja * depth * w;
            for (hab, jb) in block.h[a].iter_mut().zip(&cam) {
                *hab += ja * jb * w;
            }
        }
    }

    /// Adds one row's terms in the centre's offset (unknowns `cc`, `cc + 1`): its own, its
    /// coupling with the camera's unknowns `cam` from its column on, and with depth `j`;
    /// `rw` is the weighted residual. The camera's own block is [`Normal::add_row`]'s.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add_centre(
        &mut self,
        cc: usize,
        (col, cam): (usize, &[f64]),
        j: usize,
        rw: f64,
        w: f64,
        depth: f64,
        dc: Vector2<f64>,
    ) {
        for q in 0..2 {
            self.g_cameras[cc + q] += dc[q] * rw;
            self.coupling[(cc + q, j)] += dc[q] * depth * w;
            for r in 0..2 {
                self.cameras[(cc + q, cc + r)] += dc[q] * dc[r] * w;
            }
            for (a, ja) in cam.iter().enumerate() {
                let h = ja * dc[q] * w;
                self.cameras[(col + a, cc + q)] += h;
                self.cameras[(cc + q, col + a)] += h;
            }
        }
    }

    /// A camera's block, from unknown `col` on.
    fn store<const N: usize>(&mut self, col: usize, block: &Block<N>) {
        let (h, g) = (&block.h, &block.g);
        for (a, (row, ga)) in h.iter().zip(g).enumerate() {
            self.g_cameras[col + a] = *ga;
            for (b, hab) in row.iter().enumerate() {
                self.cameras[(col + a, col + b)] = *hab;
            }
        }
    }

    /// The cameras' system with the depths eliminated: S = A − B D⁻¹ Bᵀ and g_c − B D⁻¹ g_d,
    /// one matrix product (matrixmultiply's kernel) in place of a rank-one update per point
    /// (docs/benchmarks.md). `None` if a depth's block is not positive.
    fn reduced(&self) -> Option<(DMatrix<f64>, DVector<f64>)> {
        if !self.depths.iter().all(|d| *d > 0.0 && d.is_finite()) {
            return None;
        }
        let mut scaled = self.coupling.clone();
        for (mut column, d) in scaled.column_iter_mut().zip(self.depths.iter()) {
            column /= *d;
        }
        let mut reduced = self.cameras.clone();
        reduced.gemm(-1.0, &scaled, &self.coupling.transpose(), 1.0);
        let mut rhs = self.g_cameras.clone();
        rhs.gemv(-1.0, &scaled, &self.g_depths, 1.0);
        Some((reduced, rhs))
    }

    /// The damped Gauss–Newton step, cameras then depths; `None` if the system is singular.
    fn solve(mut self) -> Option<DVector<f64>> {
        // A little Levenberg damping: the depths of far points are weakly determined,
        // and a point on the line through the initial and target centres not at all
        // (the absolute term keeps the system positive definite).
        let (c, m) = (self.cameras.nrows(), self.depths.len());
        let trace = self.cameras.trace() + self.depths.sum();
        let floor = DAMPING * trace / (c + m) as f64 * 1e-6;
        for a in 0..c {
            self.cameras[(a, a)] = self.cameras[(a, a)] * (1.0 + DAMPING) + floor;
        }
        for d in self.depths.iter_mut() {
            *d = *d * (1.0 + DAMPING) + floor;
        }
        let (reduced, rhs) = self.reduced()?;
        let cameras = reduced.cholesky()?.solve(&rhs);
        let g_depths = &self.g_depths - self.coupling.tr_mul(&cameras);
        let depths = g_depths.component_div(&self.depths);
        Some(DVector::from_iterator(
            c + m,
            cameras.iter().chain(depths.iter()).copied(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_perturbed_bundle_is_adjusted_to_the_truth() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let points: Vec<Point2<f64>> = (0..25)
            .map(|_| Point2::new(rng.random_range(-12.0..12.0), rng.random_range(-22.0..8.0)))
            .collect();
        let k = 0.1;
        let initial = Pose2::new(6.0 * k, -8.0 * k, 0.4);
        let scaled: Vec<Point2<f64>> = points.iter().map(|p| Point2::from(p.coords * k)).collect();
        let views: Vec<Pose2> = [(4.0, -6.0, 0.3), (2.0, -4.0, 0.1), (1.0, -2.0, -0.2)]
            .iter()
            .map(|&(x, y, f)| Pose2::new(x * k, y * k, f))
            .collect();
        let see = |pose: &Pose2| {
            scaled
                .iter()
                .map(|p| Some(Bearing::of_point(pose, p)))
                .collect()
        };
        let targets: Vec<Bearing> = scaled
            .iter()
            .map(|p| Bearing::of_point(&Pose2::ORIGIN, p))
            .collect();
        let truth: Vec<f64> = scaled.iter().map(|p| p.coords.norm()).collect();
        let guess = Pose2::new(initial.x + 0.02, initial.y - 0.01, initial.phi + 0.02);
        let mut b = Bundle::new(
            guess,
            see(&initial),
            &targets,
            truth.iter().map(|d| d * 1.2).collect(),
        );
        for v in &views {
            b.views.push(View {
                pose: Pose2::new(v.x - 0.01, v.y + 0.02, v.phi - 0.01),
                bearings: see(v),
                sensitivities: Vec::new(),
            });
        }
        assert!(b.adjust(0.01));
        assert!(
            (b.initial.x - initial.x).abs() < 1e-8 && (b.initial.phi - initial.phi).abs() < 1e-8
        );
        for (d, t) in b.depths.iter().zip(&truth) {
            assert!((d - t).abs() < 1e-7, "{d} vs {t}");
        }
        for (v, t) in b.views.iter().zip(&views) {
            assert!((v.pose.position() - t.position()).norm() < 1e-8);
        }
    }

    /// Every bearing read with a centre 12 px off (each through a sensitivity like a
    /// catadioptric's: across the ray, over a radius of 100–350 px): the bundle finds the
    /// offset with the poses and depths, where without it the poses are pulled away.
    #[test]
    fn a_centre_offset_is_fitted_with_the_poses() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let points: Vec<Point2<f64>> = (0..30)
            .map(|_| Point2::new(rng.random_range(-1.2..1.2), rng.random_range(-2.2..0.8)))
            .collect();
        let radii: Vec<f64> = points
            .iter()
            .map(|_| rng.random_range(100.0..350.0))
            .collect();
        let offset = Vector2::new(-3.0, 12.0);
        let initial = Pose2::new(0.6, -0.8, 0.4);
        let views: Vec<Pose2> = [
            (0.4, -0.6, 0.3),
            (0.2, -0.4, 0.1),
            (0.1, -0.2, -0.2),
            (0.3, -0.3, 1.0),
        ]
        .iter()
        .map(|&(x, y, f)| Pose2::new(x, y, f))
        .collect();
        let sensitivity = |b: Bearing, r: f64| {
            let m = b.retina();
            CentreSensitivity {
                gradient: Vector2::new(m.y, -m.x) / r,
                curvature: nalgebra::Matrix2::zeros(),
            }
        };
        // What each view reads: the truth turned by −s·offset, so that reading it with the
        // offset gives the truth back.
        let see = |pose: &Pose2| -> (Vec<Option<Bearing>>, Vec<CentreSensitivity>) {
            points
                .iter()
                .zip(&radii)
                .map(|(p, r)| {
                    let b = Bearing::of_point(pose, p);
                    let s = sensitivity(b, *r);
                    (Some(s.shift(b, &-offset)), s)
                })
                .unzip()
        };
        let (targets, target_s): (Vec<Option<Bearing>>, _) = see(&Pose2::ORIGIN);
        let targets: Vec<Bearing> = targets.into_iter().flatten().collect();
        let truth: Vec<f64> = points.iter().map(|p| p.coords.norm()).collect();
        let fit = |with_centre: bool| {
            let (bearings, initial_s) = see(&initial);
            let guess = Pose2::new(initial.x + 0.02, initial.y - 0.01, initial.phi + 0.02);
            let depths = truth.iter().map(|d| d * 1.1).collect();
            let mut b = Bundle::new(guess, bearings, &targets, depths);
            for v in &views {
                let (bearings, sensitivities) = see(v);
                b.views.push(View {
                    pose: Pose2::new(v.x - 0.01, v.y + 0.02, v.phi - 0.01),
                    bearings,
                    sensitivities,
                });
            }
            if with_centre {
                b.fit_centre(
                    Vector2::zeros(),
                    initial_s,
                    target_s.clone(),
                    targets.clone(),
                );
            }
            assert!(b.adjust(0.01));
            b
        };
        let b = fit(true);
        assert!(
            (b.centre_offset() - offset).norm() < 0.05,
            "{}",
            b.centre_offset()
        );
        assert!((b.initial.position() - initial.position()).norm() < 1e-3);
        for (v, t) in b.views.iter().zip(&views) {
            assert!(
                (v.pose.position() - t.position()).norm() < 1e-3,
                "{:?} vs {t:?}",
                v.pose
            );
        }
        let without = fit(false);
        let off = without
            .views
            .iter()
            .zip(&views)
            .map(|(v, t)| (v.pose.position() - t.position()).norm())
            .fold(0.0, f64::max);
        assert!(off > 0.01, "the offset alone moves a view by {off}");
    }
}
