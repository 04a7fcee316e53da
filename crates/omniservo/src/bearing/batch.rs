//! The bearings of many pixels at once, from the camera's batch map of their horizontal
//! directions (see `camera/batch.rs` for why).

use super::{Bearing, CentreSensitivity};
use crate::camera::Projector;
use nalgebra::{Matrix2, Point2, Vector2};

/// Step of the differences in [`CentreSensitivity::of_pixels`], pixels: the truncation of
/// the gradient's central differences is (h/ρ)²/6 ≈ 1e-8 relative at a radius of 50 px, of
/// the curvature's forward cross difference h/ρ, the rounding ~1e-13.
const CENTRE_STEP_PX: f64 = 0.05;

impl Bearing {
    /// [`Bearing::from_pixel`] of every pixel (to rounding; `None` stays `None`), into `out`
    /// (cleared first).
    pub fn from_pixels(
        camera: &Projector,
        pixels: &[Option<Point2<f64>>],
        out: &mut Vec<Option<Bearing>>,
    ) {
        out.clear();
        camera.for_each_direction(pixels, |d| {
            out.push(d.map(|d| Bearing { sin: d.x, cos: d.y }));
        });
    }
}

impl CentreSensitivity {
    /// [`CentreSensitivity::at`] of every pixel (`None` stays `None`, and so does a pixel
    /// whose neighbours a step away have no ray), by differences through the camera's batch
    /// map of directions, into `out` (cleared first); `shifted` is a buffer.
    pub fn of_pixels(
        camera: &Projector,
        pixels: &[Option<Point2<f64>>],
        out: &mut Vec<Option<CentreSensitivity>>,
        shifted: &mut Vec<Option<Point2<f64>>>,
    ) {
        let h = CENTRE_STEP_PX;
        let mut directions = |du: f64, dv: f64| {
            shifted.clear();
            shifted.extend(
                pixels
                    .iter()
                    .map(|p| p.map(|p| Point2::new(p.x + du, p.y + dv))),
            );
            let mut d = Vec::with_capacity(pixels.len());
            camera.for_each_direction(shifted, |x| d.push(x));
            d
        };
        let base = directions(0.0, 0.0);
        let steps =
            [(h, 0.0), (-h, 0.0), (0.0, h), (0.0, -h), (h, h)].map(|(u, v)| directions(u, v));
        out.clear();
        out.extend(base.iter().enumerate().map(|(k, d0)| {
            let d0 = (*d0)?;
            // θ1 − θ0 for directions (sin θ, cos θ): d0_y d1_x − d0_x d1_y (a hair of angle).
            let turn = |s: &Vec<Option<Vector2<f64>>>| s[k].map(|d1| d0.y * d1.x - d0.x * d1.y);
            let [up, um, vp, vm, uv] = [0, 1, 2, 3, 4].map(|i| turn(&steps[i]));
            let (up, um, vp, vm, uv) = (up?, um?, vp?, vm?, uv?);
            let cross = (uv - up - vp) / (h * h);
            Some(CentreSensitivity {
                // The centre moving is the pixel moving the other way: the gradient flips,
                // the curvature does not.
                gradient: -Vector2::new(up - um, vp - vm) / (2.0 * h),
                curvature: Matrix2::new((up + um) / (h * h), cross, cross, (vp + vm) / (h * h)),
            })
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, CameraPreset, DoubleSphereCamera, ImageAxes, Mounted};

    /// A fisheye on a turned mount: the scalar path of a model without lanes.
    fn fisheye() -> Camera {
        Camera::DoubleSphere(Mounted {
            camera: DoubleSphereCamera {
                fx: 160.0,
                fy: 158.0,
                cx: 510.0,
                cy: 384.0,
                xi: -0.2,
                alpha: 0.6,
                width: 1024,
                height: 768,
            },
            axes: ImageAxes {
                rotation: 0.3,
                mirrored: false,
            },
        })
    }

    /// Pixels across the whole image, on the mirror and off it.
    #[test]
    fn bearings_of_pixels_are_the_scalar_bearings() {
        for camera in [CameraPreset::Hyper.camera().into(), fisheye()] {
            let pixels: Vec<Option<Point2<f64>>> = (0..400)
                .map(|k| {
                    let (i, j) = (f64::from(k % 20), f64::from(k / 20));
                    (k % 13 != 0).then(|| Point2::new(i * 53.1 + 2.0, j * 40.3 + 1.5))
                })
                .collect();
            let mut out = Vec::new();
            Bearing::from_pixels(&camera.projector(), &pixels, &mut out);
            let mut seen = 0;
            for (px, got) in pixels.iter().zip(&out) {
                let want = px.and_then(|px| Bearing::from_pixel(&camera, &px));
                assert_eq!(got.is_some(), want.is_some(), "{px:?}");
                if let (Some(a), Some(b)) = (got, want) {
                    assert!((a.retina() - b.retina()).norm() < 1e-12, "{px:?}");
                    seen += 1;
                }
            }
            assert!(seen > 100, "{}: {seen} pixels seen", camera.model());
        }
    }

    /// The batch's differences against the closed form, for the batch path (no distortion)
    /// and the scalar one (distorted), turned and mirrored mounts included.
    #[test]
    fn centre_sensitivities_of_pixels_are_the_scalar_ones() {
        let mut distorted = CameraPreset::Hyper.camera();
        distorted.distortion.k1 = -0.05;
        let mut turned = CameraPreset::Para.camera();
        turned.axes.rotation = 0.4;
        turned.axes.mirrored = true;
        let cameras: [Camera; 4] = [
            CameraPreset::Hyper.camera().into(),
            distorted.into(),
            turned.into(),
            fisheye(),
        ];
        for camera in cameras {
            let pixels: Vec<Option<Point2<f64>>> = (0..400)
                .map(|k| {
                    let (i, j) = (f64::from(k % 20), f64::from(k / 20));
                    (k % 13 != 0).then(|| Point2::new(i * 53.1 + 2.0, j * 40.3 + 1.5))
                })
                .collect();
            let (mut out, mut buffer) = (Vec::new(), Vec::new());
            CentreSensitivity::of_pixels(&camera.projector(), &pixels, &mut out, &mut buffer);
            let mut seen = 0;
            for (px, got) in pixels.iter().zip(&out) {
                let want = px.and_then(|px| CentreSensitivity::at(&camera, &px));
                if let (Some(a), Some(b)) = (got, want) {
                    let g = (a.gradient - b.gradient).norm();
                    assert!(
                        g < 1e-6 * b.gradient.norm(),
                        "{px:?}: {} vs {}",
                        a.gradient,
                        b.gradient
                    );
                    let c = (a.curvature - b.curvature).norm();
                    // The forward cross difference: h/ρ, 0.14 % at ρ = 37 px.
                    assert!(
                        c < 1e-2 * b.curvature.norm(),
                        "{px:?}: {} vs {}",
                        a.curvature,
                        b.curvature
                    );
                    seen += 1;
                }
                // (Where only one has a value is the image's border: the Jacobian's
                // projection back may land a hair outside.)
            }
            assert!(seen > 80, "{seen} pixels on the mirror");
        }
    }
}
