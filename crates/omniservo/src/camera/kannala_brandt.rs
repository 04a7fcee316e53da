//! The Kannala–Brandt model (PAMI 2006) with four coefficients (KB4: Basalt's `kb4`, OpenCV's
//! fisheye, Kalibr's `equidistant`): the image radius is a polynomial in the angle from the
//! optical axis, θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸). Unprojection solves it for θ by
//! Newton's method.

use super::CameraModel;
use nalgebra::{Matrix2x3, Point2, Unit, Vector3};

/// A KB4 camera, in its optical frame (x along u, y along v, z along the optical axis), the
/// robot frame of a camera mounted as our default.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct KannalaBrandtCamera {
    /// Focal lengths, pixels.
    pub fx: f64,
    pub fy: f64,
    /// Principal point, pixels (the top-left pixel's centre at (0, 0)).
    pub cx: f64,
    pub cy: f64,
    /// k1 … k4.
    pub k: [f64; 4],
    pub width: u32,
    pub height: u32,
}

/// Newton iterations of the unprojection at most.
const NEWTON: usize = 20;

impl KannalaBrandtCamera {
    /// The name of the first parameter out of range, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        let [k1, k2, k3, k4] = self.k;
        let all = [self.fx, self.fy, self.cx, self.cy, k1, k2, k3, k4];
        super::check_pinhole(&all, (self.fx, self.fy), (self.width, self.height))
    }

    /// θ_d(θ) and its derivative.
    fn radius(&self, theta: f64) -> (f64, f64) {
        let [k1, k2, k3, k4] = self.k;
        let t2 = theta * theta;
        let poly = 1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4)));
        let slope = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
        (theta * poly, slope)
    }

    /// The model is one-to-one where θ_d grows with θ: up to where its slope first reaches
    /// zero (64 steps to bracket it, then bisection), at most π.
    pub fn max_angle(&self) -> f64 {
        let pi = std::f64::consts::PI;
        let slope = |t: f64| self.radius(t).1;
        let steps = 64;
        let Some(k) = (1..=steps).find(|&k| slope(pi * f64::from(k) / f64::from(steps)) <= 0.0)
        else {
            return pi;
        };
        let (mut lo, mut hi) = (
            pi * f64::from(k - 1) / f64::from(steps),
            pi * f64::from(k) / f64::from(steps),
        );
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if slope(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    fn valid_angle(&self, theta: f64) -> bool {
        theta >= 0.0 && theta < self.cached_max_angle()
    }

    /// [`Self::max_angle`], remembered per thread for the last coefficients asked: it takes
    /// ~130 polynomial evaluations, and every projection and unprojection asks it (the
    /// struct's fields are public, so it cannot keep it itself).
    fn cached_max_angle(&self) -> f64 {
        thread_local! {
            static LAST: std::cell::Cell<([u64; 4], f64)> =
                const { std::cell::Cell::new(([u64::MAX; 4], f64::NAN)) };
        }
        let key = self.k.map(f64::to_bits);
        LAST.with(|last| match last.get() {
            (k, angle) if k == key => angle,
            _ => {
                let angle = self.max_angle();
                last.set((key, angle));
                angle
            }
        })
    }

    fn in_image(&self, px: &Point2<f64>) -> bool {
        super::in_image((self.width, self.height), px)
    }
}

impl CameraModel for KannalaBrandtCamera {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        if !(p.iter().all(|x| x.is_finite()) && p.norm() > 0.0) {
            return None;
        }
        let r = p.x.hypot(p.y);
        let theta = r.atan2(p.z);
        if !self.valid_angle(theta) {
            return None;
        }
        let (td, _) = self.radius(theta);
        // On the axis θ_d / r → 1 / z.
        let scale = if r > 1e-300 { td / r } else { 1.0 / p.z };
        let px = Point2::new(
            self.fx * scale * p.x + self.cx,
            self.fy * scale * p.y + self.cy,
        );
        self.in_image(&px).then_some(px)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let mx = (pixel.x - self.cx) / self.fx;
        let my = (pixel.y - self.cy) / self.fy;
        let td = mx.hypot(my);
        if !td.is_finite() {
            return None;
        }
        if td == 0.0 {
            return Some(Vector3::z_axis());
        }
        let mut theta = td;
        for _ in 0..NEWTON {
            let (f, slope) = self.radius(theta);
            if slope.is_nan() || slope <= 0.0 {
                return None;
            }
            let step = (f - td) / slope;
            theta -= step;
            if step.abs() < 1e-15 * theta.abs().max(1.0) {
                break;
            }
        }
        if !(self.valid_angle(theta) && (self.radius(theta).0 - td).abs() < 1e-12 * td.max(1.0)) {
            return None;
        }
        let s = theta.sin() / td;
        Some(Unit::new_normalize(Vector3::new(
            s * mx,
            s * my,
            theta.cos(),
        )))
    }

    /// u = fx θ_d(θ) x / r + cx with θ = atan2(r, z): ∂θ/∂p = (z x / r, z y / r, −r) / |p|²,
    /// ∂(x / r)/∂(x, y) = (y², −x y) / r³; on the axis, fx / z.
    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        self.project(p)?;
        let r = p.x.hypot(p.y);
        if r < 1e-12 * p.z.abs() {
            return Some(Matrix2x3::new(
                self.fx / p.z,
                0.0,
                0.0,
                0.0,
                self.fy / p.z,
                0.0,
            ));
        }
        let n2 = p.norm_squared();
        let theta = r.atan2(p.z);
        let (td, slope) = self.radius(theta);
        let dtheta = Vector3::new(p.z * p.x / r, p.z * p.y / r, -r) / n2;
        let r3 = r * r * r;
        let dx_r = Vector3::new(p.y * p.y, -p.x * p.y, 0.0) / r3;
        let dy_r = Vector3::new(-p.x * p.y, p.x * p.x, 0.0) / r3;
        let du = self.fx * (slope * dtheta * (p.x / r) + td * dx_r);
        let dv = self.fy * (slope * dtheta * (p.y / r) + td * dy_r);
        Some(Matrix2x3::from_rows(&[du.transpose(), dv.transpose()]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A polynomial that turns back (k1 < 0): the valid angles end where θ_d stops growing,
    /// and a ray beyond is refused rather than folded back into the image.
    #[test]
    fn angles_past_the_polynomials_turn_are_refused() {
        let c = KannalaBrandtCamera {
            fx: 100.0,
            fy: 100.0,
            cx: 500.0,
            cy: 500.0,
            k: [-0.2, 0.0, 0.0, 0.0],
            width: 1000,
            height: 1000,
        };
        // θ_d' = 1 − 0.6 θ² = 0 at θ = 1/√0.6.
        let max = c.max_angle();
        assert!((max - (1.0f64 / 0.6).sqrt()).abs() < 1e-12, "{max}");
        let at = |t: f64| Vector3::new(t.sin(), 0.0, t.cos());
        assert!(c.project(&at(max - 0.01)).is_some());
        assert!(c.project(&at(max + 0.01)).is_none());
        let plain = KannalaBrandtCamera { k: [0.0; 4], ..c };
        assert_eq!(plain.max_angle(), std::f64::consts::PI);
    }
}
