//! Bearings: the only measurement the method uses.

mod bundle;
mod resect;
mod three_view;
mod triangulate;
mod triplet;

pub use bundle::{Bundle, View};
pub use resect::{resect, Loss, Resection};
pub use three_view::{refine_three_view, ThreeView};
pub use triangulate::{ray_direction, triangulate, Triangulated};
pub use triplet::BearingTriplet;

use crate::camera::CameraModel;
use crate::geometry::Pose2;
use nalgebra::{Point2, Vector2, Vector3};

/// A bearing angle θ in radians, measured from the robot's forward axis, positive toward its
/// right: θ = atan2(p_x, p_y) for a feature at p in the robot frame. θ and θ + π are the same
/// point of the 1D projective retina m = (sin θ, cos θ).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Bearing(pub f64);

impl Bearing {
    pub fn radians(self) -> f64 {
        self.0
    }

    /// The bearing of a direction (right, forward) in the robot frame.
    pub fn from_local(p: Vector2<f64>) -> Self {
        Self(p.x.atan2(p.y))
    }

    /// The bearing of a ray in the robot frame (its vertical component is ignored).
    pub fn from_ray(ray: &Vector3<f64>) -> Self {
        Self(ray.x.atan2(ray.y))
    }

    /// The bearing under which a robot at `pose` sees a world point on the plane.
    pub fn of_point(pose: &Pose2, point: &Point2<f64>) -> Self {
        Self::from_local(pose.to_local(point))
    }

    /// The bearing of a pixel through the camera's projection centre, or `None` outside the
    /// camera's valid image region.
    pub fn from_pixel<C: CameraModel + ?Sized>(camera: &C, pixel: &Point2<f64>) -> Option<Self> {
        camera.unproject(pixel).map(|r| Self::from_ray(&r))
    }

    /// The point m = (sin θ, cos θ) on the 1D virtual retina (§2.2).
    pub fn retina(self) -> Vector2<f64> {
        let (s, c) = self.0.sin_cos();
        Vector2::new(s, c)
    }

    pub fn is_finite(self) -> bool {
        self.0.is_finite()
    }
}

/// Measured minus seen bearing, radians, for a measured bearing given as its retina point
/// (sin θ, cos θ) and a seen direction `local` (right, forward; any length): the atan2 of
/// their difference's sine and cosine, with no trigonometry when it is small.
pub(crate) fn bearing_residual(measured: Vector2<f64>, local: Vector2<f64>) -> f64 {
    let (m, l) = (measured, local);
    crate::geometry::angle_atan2(m.x * l.y - m.y * l.x, m.x * l.x + m.y * l.y)
}
