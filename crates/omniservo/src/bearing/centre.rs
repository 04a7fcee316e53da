//! How a bearing moves with the projection centre: what lets the robust law estimate a
//! centre offset with the poses and depths (docs/robust-law.md, "The projection centre").

use super::{Bearing, BearingTriplet};
use crate::camera::CameraModel;
use nalgebra::{Matrix2, Point2, Vector2};

/// How the bearing read at a pixel turns when the principal point the camera is believed to
/// have moves by δ pixels: θ(c + δ) ≈ θ(c) + g·δ + ½ δᵀHδ. Every model here maps p − c, so g
/// and H are −∂θ/∂p and ∂²θ/∂p². The second order matters: at 10 px off and a radius of
/// 150 px the first alone leaves ~2 mrad, twice a pixel of noise.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CentreSensitivity {
    /// g, radians per pixel.
    pub gradient: Vector2<f64>,
    /// H, radians per pixel² (symmetric).
    pub curvature: Matrix2<f64>,
}

/// Step of the differences of the bearing's gradient in [`CentreSensitivity::at`], pixels.
const CURVATURE_STEP_PX: f64 = 0.01;

impl CentreSensitivity {
    /// At `pixel` through `camera`: the gradient from its unprojection's Jacobian, the
    /// curvature by central differences of it; `None` outside the valid image (or a step
    /// from its edge) or straight up or down (no bearing).
    pub fn at<C: CameraModel + ?Sized>(camera: &C, pixel: &Point2<f64>) -> Option<Self> {
        let h = CURVATURE_STEP_PX;
        let du = Vector2::new(h, 0.0);
        let dv = Vector2::new(0.0, h);
        let hu = (pixel_gradient(camera, &(pixel + du))? - pixel_gradient(camera, &(pixel - du))?)
            / (2.0 * h);
        let hv = (pixel_gradient(camera, &(pixel + dv))? - pixel_gradient(camera, &(pixel - dv))?)
            / (2.0 * h);
        let cross = 0.5 * (hu.y + hv.x);
        let me = Self {
            gradient: -pixel_gradient(camera, pixel)?,
            curvature: Matrix2::new(hu.x, cross, cross, hv.y),
        };
        me.is_finite().then_some(me)
    }

    fn is_finite(&self) -> bool {
        self.gradient
            .iter()
            .chain(self.curvature.iter())
            .all(|x| x.is_finite())
    }

    /// The turn of the bearing for an offset of `offset` pixels (to second order).
    pub fn turn(&self, offset: &Vector2<f64>) -> f64 {
        self.gradient.dot(offset) + 0.5 * offset.dot(&(self.curvature * offset))
    }

    /// ∂turn/∂offset at `offset`.
    pub fn slope(&self, offset: &Vector2<f64>) -> Vector2<f64> {
        self.gradient + self.curvature * offset
    }

    /// `bearing` as read with the principal point moved by `offset` pixels.
    pub fn shift(&self, bearing: Bearing, offset: &Vector2<f64>) -> Bearing {
        bearing.turned(self.turn(offset))
    }
}

/// ∂θ/∂pixel from the camera's Jacobian: θ = atan2(x, y) of the ray r, so
/// ∂θ/∂(x, y) = (y, −x)/(x² + y²).
fn pixel_gradient<C: CameraModel + ?Sized>(
    camera: &C,
    pixel: &Point2<f64>,
) -> Option<Vector2<f64>> {
    let r = camera.unproject(pixel)?;
    let j = camera.unproject_jacobian(pixel)?;
    let n2 = r.x * r.x + r.y * r.y;
    if n2.is_nan() || n2 <= 0.0 {
        return None;
    }
    let dtheta = Vector2::new(r.y, -r.x) / n2;
    Some(j.fixed_rows::<2>(0).transpose() * dtheta)
}

/// The [`CentreSensitivity`] of each bearing of a [`BearingTriplet`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TripletSensitivity {
    pub initial: CentreSensitivity,
    pub current: CentreSensitivity,
    pub target: CentreSensitivity,
}

impl TripletSensitivity {
    /// `t` as read with the principal point moved by `offset` pixels.
    pub fn shift(&self, t: &BearingTriplet, offset: &Vector2<f64>) -> BearingTriplet {
        BearingTriplet::new(
            self.initial.shift(t.initial, offset),
            self.current.shift(t.current, offset),
            self.target.shift(t.target, offset),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{CameraPreset, UnifiedCamera};

    /// Against the bearing read through a camera whose centre really moved, for the three
    /// presets and a distorted, turned and mirrored camera: the gradient is the derivative
    /// (central differences), and `shift` by 10 px lands within the third order, far closer
    /// than the gradient alone.
    #[test]
    fn the_sensitivity_is_the_bearings_derivative_in_the_centre() {
        let mut distorted = CameraPreset::Hyper.camera();
        distorted.distortion.k1 = -0.05;
        distorted.distortion.p2 = 0.002;
        distorted.axes.rotation = 0.7;
        distorted.axes.mirrored = true;
        let cameras: Vec<UnifiedCamera> = [
            CameraPreset::Hyper,
            CameraPreset::Para,
            CameraPreset::Fisheye,
        ]
        .iter()
        .map(|p| p.camera())
        .chain([distorted])
        .collect();
        let moved = |c: &UnifiedCamera, du: f64, dv: f64| UnifiedCamera {
            u0: c.u0 + du,
            v0: c.v0 + dv,
            ..*c
        };
        let mut checked = 0;
        let mut errors = (0.0, 0.0);
        for camera in &cameras {
            for k in 0..40 {
                let a = f64::from(k) * 0.157;
                let r = 120.0 + f64::from(k % 5) * 50.0;
                let px = Point2::new(camera.u0 + r * a.cos(), camera.v0 + r * a.sin());
                let Some(s) = CentreSensitivity::at(camera, &px) else {
                    continue;
                };
                let b = |du, dv| Bearing::from_pixel(&moved(camera, du, dv), &px);
                let h = 1e-4;
                let (Some(up), Some(um), Some(vp), Some(vm)) =
                    (b(h, 0.0), b(-h, 0.0), b(0.0, h), b(0.0, -h))
                else {
                    continue;
                };
                let diff = |a: Bearing, b: Bearing| {
                    (a.radians() - b.radians() + 3.0 * std::f64::consts::PI)
                        .rem_euclid(2.0 * std::f64::consts::PI)
                        - std::f64::consts::PI
                };
                let fd = Vector2::new(diff(up, um), diff(vp, vm)) / (2.0 * h);
                assert!(
                    (fd - s.gradient).norm() < 1e-6 * s.gradient.norm(),
                    "{fd} vs {}",
                    s.gradient
                );
                // 10 px off: to second order, the error is third order in offset/radius.
                let base = Bearing::from_pixel(camera, &px).unwrap();
                for offset in [Vector2::new(10.0, 0.0), Vector2::new(-6.0, 8.0)] {
                    let Some(exact) = b(offset.x, offset.y) else {
                        continue;
                    };
                    let first = base.turned(s.gradient.dot(&offset));
                    let second = s.shift(base, &offset);
                    let scale = (offset.norm() / r).powi(3);
                    assert!(
                        diff(second, exact).abs() < 2.0 * scale,
                        "{} vs {scale}",
                        diff(second, exact)
                    );
                    errors.0 += diff(first, exact).abs();
                    errors.1 += diff(second, exact).abs();
                }
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked} pixels checked");
        assert!(
            errors.1 < 0.1 * errors.0,
            "second order {} vs first {}",
            errors.1,
            errors.0
        );
    }
}
