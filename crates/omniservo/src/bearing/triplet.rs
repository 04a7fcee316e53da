use super::Bearing;
use crate::geometry::Pose2;
use nalgebra::Point2;

/// One feature seen in the three views of the method: u (initial image, camera 1),
/// v (current image, camera 2), w (target image, camera 3), the roles of eq. (2).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BearingTriplet {
    pub initial: Bearing,
    pub current: Bearing,
    pub target: Bearing,
}

impl BearingTriplet {
    pub fn new(initial: Bearing, current: Bearing, target: Bearing) -> Self {
        Self {
            initial,
            current,
            target,
        }
    }

    /// The exact triplet of scene point `point` seen from `initial`, `current` and the
    /// target camera at the origin (eq. (2)'s frames), as [`Bearing::of_point`] sees it.
    pub fn of_point(initial: &Pose2, current: &Pose2, point: &Point2<f64>) -> Self {
        Self::new(
            Bearing::of_point(initial, point),
            Bearing::of_point(current, point),
            Bearing::of_point(&Pose2::ORIGIN, point),
        )
    }

    /// The row kron(u, v, w) of the trifocal system, in the element order T111 … T222.
    pub fn kron_row(&self) -> [f64; 8] {
        let (u, v, w) = (
            self.initial.retina(),
            self.current.retina(),
            self.target.retina(),
        );
        let mut row = [0.0; 8];
        for (n, r) in row.iter_mut().enumerate() {
            *r = u[n >> 2] * v[(n >> 1) & 1] * w[n & 1];
        }
        row
    }

    pub fn is_finite(&self) -> bool {
        self.initial.is_finite() && self.current.is_finite() && self.target.is_finite()
    }
}
