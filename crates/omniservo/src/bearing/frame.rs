//! A pose's frame: where world points are seen from it, and how their bearings move with it.

use crate::geometry::Pose2;
use nalgebra::{Point2, Vector2, Vector3};

/// A pose's centre and axes, the rotation computed once for every point.
pub(crate) struct Frame {
    centre: Point2<f64>,
    right: Vector2<f64>,
    forward: Vector2<f64>,
}

impl Frame {
    pub(crate) fn new(pose: &Pose2) -> Self {
        let (right, forward) = pose.axes();
        Self {
            centre: pose.position(),
            right,
            forward,
        }
    }

    /// The point in the pose's frame (right, forward), as [`Pose2::to_local`].
    pub(crate) fn local(&self, p: &Point2<f64>) -> Vector2<f64> {
        let d = p - self.centre;
        Vector2::new(d.dot(&self.right), d.dot(&self.forward))
    }

    /// The gradient in (x, y, φ) of the bearing of a point seen at `l`.
    pub(crate) fn gradient(&self, l: Vector2<f64>) -> Vector3<f64> {
        // dθ = (l_y dl_x − l_x dl_y)/ρ², dl = (r·dd, f·dd) with dd = −dC; ∂θ/∂φ = 1.
        let g = -(self.right * l.y - self.forward * l.x) / l.norm_squared();
        Vector3::new(g.x, g.y, 1.0)
    }
}
