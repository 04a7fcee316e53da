//! A model in its optical frame, mounted on the robot: the calibration tools' models know
//! nothing of the robot, the mount (ours, from the TOML) turns their rays into its frame.

use super::{CameraModel, ImageAxes};
use nalgebra::{Matrix2x3, Matrix3, Matrix3x2, Point2, Unit, Vector2, Vector3};

/// A camera `C` (optical frame: x along u, y along v, z along the optical axis) whose image
/// axes sit on the robot as `axes` say, its optical axis up. The identity mount is the
/// optical frame itself.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Mounted<C> {
    pub camera: C,
    pub axes: ImageAxes,
}

impl<C> Mounted<C> {
    /// `camera` on the identity mount.
    pub fn new(camera: C) -> Self {
        Self {
            camera,
            axes: ImageAxes::default(),
        }
    }

    /// The robot frame → optical frame map (a rotation about z, maybe a mirror of x).
    fn to_optical(&self) -> Matrix3<f64> {
        let s = self.axes.sensor_matrix();
        Matrix3::new(
            s[(0, 0)],
            s[(0, 1)],
            0.0,
            s[(1, 0)],
            s[(1, 1)],
            0.0,
            0.0,
            0.0,
            1.0,
        )
    }
}

impl<C: CameraModel> CameraModel for Mounted<C> {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        let xy = self.axes.to_sensor(Vector2::new(p.x, p.y));
        self.camera.project(&Vector3::new(xy.x, xy.y, p.z))
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let r = self.camera.unproject(pixel)?;
        let xy = self.axes.to_robot(Vector2::new(r.x, r.y));
        // The mount is orthogonal: the ray stays a unit one.
        Some(Unit::new_unchecked(Vector3::new(xy.x, xy.y, r.z)))
    }

    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        let m = self.to_optical();
        Some(self.camera.project_jacobian(&(m * p))? * m)
    }

    fn unproject_jacobian(&self, pixel: &Point2<f64>) -> Option<Matrix3x2<f64>> {
        // The inverse of an orthogonal map is its transpose.
        Some(self.to_optical().transpose() * self.camera.unproject_jacobian(pixel)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::DoubleSphereCamera;

    fn camera() -> DoubleSphereCamera {
        DoubleSphereCamera {
            fx: 160.0,
            fy: 158.0,
            cx: 255.0,
            cy: 253.0,
            xi: -0.2,
            alpha: 0.6,
            width: 512,
            height: 512,
        }
    }

    /// A mount turned a quarter turn and mirrored: rays round-trip, the pixel of a ray is
    /// the optical camera's pixel of the ray turned back, and the Jacobians match central
    /// differences.
    #[test]
    fn a_turned_mirrored_mount_maps_rays_through_the_optical_camera() {
        let axes = ImageAxes {
            rotation: 0.7,
            mirrored: true,
        };
        let mounted = Mounted {
            camera: camera(),
            axes,
        };
        let p = Vector3::new(0.3, -0.8, 0.4);
        let px = mounted.project(&p).unwrap();
        let xy = axes.to_sensor(Vector2::new(p.x, p.y));
        let optical = camera().project(&Vector3::new(xy.x, xy.y, p.z)).unwrap();
        assert!((px - optical).norm() < 1e-12);
        let back = mounted.unproject(&px).unwrap();
        assert!((back.into_inner() - p.normalize()).norm() < 1e-12);
        let j = mounted.project_jacobian(&p).unwrap();
        let h = 1e-6;
        for k in 0..3 {
            let e = Vector3::ith(k, h);
            let d = (mounted.project(&(p + e)).unwrap() - mounted.project(&(p - e)).unwrap())
                / (2.0 * h);
            assert!((j.column(k) - d).norm() < 1e-6 * j.norm(), "column {k}");
        }
        let ju = mounted.unproject_jacobian(&px).unwrap();
        for k in 0..2 {
            let e = Vector2::ith(k, h);
            let d = (mounted.unproject(&(px + e)).unwrap().into_inner()
                - mounted.unproject(&(px - e)).unwrap().into_inner())
                / (2.0 * h);
            assert!((ju.column(k) - d).norm() < 1e-6 * ju.norm(), "column {k}");
        }
    }
}
