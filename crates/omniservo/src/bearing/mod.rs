//! Bearings: the only measurement the method uses.

mod batch;
mod bundle;
mod centre;
mod frame;
mod homography;
mod resect;
mod resect_linear;
mod three_view;
mod triangulate;
mod triplet;

pub use bundle::{Bundle, View};
pub use centre::{CentreSensitivity, TripletSensitivity};
pub use homography::{BearingPair, Homography1D, Plane, PlaneInThreeViews};
pub use resect::{resect, Loss, Resection, Resector};
pub use resect_linear::{geometry_from_drive, resect_linear};
pub use three_view::{refine_three_view, ThreeView};
pub use triangulate::{ray_direction, triangulate, Triangulated};
pub use triplet::BearingTriplet;

use crate::camera::CameraModel;
use crate::geometry::Pose2;
use nalgebra::{Point2, Vector2, Vector3};

/// A bearing θ, measured from the robot's forward axis, positive toward its right:
/// θ = atan2(p_x, p_y) for a feature at p in the robot frame. Kept as its point on the 1D
/// projective retina m = (sin θ, cos θ) (§2.2), which is what the camera gives (a direction)
/// and what the tensor and the resection use, so no trigonometry runs per measurement; the
/// angle is computed when asked. θ and θ + π are the same point of the retina.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(from = "f64", into = "f64"))]
pub struct Bearing {
    sin: f64,
    cos: f64,
}

impl Default for Bearing {
    /// Straight ahead.
    fn default() -> Self {
        Self { sin: 0.0, cos: 1.0 }
    }
}

impl From<f64> for Bearing {
    fn from(radians: f64) -> Self {
        Self::new(radians)
    }
}

impl From<Bearing> for f64 {
    fn from(b: Bearing) -> Self {
        b.radians()
    }
}

impl Bearing {
    /// The bearing of angle `radians`.
    pub fn new(radians: f64) -> Self {
        let (sin, cos) = radians.sin_cos();
        Self { sin, cos }
    }

    /// The angle in (−π, π].
    pub fn radians(self) -> f64 {
        self.sin.atan2(self.cos)
    }

    /// This bearing turned by `radians` (toward the right for positive angles).
    pub fn turned(self, radians: f64) -> Self {
        let (s, c) = radians.sin_cos();
        Self {
            sin: self.sin * c + self.cos * s,
            cos: self.cos * c - self.sin * s,
        }
    }

    /// The bearing of a direction (right, forward) in the robot frame; not finite for a
    /// direction of zero length, which has none.
    pub fn from_local(p: Vector2<f64>) -> Self {
        let n2 = p.x * p.x + p.y * p.y;
        // The plain norm unless the squares over- or underflow.
        let n = if n2.is_normal() {
            n2.sqrt()
        } else {
            p.x.hypot(p.y)
        };
        Self {
            sin: p.x / n,
            cos: p.y / n,
        }
    }

    /// The bearing of a ray in the robot frame (its vertical component is ignored).
    pub fn from_ray(ray: &Vector3<f64>) -> Self {
        Self::from_local(ray.xy())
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
        Vector2::new(self.sin, self.cos)
    }

    pub fn is_finite(self) -> bool {
        self.sin.is_finite() && self.cos.is_finite()
    }

    /// The exact bits of the retina point: an identity for a bearing that never changes.
    pub fn to_bits(self) -> [u64; 2] {
        [self.sin.to_bits(), self.cos.to_bits()]
    }
}

/// Measured minus seen bearing, radians, for a seen direction `local` (right, forward; any
/// length): the atan2 of their difference's sine and cosine, with no trigonometry when it
/// is small.
pub(crate) fn bearing_residual(measured: Bearing, local: Vector2<f64>) -> f64 {
    let (m, l) = (measured.retina(), local);
    crate::geometry::angle_atan2(m.x * l.y - m.y * l.x, m.x * l.x + m.y * l.y)
}
