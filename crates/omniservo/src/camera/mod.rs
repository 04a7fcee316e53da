//! Central camera models: pixel ↔ unit ray in the robot frame.
//!
//! The camera looks up, its optical axis on the robot's rotation axis. Rays are expressed in
//! the robot frame (x right, y forward, z up); a model owns any mirroring or rotation between
//! its image axes and the robot axes, so nothing downstream knows about it.

mod any;
mod batch;
mod double_sphere;
mod eucm;
mod kannala_brandt;
mod mount;
mod preset;
mod scaramuzza;
mod unified;

pub use any::{Camera, Projector};
pub use double_sphere::DoubleSphereCamera;
pub use eucm::EucmCamera;
pub use kannala_brandt::KannalaBrandtCamera;
pub use mount::Mounted;
pub use preset::CameraPreset;
pub use scaramuzza::ScaramuzzaCamera;
pub use unified::{Distortion, ImageAxes, UnifiedCamera, UnifiedProjector};

use nalgebra::{Matrix2x3, Matrix3, Matrix3x2, Point2, Unit, Vector3};

/// Whether a pixel lies on an image of `width` × `height` (pixel centres 0 … size − 1).
pub(crate) fn in_image((width, height): (u32, u32), px: &Point2<f64>) -> bool {
    (0.0..=f64::from(width) - 1.0).contains(&px.x)
        && (0.0..=f64::from(height) - 1.0).contains(&px.y)
}

/// The checks every pinhole-like model shares: its parameters finite, positive focal
/// lengths, a non-empty image. The name of the first failed one.
pub(crate) fn check_pinhole(
    params: &[f64],
    (fx, fy): (f64, f64),
    (width, height): (u32, u32),
) -> Result<(), &'static str> {
    if !params.iter().all(|x| x.is_finite()) {
        return Err("camera parameters must be finite");
    }
    if fx <= 0.0 || fy <= 0.0 {
        return Err("fx and fy must be > 0");
    }
    if width == 0 || height == 0 {
        return Err("image width and height must be > 0");
    }
    Ok(())
}

/// A central camera: the two maps between pixels and rays.
pub trait CameraModel {
    /// The pixel (top-left pixel centre at (0, 0)) where a point seen from the camera centre
    /// at `p` (robot frame, metres) lands, or `None` when it is outside the field of view or
    /// the image.
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>>;

    /// The unit ray (robot frame) through a pixel, or `None` outside the valid image region.
    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>>;

    /// ∂pixel/∂p (2 × 3) at a point the camera sees, `None` where [`CameraModel::project`]
    /// is. Our models give it in closed form; the default is central differences (step
    /// 1e-6 of |p|), for models of users' own.
    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        let h = 1e-6 * p.norm();
        let mut j = Matrix2x3::zeros();
        for k in 0..3 {
            let e = Vector3::ith(k, h);
            let d = self.project(&(p + e))? - self.project(&(p - e))?;
            j.set_column(k, &(d / (2.0 * h)));
        }
        Some(j)
    }

    /// ∂ray/∂pixel (3 × 2) of the unit ray through a pixel: from the projection's Jacobian
    /// at that ray by the inverse function theorem (J_project J = I, and rᵀ J = 0 for a
    /// unit ray r), so it is as exact as [`CameraModel::project_jacobian`].
    fn unproject_jacobian(&self, pixel: &Point2<f64>) -> Option<Matrix3x2<f64>> {
        let r = self.unproject(pixel)?;
        let jp = self.project_jacobian(&r)?;
        let m = Matrix3::from_rows(&[
            jp.row(0).into_owned(),
            jp.row(1).into_owned(),
            r.transpose(),
        ]);
        let inv = m.try_inverse()?;
        let j = inv.fixed_columns::<2>(0).into_owned();
        j.iter().all(|x| x.is_finite()).then_some(j)
    }
}
