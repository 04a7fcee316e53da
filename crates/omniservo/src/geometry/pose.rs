use nalgebra::{Point2, Vector2};

/// A planar pose in the target frame: position in metres, heading φ in radians
/// (counter-clockwise from the target's forward axis, seen from above).
///
/// Robot axes: x to the right, y forward. The forward axis in the world is (−sin φ, cos φ),
/// as the kinematics (1) imply.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pose2 {
    /// Lateral position, metres.
    pub x: f64,
    /// Longitudinal position, metres.
    pub y: f64,
    /// Heading, radians.
    pub phi: f64,
}

impl Pose2 {
    /// The target pose C3, the world origin.
    pub const ORIGIN: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        phi: 0.0,
    };

    pub const fn new(x: f64, y: f64, phi: f64) -> Self {
        Self { x, y, phi }
    }

    /// A pose from a heading in degrees, the unit users type.
    pub fn from_degrees(x: f64, y: f64, phi_deg: f64) -> Self {
        Self::new(x, y, phi_deg.to_radians())
    }

    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x, self.y)
    }

    /// The robot's right axis in world coordinates.
    pub fn right_axis(&self) -> Vector2<f64> {
        Vector2::new(self.phi.cos(), self.phi.sin())
    }

    /// The robot's forward axis in world coordinates.
    pub fn forward_axis(&self) -> Vector2<f64> {
        Vector2::new(-self.phi.sin(), self.phi.cos())
    }

    /// The robot's (right, forward) axes in world coordinates, from one `sin_cos`.
    pub fn axes(&self) -> (Vector2<f64>, Vector2<f64>) {
        let (s, c) = self.phi.sin_cos();
        (Vector2::new(c, s), Vector2::new(-s, c))
    }

    /// A world point in this robot's frame: (right, forward) components.
    pub fn to_local(&self, p: &Point2<f64>) -> Vector2<f64> {
        let (r, f) = self.axes();
        let d = p - self.position();
        Vector2::new(d.dot(&r), d.dot(&f))
    }

    /// (t_x, t_y): the target's position in this camera's frame, as defined under (3):
    /// t_x = −x cos φ − y sin φ, t_y = x sin φ − y cos φ.
    pub fn target_in_frame(&self) -> Vector2<f64> {
        self.to_local(&Point2::origin())
    }

    /// Distance from the target position, metres.
    pub fn distance_to_origin(&self) -> f64 {
        self.x.hypot(self.y)
    }

    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.phi.is_finite()
    }

    /// `local`, a pose given in this pose's frame (x right, y forward), in the frame this
    /// pose is given in.
    pub fn compose(&self, local: &Pose2) -> Pose2 {
        let (right, forward) = self.axes();
        let p = self.position() + right * local.x + forward * local.y;
        Pose2::new(p.x, p.y, crate::geometry::wrap_angle(self.phi + local.phi))
    }

    /// The pose of the frame this pose is given in, seen from this pose's frame.
    pub fn inverse(&self) -> Pose2 {
        let o = self.to_local(&Point2::origin());
        Pose2::new(o.x, o.y, -self.phi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pose composed with its inverse is the identity, and composing maps local points
    /// as `to_local` maps them back.
    #[test]
    fn compose_and_inverse_round_trip() {
        let a = Pose2::from_degrees(1.5, -2.0, 30.0);
        let b = Pose2::from_degrees(-0.4, 3.0, -120.0);
        let id = a.compose(&a.inverse());
        assert!(
            id.position().coords.norm() < 1e-12 && id.phi.abs() < 1e-12,
            "{id:?}"
        );
        let ab = a.compose(&b);
        let back = a.to_local(&ab.position());
        assert!((back - b.position().coords).norm() < 1e-12, "{back}");
        let i = a.inverse().compose(&ab);
        assert!((i.position() - b.position()).norm() < 1e-12);
        assert!(crate::geometry::wrap_angle(i.phi - b.phi).abs() < 1e-12);
    }
}
