//! Bundle adjustment on bearings with the points on their target rays: the initial camera
//! (two free parameters, at unit distance), any number of other views (three each) and each
//! point's depth along its target ray, fitted to the initial and other views' bearings.
//!
//! Written by hand (Gauss–Newton, the depths eliminated by the Schur complement): the usual
//! crates are for 3D cameras. Points stay on their target rays so that the resection against them
//! is zero exactly where a view matches the target image (see `control::localize`); the
//! depths come from every view at once, not from the initial ray alone, and the views'
//! poses are unknowns, so no belief feeds its own map.

use super::frame::Frame;
use super::{bearing_residual, ray_direction, Bearing};
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::{DMatrix, DVector, Point2, Vector2};

/// One view of the scene: its pose (a starting guess; refined) and the bearing of each
/// point it saw (`None` where it saw none).
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    pub pose: Pose2,
    pub bearings: Vec<Option<Bearing>>,
}

/// The problem and its solution: the initial pose (unit distance), the views, and each
/// point's target ray (unit direction, fixed) and depth.
#[derive(Debug, Clone, PartialEq)]
pub struct Bundle {
    pub initial: Pose2,
    /// The initial view's bearing of each point.
    pub initial_bearings: Vec<Option<Bearing>>,
    pub views: Vec<View>,
    pub rays: Vec<Vector2<f64>>,
    pub depths: Vec<f64>,
}

const ITERATIONS: usize = 8;
const DAMPING: f64 = 1e-3;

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
        }
    }

    fn point(&self, j: usize) -> Point2<f64> {
        Point2::from(self.rays[j] * self.depths[j])
    }

    fn unknowns(&self) -> usize {
        2 + 3 * self.views.len() + self.depths.len()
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
        let d0 = 2 + 3 * self.views.len();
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
        let d0 = 2 + 3 * self.views.len();
        for (j, d) in self.depths.iter_mut().enumerate() {
            *d = p[d0 + j];
        }
    }

    /// Calls `f` with each point the initial view saw: its index, its residual (measured −
    /// predicted bearing) and the derivatives of the prediction in (β, φ1, depth).
    fn initial_rows(&self, mut f: impl FnMut(usize, f64, [f64; 3])) {
        let (sb, cb) = self.initial.y.atan2(self.initial.x).sin_cos();
        let frame = Frame::new(&self.initial);
        for (j, b) in self.initial_bearings.iter().enumerate() {
            let Some(b) = b else { continue };
            let seen = frame.local(&self.point(j));
            let g = frame.gradient(seen);
            // Rows hold the prediction's derivatives; Gauss–Newton steps by (JᵀWJ)⁻¹JᵀWr.
            let dbeta = g.x * -sb + g.y * cb;
            let dpoint = -(g.x * self.rays[j].x + g.y * self.rays[j].y);
            f(j, bearing_residual(*b, seen), [dbeta, g.z, dpoint]);
        }
    }

    /// As [`Self::initial_rows`] for view `k`, the derivatives in (x, y, φ, depth).
    fn view_rows(&self, k: usize, mut f: impl FnMut(usize, f64, [f64; 4])) {
        let v = &self.views[k];
        let frame = Frame::new(&v.pose);
        for (j, b) in v.bearings.iter().enumerate().take(self.depths.len()) {
            let Some(b) = b else { continue };
            let seen = frame.local(&self.point(j));
            let g = frame.gradient(seen);
            let dpoint = -(g.x * self.rays[j].x + g.y * self.rays[j].y);
            f(j, bearing_residual(*b, seen), [g.x, g.y, g.z, dpoint]);
        }
    }

    /// Every residual, the initial view's then each view's, without the Jacobian rows (the
    /// median is taken twice per adjustment; through the rows a sweep takes 4 % longer).
    fn residuals(&self) -> Vec<f64> {
        let mut out = Vec::new();
        let initial = Frame::new(&self.initial);
        for (j, b) in self.initial_bearings.iter().enumerate() {
            if let Some(b) = b {
                out.push(bearing_residual(*b, initial.local(&self.point(j))));
            }
        }
        for v in &self.views {
            let frame = Frame::new(&v.pose);
            for (j, b) in v.bearings.iter().enumerate().take(self.depths.len()) {
                if let Some(b) = b {
                    out.push(bearing_residual(*b, frame.local(&self.point(j))));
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
        let before = (
            self.initial,
            self.views.iter().map(|v| v.pose).collect::<Vec<_>>(),
            self.depths.clone(),
        );
        let restore = |me: &mut Self| {
            me.initial = before.0;
            me.views
                .iter_mut()
                .zip(&before.1)
                .for_each(|(v, p)| v.pose = *p);
            me.depths.clone_from(&before.2);
            false
        };
        for _ in 0..ITERATIONS {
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

    /// JᵀWJ and JᵀWr at the current parameters, split into the cameras' and the depths'.
    /// A camera's rows touch its own block and the depths only, so each block is summed on
    /// its own (in the rows' order, as the whole matrix would be) and stored once.
    fn normal_equations(&self, cauchy_rad: f64) -> Normal {
        let m = self.depths.len();
        let c = 2 + 3 * self.views.len();
        let mut e = Normal {
            cameras: DMatrix::zeros(c, c),
            coupling: DMatrix::zeros(c, m),
            depths: DVector::zeros(m),
            g_cameras: DVector::zeros(c),
            g_depths: DVector::zeros(m),
        };
        let weight = |r: f64| 1.0 / (1.0 + (r / cauchy_rad).powi(2));
        let mut block = Block::<2>::default();
        self.initial_rows(|j, r, [db, dphi, dd]| {
            e.add_row(&mut block, 0, j, r, weight(r), [db, dphi], dd);
        });
        e.store(0, &block);
        for k in 0..self.views.len() {
            let col = 2 + 3 * k;
            let mut block = Block::<3>::default();
            self.view_rows(k, |j, r, [dx, dy, dphi, dd]| {
                e.add_row(&mut block, col, j, r, weight(r), [dx, dy, dphi], dd);
            });
            e.store(col, &block);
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
        if !self.depths.iter().all(|d| *d > 0.0 && d.is_finite()) {
            return None;
        }
        // S = A − B D⁻¹ Bᵀ, rhs = g_c − B D⁻¹ g_d: one matrix product (matrixmultiply's
        // kernel) in place of a rank-one update per point (docs/benchmarks.md).
        let mut scaled = self.coupling.clone();
        for (mut column, d) in scaled.column_iter_mut().zip(self.depths.iter()) {
            column /= *d;
        }
        let mut reduced = self.cameras;
        reduced.gemm(-1.0, &scaled, &self.coupling.transpose(), 1.0);
        let mut rhs = self.g_cameras;
        rhs.gemv(-1.0, &scaled, &self.g_depths, 1.0);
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
}
