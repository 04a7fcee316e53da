//! Scaramuzza's polynomial model (OCamCalib; Scaramuzza, Martinelli, Siegwart, IROS 2006):
//! the ray through a point of the sensor plane at radius r is (x', y', f(r)) with f a
//! polynomial, the sensor plane tied to the image by an affine map (c, d, e) about the centre.
//! Projection solves the polynomial for r (Newton, bracketed), started from OCamCalib's fitted
//! inverse polynomial, so that both maps are exact inverses of each other.
//!
//! OCamCalib's frame: the first image coordinate is the row, the second the column, and its
//! z points away from the scene (f(0) < 0). Ours: x along u (columns), y along v (rows), z
//! along the optical axis: (x, y, z) = (y_o, x_o, −z_o).

use super::CameraModel;
use nalgebra::{Matrix2x3, Matrix3, Point2, Unit, Vector3};

/// An OCamCalib camera, in our optical frame.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ScaramuzzaCamera {
    /// `f(r) = pol[0] + pol[1] r + pol[2] r² + …` (OCamCalib's `ss`), `pol[0] < 0`.
    pub pol: Vec<f64>,
    /// OCamCalib's fitted inverse, ρ(θ) (`invpol`): only a starting point here.
    pub invpol: Vec<f64>,
    /// The centre as (row, column), pixels, 0-based (OCamCalib's xc, yc).
    pub centre_row: f64,
    pub centre_col: f64,
    /// The affine map [c d; e 1] from the sensor plane to (row, column).
    pub c: f64,
    pub d: f64,
    pub e: f64,
    pub width: u32,
    pub height: u32,
}

fn horner(coeffs: &[f64], x: f64) -> f64 {
    coeffs.iter().rev().fold(0.0, |acc, &a| acc * x + a)
}

fn derivative(coeffs: &[f64], x: f64) -> f64 {
    coeffs
        .iter()
        .enumerate()
        .skip(1)
        .rev()
        .fold(0.0, |acc, (k, &a)| acc * x + k as f64 * a)
}

impl ScaramuzzaCamera {
    /// The name of the first parameter out of range, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        let scalars = [self.centre_row, self.centre_col, self.c, self.d, self.e];
        let all = self.pol.iter().chain(&self.invpol).chain(&scalars);
        if !all.into_iter().all(|x| x.is_finite()) {
            return Err("camera parameters must be finite");
        }
        if self.pol.first().is_none_or(|&a0| a0 >= 0.0) {
            return Err("the polynomial's constant term must be negative (OCamCalib's z)");
        }
        if (self.c - self.d * self.e).abs() < 1e-9 {
            return Err("the affine map c d e is singular (c − d e = 0)");
        }
        if self.width == 0 || self.height == 0 {
            return Err("image width and height must be > 0");
        }
        Ok(())
    }

    /// The largest sensor radius over which the ray's angle from the optical axis still grows
    /// (r f'(r) − f(r) > 0): the map is one-to-one up to it. Scanned to the image's diagonal.
    pub fn max_radius(&self) -> f64 {
        let diagonal = f64::from(self.width).hypot(f64::from(self.height));
        let grows = |r: f64| r * derivative(&self.pol, r) - horner(&self.pol, r) > 0.0;
        let steps = 256;
        let Some(k) = (1..=steps).find(|&k| !grows(diagonal * f64::from(k) / f64::from(steps)))
        else {
            return diagonal;
        };
        let (mut lo, mut hi) = (
            diagonal * f64::from(k - 1) / f64::from(steps),
            diagonal * f64::from(k) / f64::from(steps),
        );
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if grows(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// [`Self::max_radius`], remembered per thread for the last polynomial and image asked:
    /// it takes ~320 polynomial evaluations, and every projection and unprojection asks it
    /// (the struct's fields are public, so it cannot keep it itself).
    fn cached_max_radius(&self) -> f64 {
        type Last = (Vec<u64>, (u32, u32), f64);
        thread_local! {
            static LAST: std::cell::RefCell<Last> =
                const { std::cell::RefCell::new((Vec::new(), (0, 0), f64::NAN)) };
        }
        LAST.with(|last| {
            let mut last = last.borrow_mut();
            let same = last.1 == (self.width, self.height)
                && last.0.len() == self.pol.len()
                && last.0.iter().zip(&self.pol).all(|(a, b)| *a == b.to_bits());
            if !same {
                *last = (
                    self.pol.iter().map(|x| x.to_bits()).collect(),
                    (self.width, self.height),
                    self.max_radius(),
                );
            }
            last.2
        })
    }

    fn in_image(&self, px: &Point2<f64>) -> bool {
        super::in_image((self.width, self.height), px)
    }

    /// Our point in OCamCalib's frame.
    fn to_ocam(p: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(p.y, p.x, -p.z)
    }

    /// The sensor radius of the ray (X, Y, Z) (OCamCalib's frame, n = |(X, Y)| > 0): the root
    /// of g(r) = Z r − n f(r) in (0, max_radius), by Newton's method kept inside a bracket.
    fn radius_of(&self, n: f64, z: f64) -> Option<f64> {
        let r_max = self.cached_max_radius();
        let g = |r: f64| z * r - n * horner(&self.pol, r);
        let (mut lo, mut hi) = (0.0, r_max);
        // g(0) = −n f(0) > 0; beyond the one-to-one range the ray is not seen.
        let at_edge = g(hi);
        if at_edge.is_nan() || at_edge >= 0.0 {
            return None;
        }
        let theta = (z / n).atan();
        let mut r = horner(&self.invpol, theta).clamp(lo, hi);
        for _ in 0..100 {
            let v = g(r);
            if v > 0.0 {
                lo = r;
            } else {
                hi = r;
            }
            let slope = z - n * derivative(&self.pol, r);
            let mut next = r - v / slope;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - r).abs() <= 1e-13 * r_max {
                return Some(next);
            }
            r = next;
        }
        Some(r)
    }

    /// (row, column) of a sensor-plane point.
    fn affine(&self, xp: f64, yp: f64) -> (f64, f64) {
        (
            self.c * xp + self.d * yp + self.centre_row,
            self.e * xp + yp + self.centre_col,
        )
    }
}

impl CameraModel for ScaramuzzaCamera {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        if !(p.iter().all(|x| x.is_finite()) && p.norm() > 0.0) {
            return None;
        }
        let o = Self::to_ocam(p);
        let n = o.x.hypot(o.y);
        let (row, col) = if n > 1e-12 * o.z.abs() {
            let r = self.radius_of(n, o.z)?;
            self.affine(o.x * r / n, o.y * r / n)
        } else if o.z < 0.0 {
            (self.centre_row, self.centre_col)
        } else {
            return None;
        };
        let px = Point2::new(col, row);
        self.in_image(&px).then_some(px)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let (row, col) = (pixel.y - self.centre_row, pixel.x - self.centre_col);
        let inv = 1.0 / (self.c - self.d * self.e);
        let xp = inv * (row - self.d * col);
        let yp = inv * (-self.e * row + self.c * col);
        let r = xp.hypot(yp);
        if !(r.is_finite() && r < self.cached_max_radius()) {
            return None;
        }
        let ray = Vector3::new(yp, xp, -horner(&self.pol, r));
        Some(Unit::new_normalize(ray))
    }

    /// The implicit radius: ∂r/∂(X, Y, Z) = −(−X f/n, −Y f/n, r) / g'(r), g' = Z − n f'(r);
    /// then (x', y') = (X, Y) r / n, the affine map, and our axes.
    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        self.project(p)?;
        let o = Self::to_ocam(p);
        let (x, y, z) = (o.x, o.y, o.z);
        let n = x.hypot(y);
        let d_plane = if n > 1e-12 * z.abs() {
            let r = self.radius_of(n, z)?;
            let f = horner(&self.pol, r);
            let slope = z - n * derivative(&self.pol, r);
            let dr = -Vector3::new(-x * f / n, -y * f / n, r) / slope;
            let n3 = n * n * n;
            let dxp = Vector3::new(r / n - x * x * r / n3, -x * y * r / n3, 0.0) + dr * (x / n);
            let dyp = Vector3::new(-x * y * r / n3, r / n - y * y * r / n3, 0.0) + dr * (y / n);
            Matrix2x3::from_rows(&[dxp.transpose(), dyp.transpose()])
        } else {
            // On the axis r = n f(0) / Z to first order.
            let k = horner(&self.pol, 0.0) / z;
            Matrix2x3::new(k, 0.0, 0.0, 0.0, k, 0.0)
        };
        let affine = nalgebra::Matrix2::new(self.c, self.d, self.e, 1.0);
        let row_col = affine * d_plane;
        let axes = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
        // (u, v) = (column, row).
        let uv = Matrix2x3::from_rows(&[row_col.row(1).into_owned(), row_col.row(0).into_owned()]);
        Some(uv * axes)
    }
}
