//! The double sphere model (Usenko, Demmel, Cremers, 3DV 2018; Basalt's `ds`): a point is put
//! on a first unit sphere, moved by ξ along the optical axis onto a second one, and
//! projected through a pinhole displaced by α/(1 − α). Closed-form both ways.

use super::CameraModel;
use nalgebra::{Matrix2x3, Point2, Unit, Vector3};

/// A double sphere camera, in its optical frame (x along u, y along v, z along the optical
/// axis), which is the robot frame of a camera mounted as our default (optical axis up,
/// image u along the robot's right).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct DoubleSphereCamera {
    /// Focal lengths, pixels.
    pub fx: f64,
    pub fy: f64,
    /// Principal point, pixels (the top-left pixel's centre at (0, 0)).
    pub cx: f64,
    pub cy: f64,
    /// The spheres' offset.
    pub xi: f64,
    /// The pinhole's place, in [0, 1].
    pub alpha: f64,
    pub width: u32,
    pub height: u32,
}

impl DoubleSphereCamera {
    /// The name of the first parameter out of range, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        let all = [self.fx, self.fy, self.cx, self.cy, self.xi, self.alpha];
        super::check_pinhole(&all, (self.fx, self.fy), (self.width, self.height))?;
        if !(0.0..=1.0).contains(&self.alpha) {
            return Err("alpha must be in [0, 1]");
        }
        Ok(())
    }

    /// The pieces of a projection: d1 = |p|, k = ξ d1 + z, d2 = |(x, y, k)|, the
    /// denominator α d2 + (1 − α) k; `None` outside the model's domain (z > −w2 d1).
    fn terms(&self, p: &Vector3<f64>) -> Option<(f64, f64, f64, f64)> {
        let (xi, a) = (self.xi, self.alpha);
        let d1 = p.norm();
        if !(d1.is_finite() && d1 > 0.0) {
            return None;
        }
        let w1 = if a <= 0.5 {
            a / (1.0 - a)
        } else {
            (1.0 - a) / a
        };
        let w2 = (w1 + xi) / (2.0 * w1 * xi + xi * xi + 1.0).sqrt();
        let k = xi * d1 + p.z;
        let d2 = (p.x * p.x + p.y * p.y + k * k).sqrt();
        let den = a * d2 + (1.0 - a) * k;
        (p.z > -w2 * d1 && den > 0.0).then_some((d1, k, d2, den))
    }

    fn in_image(&self, px: &Point2<f64>) -> bool {
        super::in_image((self.width, self.height), px)
    }
}

impl CameraModel for DoubleSphereCamera {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        let (_, _, _, den) = self.terms(p)?;
        let px = Point2::new(self.fx * p.x / den + self.cx, self.fy * p.y / den + self.cy);
        self.in_image(&px).then_some(px)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let (xi, a) = (self.xi, self.alpha);
        let mx = (pixel.x - self.cx) / self.fx;
        let my = (pixel.y - self.cy) / self.fy;
        let r2 = mx * mx + my * my;
        let inner = 1.0 - (2.0 * a - 1.0) * r2;
        if inner.is_nan() || inner < 0.0 {
            return None;
        }
        let mz = (1.0 - a * a * r2) / (a * inner.sqrt() + 1.0 - a);
        let t = mz * mz + (1.0 - xi * xi) * r2;
        if t.is_nan() || t < 0.0 {
            return None;
        }
        let c = (mz * xi + t.sqrt()) / (mz * mz + r2);
        let ray = Vector3::new(c * mx, c * my, c * mz - xi);
        self.terms(&ray)?;
        let n = ray.norm();
        (n.is_finite() && n > 0.0).then(|| Unit::new_normalize(ray))
    }

    /// ∂u/∂p = fx (e_x den − x ∂den)/den², with ∂den = α ∂d2 + (1 − α) ∂k,
    /// ∂k = ξ p/d1 + e_z, ∂d2 = ((x, y, 0) + k ∂k)/d2.
    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        self.project(p)?;
        let (d1, k, d2, den) = self.terms(p)?;
        let dk = self.xi * p / d1 + Vector3::z();
        let dd2 = (Vector3::new(p.x, p.y, 0.0) + k * dk) / d2;
        let dden = self.alpha * dd2 + (1.0 - self.alpha) * dk;
        let row =
            |f: f64, e: Vector3<f64>, c: f64| (f * (e * den - c * dden) / (den * den)).transpose();
        Some(Matrix2x3::from_rows(&[
            row(self.fx, Vector3::x(), p.x),
            row(self.fy, Vector3::y(), p.y),
        ]))
    }
}
