//! The extended unified camera model (Khomutenko, Garcia, Martinet, RA-L 2016; Basalt's
//! `eucm`): the unified model with its sphere turned into an ellipsoid by β. Closed-form both
//! ways.

use super::CameraModel;
use nalgebra::{Matrix2x3, Point2, Unit, Vector3};

/// An EUCM camera, in its optical frame (x along u, y along v, z along the optical axis),
/// the robot frame of a camera mounted as our default.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EucmCamera {
    /// Focal lengths, pixels.
    pub fx: f64,
    pub fy: f64,
    /// Principal point, pixels (the top-left pixel's centre at (0, 0)).
    pub cx: f64,
    pub cy: f64,
    /// In [0, 1]: 0 a pinhole, 0.5 with β = 1 the unified model with ξ = 1.
    pub alpha: f64,
    /// The ellipsoid's shape (> 0; 1: a sphere).
    pub beta: f64,
    pub width: u32,
    pub height: u32,
}

impl EucmCamera {
    /// The name of the first parameter out of range, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        let all = [self.fx, self.fy, self.cx, self.cy, self.alpha, self.beta];
        super::check_pinhole(&all, (self.fx, self.fy), (self.width, self.height))?;
        if !(0.0..=1.0).contains(&self.alpha) {
            return Err("alpha must be in [0, 1]");
        }
        if self.beta <= 0.0 {
            return Err("beta must be > 0");
        }
        Ok(())
    }

    /// ρ = √(β(x² + y²) + z²) and the denominator α ρ + (1 − α) z; `None` outside the
    /// model's domain (z > −w ρ).
    fn terms(&self, p: &Vector3<f64>) -> Option<(f64, f64)> {
        let a = self.alpha;
        if !(p.iter().all(|x| x.is_finite()) && p.norm() > 0.0) {
            return None;
        }
        let rho = (self.beta * (p.x * p.x + p.y * p.y) + p.z * p.z).sqrt();
        let den = a * rho + (1.0 - a) * p.z;
        let w = if a <= 0.5 {
            a / (1.0 - a)
        } else {
            (1.0 - a) / a
        };
        (p.z > -w * rho && den > 0.0).then_some((rho, den))
    }

    fn in_image(&self, px: &Point2<f64>) -> bool {
        super::in_image((self.width, self.height), px)
    }
}

impl CameraModel for EucmCamera {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        let (_, den) = self.terms(p)?;
        let px = Point2::new(self.fx * p.x / den + self.cx, self.fy * p.y / den + self.cy);
        self.in_image(&px).then_some(px)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let (a, b) = (self.alpha, self.beta);
        let mx = (pixel.x - self.cx) / self.fx;
        let my = (pixel.y - self.cy) / self.fy;
        let r2 = mx * mx + my * my;
        let inner = 1.0 - (2.0 * a - 1.0) * b * r2;
        if inner.is_nan() || inner < 0.0 {
            return None;
        }
        let mz = (1.0 - b * a * a * r2) / (a * inner.sqrt() + 1.0 - a);
        let ray = Vector3::new(mx, my, mz);
        self.terms(&ray)?;
        Some(Unit::new_normalize(ray))
    }

    /// ∂u/∂p = fx (e_x den − x ∂den)/den², ∂den = α (β x, β y, z)/ρ + (1 − α) e_z.
    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        self.project(p)?;
        let (rho, den) = self.terms(p)?;
        let (a, b) = (self.alpha, self.beta);
        let dden = a * Vector3::new(b * p.x, b * p.y, p.z) / rho + (1.0 - a) * Vector3::z();
        let row =
            |f: f64, e: Vector3<f64>, c: f64| (f * (e * den - c * dden) / (den * den)).transpose();
        Some(Matrix2x3::from_rows(&[
            row(self.fx, Vector3::x(), p.x),
            row(self.fy, Vector3::y(), p.y),
        ]))
    }
}
