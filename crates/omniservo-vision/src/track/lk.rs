use super::image32::{Image32, Level, Pyramid};
use nalgebra::{Matrix2, Point2, SMatrix, SVector, Vector2};

/// Parameters of the pyramidal tracker (the names of OpenCV's calcOpticalFlowPyrLK where
/// they exist, so that comparisons use the same settings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LkParams {
    /// Window half-size: the window is (2h + 1)² pixels (h = 10: 21×21).
    pub half_window: usize,
    /// Pyramid levels, the full image included.
    pub levels: usize,
    /// Gauss–Newton iterations per level at most.
    pub iterations: usize,
    /// Stop when the update moves the window by less than this, pixels.
    pub epsilon: f64,
    /// The finest levels solve an affine warp (rotation, scale, shear) instead of a shift.
    pub affine_levels: usize,
    /// Largest forward–backward error of a kept track, pixels.
    pub max_fb_error: f64,
}

impl Default for LkParams {
    fn default() -> Self {
        Self {
            half_window: 10,
            levels: 3,
            iterations: 30,
            epsilon: 0.01,
            affine_levels: 2,
            max_fb_error: 0.5,
        }
    }
}

/// Why a point was or was not tracked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackStatus {
    Tracked,
    /// The window left the image (or the valid region's margin).
    OutOfImage,
    /// Too little texture: the normal matrix is singular.
    Flat,
    /// The window's intensities no longer match.
    Diverged,
    /// Tracking back did not return to the start.
    ForwardBackward,
}

/// One point's result: where it went, with which local warp, and whether to trust it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    pub position: Point2<f64>,
    pub affine: Matrix2<f64>,
    pub status: TrackStatus,
    pub fb_error: f64,
}

/// Gauss–Newton on one level: the window around `x0` in `a` is found at `c` with warp `m` in
/// `b` (forward additive; 6 parameters, or the 2 of a shift).
fn solve_level(
    a: &Image32,
    b: &Level,
    x0: Vector2<f64>,
    mut c: Vector2<f64>,
    mut m: Matrix2<f64>,
    affine: bool,
    p: &LkParams,
) -> Result<(Vector2<f64>, Matrix2<f64>), TrackStatus> {
    let h = p.half_window as isize;
    let margin = 1.5 + (p.half_window as f64) * 1.5;
    if !a.inside(x0.x, x0.y, margin) {
        return Err(TrackStatus::OutOfImage);
    }
    let offsets: Vec<Vector2<f64>> = (-h..=h)
        .flat_map(|v| (-h..=h).map(move |u| Vector2::new(u as f64, v as f64)))
        .collect();
    let template: Vec<f64> = offsets
        .iter()
        .map(|d| a.sample(x0.x + d.x, x0.y + d.y))
        .collect();
    let (gxi, gyi, b) = (&b.gx, &b.gy, &b.image);
    for _ in 0..p.iterations {
        if !b.inside(c.x, c.y, margin) {
            return Err(TrackStatus::OutOfImage);
        }
        let mut hess = SMatrix::<f64, 6, 6>::zeros();
        let mut grad = SVector::<f64, 6>::zeros();
        for (d, t) in offsets.iter().zip(&template) {
            let w = c + m * d;
            let r = b.sample(w.x, w.y) - t;
            let (gx, gy) = (gxi.sample(w.x, w.y), gyi.sample(w.x, w.y));
            let j = SVector::<f64, 6>::from([gx, gy, gx * d.x, gx * d.y, gy * d.x, gy * d.y]);
            hess.syger(1.0, &j, &j, 1.0);
            grad += j * r;
        }
        let n = offsets.len() as f64;
        let shift = hess.fixed_view::<2, 2>(0, 0).into_owned();
        let min_eig = shift.symmetric_eigenvalues().min() / n;
        if min_eig < 1e-2 {
            return Err(TrackStatus::Flat);
        }
        let step = if affine {
            hess.cholesky().map(|ch| ch.solve(&(-grad)))
        } else {
            let g2 = Vector2::new(grad[0], grad[1]);
            shift.cholesky().map(|ch| {
                let s = ch.solve(&(-g2));
                SVector::<f64, 6>::from([s.x, s.y, 0.0, 0.0, 0.0, 0.0])
            })
        }
        .ok_or(TrackStatus::Flat)?;
        c += Vector2::new(step[0], step[1]);
        m += Matrix2::new(step[2], step[3], step[4], step[5]);
        let moved = (step[0].powi(2) + step[1].powi(2)).sqrt()
            + (p.half_window as f64)
                * (step[2].abs() + step[3].abs() + step[4].abs() + step[5].abs());
        if moved < p.epsilon {
            break;
        }
    }
    Ok((c, m))
}

/// Tracks one point from `from` to `to` through the pyramids, coarse to fine.
fn track_one(
    from: &Pyramid,
    to: &Pyramid,
    p0: Point2<f64>,
    guess: Matrix2<f64>,
    p: &LkParams,
) -> Result<(Point2<f64>, Matrix2<f64>), TrackStatus> {
    let levels = from.levels.len().min(to.levels.len());
    let (mut c, mut m) = (p0.coords, guess);
    for level in (0..levels).rev() {
        let s = f64::from(1u32 << level);
        let affine = level < p.affine_levels;
        let (cl, ml) = solve_level(
            &from.levels[level].image,
            &to.levels[level],
            p0.coords / s,
            c / s,
            m,
            affine,
            p,
        )?;
        (c, m) = (cl * s, ml);
    }
    Ok((Point2::from(c), m))
}

/// Mean absolute intensity difference between the windows, the divergence test.
fn window_error(
    a: &Image32,
    b: &Image32,
    p0: Point2<f64>,
    p1: Point2<f64>,
    m: &Matrix2<f64>,
    h: isize,
) -> f64 {
    let mut sum = 0.0;
    let mut n = 0.0;
    for v in -h..=h {
        for u in -h..=h {
            let d = Vector2::new(u as f64, v as f64);
            let w = p1.coords + m * d;
            sum += (b.sample(w.x, w.y) - a.sample(p0.x + d.x, p0.y + d.y)).abs();
            n += 1.0;
        }
    }
    sum / n
}

/// Tracks points from one image to the next with a forward–backward check.
pub fn track(from: &Pyramid, to: &Pyramid, points: &[Point2<f64>], p: &LkParams) -> Vec<Track> {
    points
        .iter()
        .map(|&p0| {
            let failed = |status| Track {
                position: p0,
                affine: Matrix2::identity(),
                status,
                fb_error: f64::NAN,
            };
            let (p1, m) = match track_one(from, to, p0, Matrix2::identity(), p) {
                Ok(r) => r,
                Err(s) => return failed(s),
            };
            if window_error(
                &from.levels[0].image,
                &to.levels[0].image,
                p0,
                p1,
                &m,
                p.half_window as isize,
            ) > 25.0
            {
                return failed(TrackStatus::Diverged);
            }
            let inv = m.try_inverse().unwrap_or_else(Matrix2::identity);
            let fb = match track_one(to, from, p1, inv, p) {
                Ok((back, _)) => (back - p0).norm(),
                Err(_) => f64::INFINITY,
            };
            let status = if fb <= p.max_fb_error {
                TrackStatus::Tracked
            } else {
                TrackStatus::ForwardBackward
            };
            Track {
                position: p1,
                affine: m,
                status,
                fb_error: fb,
            }
        })
        .collect()
}
