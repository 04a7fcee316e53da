use super::image32::{Image32, Pyramid};
use nalgebra::{Matrix2, Matrix6, Point2, Vector2, Vector6};

/// Parameters of the pyramidal tracker (the names of OpenCV's calcOpticalFlowPyrLK where
/// they exist, so that comparisons use the same settings).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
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
            affine_levels: 1,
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

/// Largest mean absolute intensity difference of a kept window (gray levels).
const MAX_WINDOW_ERROR: f32 = 25.0;
/// Largest deviation from the identity of a warp that shift-only levels treat as none.
const NEAR_IDENTITY: f64 = 0.05;
/// Smallest mean squared gradient of a trackable window (smaller eigenvalue).
const MIN_EIGEN: f64 = 1e-2;

/// Partial sums per reduction; the windows are zero-padded to a multiple of it.
const LANES: usize = 8;

/// Σ a·b over zero-padded vectors, in lanes the compiler vectorizes.
#[inline(always)]
fn dot(a: &[f32], b: &[f32]) -> f64 {
    let mut acc = [0.0f32; LANES];
    for (x, y) in a.chunks_exact(LANES).zip(b.chunks_exact(LANES)) {
        for k in 0..LANES {
            acc[k] += x[k] * y[k];
        }
    }
    acc.iter().map(|&v| f64::from(v)).sum()
}

/// The template window of a point on one level (inverse compositional LK, Baker–Matthews):
/// its intensities and gradients and the inverse Gauss–Newton matrices, computed once so
/// that each iteration only samples the other image.
#[derive(Debug, Clone)]
struct Template {
    /// Pixels in the window (the vectors are padded with zeros beyond).
    count: usize,
    /// Warp parameters solved for: 2 (shift) or 6 (affine); only their images are kept.
    params: usize,
    values: Vec<f32>,
    /// The steepest-descent images of the affine warp: gx, gy, gx·dx, gx·dy, gy·dx, gy·dy.
    steepest: [Vec<f32>; 6],
    shift_inverse: Matrix2<f64>,
    affine_inverse: Option<Matrix6<f64>>,
}

impl Template {
    /// Samples the window around `x0` (and a one-pixel rim for central-difference gradients).
    #[inline(always)]
    fn new(img: &Image32, x0: Vector2<f64>, h: usize, affine: bool) -> Result<Self, TrackStatus> {
        if !img.inside(x0.x, x0.y, h as f64 + 3.0) {
            return Err(TrackStatus::OutOfImage);
        }
        let (n, side) = (2 * h + 3, 2 * h + 1);
        let mut grid = vec![0.0f32; n * n];
        let corner = x0.add_scalar(-(h as f64 + 1.0));
        img.window(corner.x, corner.y, n, &mut grid);
        let cap = side * side;
        let params = if affine { 6 } else { 2 };
        let padded = cap.next_multiple_of(LANES);
        let mut values = vec![0.0f32; padded];
        let mut steepest: [Vec<f32>; 6] =
            std::array::from_fn(|q| vec![0.0f32; if q < params { padded } else { 0 }]);
        // Row by row over slices, so that the compiler vectorizes along x.
        for j in 0..side {
            let (up, row, down) = (&grid[j * n..], &grid[(j + 1) * n..], &grid[(j + 2) * n..]);
            let out = j * side..(j + 1) * side;
            values[out.clone()].copy_from_slice(&row[1..=side]);
            let [gx, gy, gxx, gxy, gyx, gyy] = &mut steepest;
            for i in 0..side {
                gx[out.start + i] = 0.5 * (row[i + 2] - row[i]);
                gy[out.start + i] = 0.5 * (down[i + 1] - up[i + 1]);
            }
            if affine {
                // Offsets from the window centre: dx along the row, dy of the row.
                let dy = j as f32 - h as f32;
                for i in 0..side {
                    let (x, y, dx) = (gx[out.start + i], gy[out.start + i], i as f32 - h as f32);
                    gxx[out.start + i] = x * dx;
                    gxy[out.start + i] = x * dy;
                    gyx[out.start + i] = y * dx;
                    gyy[out.start + i] = y * dy;
                }
            }
        }
        let mut hessian = Matrix6::<f64>::zeros();
        for q in 0..params {
            for r in 0..=q {
                hessian[(q, r)] = dot(&steepest[q], &steepest[r]);
                hessian[(r, q)] = hessian[(q, r)];
            }
        }
        let shift: Matrix2<f64> = hessian.fixed_view::<2, 2>(0, 0).into_owned();
        if shift.symmetric_eigenvalues().min() / (cap as f64) < MIN_EIGEN {
            return Err(TrackStatus::Flat);
        }
        Ok(Self {
            count: cap,
            params,
            values,
            steepest,
            shift_inverse: shift.try_inverse().ok_or(TrackStatus::Flat)?,
            affine_inverse: if affine { hessian.try_inverse() } else { None },
        })
    }

    /// Σ steepestᵀ · (I − T) over the window from the warped samples `warped` of the other
    /// image, and the mean absolute residual. Eight lanes of partial sums let the compiler
    /// vectorize the reductions (it may not reorder floating-point sums itself).
    #[inline(always)]
    fn residual_sum(&self, warped: &[f32]) -> ([f64; 6], f32) {
        let mut acc = [[0.0f32; LANES]; 7];
        let pairs = warped
            .chunks_exact(LANES)
            .zip(self.values.chunks_exact(LANES));
        for (c, (w, t)) in pairs.enumerate() {
            let e: [f32; LANES] = std::array::from_fn(|k| w[k] - t[k]);
            for (a, sd) in acc.iter_mut().zip(&self.steepest[..self.params]) {
                let sd = &sd[c * LANES..(c + 1) * LANES];
                for k in 0..LANES {
                    a[k] += sd[k] * e[k];
                }
            }
            for k in 0..LANES {
                acc[6][k] += e[k].abs();
            }
        }
        let sums = acc.map(|lanes| lanes.iter().map(|&v| f64::from(v)).sum::<f64>());
        (
            [sums[0], sums[1], sums[2], sums[3], sums[4], sums[5]],
            sums[6] as f32 / self.count as f32,
        )
    }
}

/// The other image sampled on the warped window c + M d (d on the (2h + 1)² grid); a pure
/// shift samples with one set of bilinear weights.
#[inline(always)]
fn warp_window(img: &Image32, c: Vector2<f64>, m: &Matrix2<f64>, h: usize, out: &mut [f32]) {
    let side = 2 * h + 1;
    if *m == Matrix2::identity() {
        img.window(c.x - h as f64, c.y - h as f64, side, out);
        return;
    }
    // Along a row the warp steps by the first column of M: 16.16 fixed point keeps the inner
    // loop free of float-to-int conversions (rounding error < 2e-4 px over a row), in i32
    // lanes the compiler can vectorize (gathers where the CPU has them).
    const ONE: f64 = 65536.0;
    let (hf, w, d) = (h as f64, img.width, &img.data);
    let (sx, sy) = (
        (m[(0, 0)] * ONE).round() as i32,
        (m[(1, 0)] * ONE).round() as i32,
    );
    // The caller keeps the window inside the image; the clamp only lets the compiler drop
    // its bounds checks from the loop.
    let last = d.len().saturating_sub(w + 2);
    for (j, row) in out.chunks_exact_mut(side).take(side).enumerate() {
        let dy = j as f64 - hf;
        let x = c.x + m[(0, 1)] * dy - m[(0, 0)] * hf;
        let y = c.y + m[(1, 1)] * dy - m[(1, 0)] * hf;
        let (xf, yf) = ((x * ONE).round() as i32, (y * ONE).round() as i32);
        sample_row(d, w, last, (xf, yf), (sx, sy), row);
    }
}

/// One row of the warped window: pixel k at (xf + k sx, yf + k sy) in 16.16 fixed point,
/// bilinear, every index clamped to `last` (≤ len − w − 2).
#[inline(always)]
fn sample_row(d: &[f32], w: usize, last: usize, at: (i32, i32), step: (i32, i32), row: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    let done = {
        let fits = last + w + 1 < d.len() && d.len() < i32::MAX as usize;
        if fits && crate::cpu::avx2() {
            // SAFETY: the CPU has AVX2, the indices fit in i32, and the gathers read d at
            // indices clamped to [0, last] plus at most w + 1, inside d as just checked.
            unsafe { gather_rows::sample_row_avx2(d, w, last, at, step, row) }
        } else {
            0
        }
    };
    #[cfg(not(target_arch = "x86_64"))]
    let done = 0;
    sample_row_scalar(d, w, last, at, step, &mut row[done..], done);
}

/// [`sample_row`] without SIMD, from pixel `first` of the row on.
#[inline(always)]
fn sample_row_scalar(
    d: &[f32],
    w: usize,
    last: usize,
    at: (i32, i32),
    step: (i32, i32),
    row: &mut [f32],
    first: usize,
) {
    for (k, o) in (first..).zip(row.iter_mut()) {
        let (xk, yk) = (at.0 + k as i32 * step.0, at.1 + k as i32 * step.1);
        let i = ((yk >> 16) as usize * w + (xk >> 16) as usize).min(last);
        let fx = (xk & 0xFFFF) as f32 * (1.0 / 65536.0);
        let fy = (yk & 0xFFFF) as f32 * (1.0 / 65536.0);
        let top = d[i] + fx * (d[i + 1] - d[i]);
        let bottom = d[i + w] + fx * (d[i + w + 1] - d[i + w]);
        *o = top + fy * (bottom - top);
    }
}

/// The warped row eight pixels at a time with AVX2 gathers, the same arithmetic as the
/// scalar loop (no fused multiply-adds), so both give the same bits. Written by hand: the
/// compiler does not vectorize the scalar loop's indexed loads.
#[cfg(target_arch = "x86_64")]
mod gather_rows {
    use std::arch::x86_64::*;

    /// Fills the first multiple of eight pixels of `row`; returns how many.
    ///
    /// # Safety
    /// The CPU must have AVX2, `last + w + 1 < d.len()` and `d.len() < 2³¹`.
    #[target_feature(enable = "avx2")]
    pub unsafe fn sample_row_avx2(
        d: &[f32],
        w: usize,
        last: usize,
        at: (i32, i32),
        step: (i32, i32),
        row: &mut [f32],
    ) -> usize {
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let (sx, sy) = (_mm256_set1_epi32(step.0), _mm256_set1_epi32(step.1));
        let (width, limit) = (_mm256_set1_epi32(w as i32), _mm256_set1_epi32(last as i32));
        let (mask, scale) = (_mm256_set1_epi32(0xFFFF), _mm256_set1_ps(1.0 / 65536.0));
        let p = d.as_ptr();
        let chunks = row.len() / 8;
        for c in 0..chunks {
            let k = _mm256_add_epi32(lanes, _mm256_set1_epi32(8 * c as i32));
            let xk = _mm256_add_epi32(_mm256_set1_epi32(at.0), _mm256_mullo_epi32(k, sx));
            let yk = _mm256_add_epi32(_mm256_set1_epi32(at.1), _mm256_mullo_epi32(k, sy));
            let i = _mm256_add_epi32(
                _mm256_mullo_epi32(_mm256_srai_epi32::<16>(yk), width),
                _mm256_srai_epi32::<16>(xk),
            );
            let i = _mm256_max_epi32(_mm256_min_epi32(i, limit), _mm256_setzero_si256());
            let fx = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(xk, mask)), scale);
            let fy = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(yk, mask)), scale);
            let a = _mm256_i32gather_ps::<4>(p, i);
            let b = _mm256_i32gather_ps::<4>(p.add(1), i);
            let c0 = _mm256_i32gather_ps::<4>(p.add(w), i);
            let d0 = _mm256_i32gather_ps::<4>(p.add(w + 1), i);
            let top = _mm256_add_ps(a, _mm256_mul_ps(fx, _mm256_sub_ps(b, a)));
            let bottom = _mm256_add_ps(c0, _mm256_mul_ps(fx, _mm256_sub_ps(d0, c0)));
            let v = _mm256_add_ps(top, _mm256_mul_ps(fy, _mm256_sub_ps(bottom, top)));
            _mm256_storeu_ps(row.as_mut_ptr().add(8 * c), v);
        }
        8 * chunks
    }

    #[cfg(test)]
    mod tests {
        #[test]
        fn gathers_give_the_scalar_bits() {
            if !crate::cpu::lanes_or_note("gathers_give_the_scalar_bits") {
                return;
            }
            let (w, h) = (64usize, 48usize);
            let d: Vec<f32> = (0..w * h)
                .map(|k| ((k * 7919) % 251) as f32 * 0.37)
                .collect();
            let last = d.len() - w - 2;
            // Rotated and scaled steps, starts on and off the pixel grid.
            for (at, step) in [
                ((10 << 16) + 123, (7 << 16) + 40_000),
                ((20 << 16) + 65_535, (30 << 16) + 1),
            ]
            .into_iter()
            .flat_map(|a| [(65_536, 3_000), (60_000, -9_000), (70_000, 20_000)].map(|s| (a, s)))
            {
                let (mut simd, mut scalar) = (vec![0.0f32; 21], vec![0.0f32; 21]);
                // SAFETY: AVX2 checked above; the 64 × 48 image holds every index.
                let n = unsafe { super::sample_row_avx2(&d, w, last, at, step, &mut simd) };
                assert_eq!(n, 16);
                super::super::sample_row_scalar(&d, w, last, at, step, &mut simd[n..], n);
                super::super::sample_row_scalar(&d, w, last, at, step, &mut scalar, 0);
                assert_eq!(simd, scalar, "start {at:?}, step {step:?}");
            }
        }
    }
}

/// Inverse-compositional Gauss–Newton on one level: the template's window found at `c` with
/// warp `m` in `b` (6 parameters, or the 2 of a shift); returns the last mean absolute
/// residual too.
#[inline(always)]
fn solve_level(
    t: &Template,
    b: &Image32,
    mut c: Vector2<f64>,
    mut m: Matrix2<f64>,
    p: &LkParams,
) -> Result<(Vector2<f64>, Matrix2<f64>, f32), TrackStatus> {
    let (h, affine) = (p.half_window, t.params == 6);
    // Shift-only levels keep a guessed warp only when it matters (a guided search under a
    // known rotation); a near-identity one is dropped for the one-weight sampling path.
    let guess = m;
    if !affine && (m - Matrix2::identity()).abs().max() < NEAR_IDENTITY {
        m = Matrix2::identity();
    }
    let mut warped = vec![0.0f32; t.values.len()];
    let mut error = f32::INFINITY;
    for _ in 0..p.iterations {
        // The warped window's reach: |M|∞ · h from the centre, plus the bilinear pixel.
        let reach = (m[(0, 0)].abs() + m[(0, 1)].abs()).max(m[(1, 0)].abs() + m[(1, 1)].abs());
        if !(reach < 4.0 && b.inside(c.x, c.y, reach * h as f64 + 2.0)) {
            return Err(TrackStatus::OutOfImage);
        }
        warp_window(b, c, &m, h, &mut warped);
        let (g, e) = t.residual_sum(&warped);
        error = e;
        let g = Vector6::from(g);
        let (dc, dm) = match (&t.affine_inverse, affine) {
            (Some(inv), true) => {
                let s = inv * g;
                (
                    Vector2::new(s[0], s[1]),
                    Matrix2::new(s[2], s[3], s[4], s[5]),
                )
            }
            _ => (t.shift_inverse * Vector2::new(g[0], g[1]), Matrix2::zeros()),
        };
        // W ← W ∘ W(Δ)⁻¹: M' = M (I + ΔM)⁻¹, c' = c − M' Δc.
        let inc = (Matrix2::identity() + dm)
            .try_inverse()
            .ok_or(TrackStatus::Diverged)?;
        m *= inc;
        let step = m * dc;
        c -= step;
        let moved = step.norm() + (p.half_window as f64) * dm.abs().max();
        if !moved.is_finite() {
            return Err(TrackStatus::Diverged);
        }
        if moved < p.epsilon {
            break;
        }
    }
    Ok((c, if affine { m } else { guess }, error))
}

/// A point's template windows on every level of the pyramid it comes from: built once, they
/// serve every image tracked against that one (a keyframe).
#[derive(Debug, Clone)]
pub struct Prepared {
    pub point: Point2<f64>,
    levels: Vec<Result<Template, TrackStatus>>,
}

impl Prepared {
    #[inline(always)]
    pub fn new(from: &Pyramid, point: Point2<f64>, p: &LkParams) -> Self {
        let levels = (from.levels.iter().enumerate())
            .map(|(level, img)| {
                let s = f64::from(1u32 << level);
                Template::new(
                    img,
                    point.coords / s,
                    p.half_window,
                    level < p.affine_levels,
                )
            })
            .collect();
        Self { point, levels }
    }
}

/// Tracks a prepared point into `to` through the pyramid, coarse to fine, from position `at`
/// and warp `m`; returns the position, the warp and the finest level's mean absolute residual.
#[inline(always)]
fn track_one(
    from: &Prepared,
    to: &Pyramid,
    at: Point2<f64>,
    guess: Matrix2<f64>,
    p: &LkParams,
) -> Result<(Point2<f64>, Matrix2<f64>, f32), TrackStatus> {
    let levels = from.levels.len().min(to.levels.len());
    let (mut c, mut m, mut error) = (at.coords, guess, f32::INFINITY);
    for level in (0..levels).rev() {
        let s = f64::from(1u32 << level);
        let t = from.levels[level].as_ref().map_err(|e| *e)?;
        let (cl, ml, e) = solve_level(t, &to.levels[level], c / s, m, p)?;
        (c, m, error) = (cl * s, ml, e);
    }
    Ok((Point2::from(c), m, error))
}

/// Where to look for a point in the other image: a position and local warp to start from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guess {
    pub from: Point2<f64>,
    pub at: Point2<f64>,
    pub warp: Matrix2<f64>,
}

impl Guess {
    /// No motion expected.
    pub fn still(p: Point2<f64>) -> Self {
        Self {
            from: p,
            at: p,
            warp: Matrix2::identity(),
        }
    }
}

/// Tracks points from one image to the next with a forward–backward check, one thread (run
/// several calls in parallel for more).
pub fn track(from: &Pyramid, to: &Pyramid, points: &[Point2<f64>], p: &LkParams) -> Vec<Track> {
    points
        .iter()
        .map(|&p0| track_point(from, to, Guess::still(p0), p))
        .collect()
}

/// [`track`] from guessed positions and warps (a predicted motion, a rotation about the
/// projection centre).
pub fn track_guided(from: &Pyramid, to: &Pyramid, guesses: &[Guess], p: &LkParams) -> Vec<Track> {
    guesses
        .iter()
        .map(|g| track_point(from, to, *g, p))
        .collect()
}

fn track_point(from: &Pyramid, to: &Pyramid, g: Guess, p: &LkParams) -> Track {
    track_from(from, &Prepared::new(from, g.from, p), to, g.at, g.warp, p)
}

/// Tracks a prepared point of `from` into `to` from position `at` and warp `warp` (a guess, as
/// in [`Guess`]), with the forward–backward check.
#[cfg_attr(
    not(omniservo_scalar),
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))
)]
pub fn track_from(
    from: &Pyramid,
    prepared: &Prepared,
    to: &Pyramid,
    at: Point2<f64>,
    warp: Matrix2<f64>,
    p: &LkParams,
) -> Track {
    let p0 = prepared.point;
    let failed = |status| Track {
        position: p0,
        affine: Matrix2::identity(),
        status,
        fb_error: f64::NAN,
    };
    let finite = [p0.x, p0.y, at.x, at.y].iter().all(|v| v.is_finite())
        && warp.iter().all(|v| v.is_finite());
    if !finite {
        return failed(TrackStatus::OutOfImage);
    }
    let (p1, m, error) = match track_one(prepared, to, at, warp, p) {
        Ok(r) => r,
        Err(s) => return failed(s),
    };
    if error > MAX_WINDOW_ERROR {
        return failed(TrackStatus::Diverged);
    }
    let inv = m.try_inverse().unwrap_or_else(Matrix2::identity);
    // Back from where the prior's inverse puts p1 (p1 itself when no motion was guessed).
    let prior = warp.try_inverse().unwrap_or_else(Matrix2::identity);
    let back_at = p0 + prior * (p1 - at);
    let fb = match track_one(&Prepared::new(to, p1, p), from, back_at, inv, p) {
        Ok((back, _, _)) => (back - p0).norm(),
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
}
