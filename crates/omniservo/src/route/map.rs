//! A leg's map: the features the taught drive tracked from one key image to the next,
//! triangulated from the two key images' odometry poses. The taught odometry between them
//! fixes the scale that bearings alone cannot (the paper's tensor knows poses up to scale).

use crate::bearing::{triangulate, Bearing};
use crate::geometry::Pose2;
use nalgebra::Point2;

/// Rays closer than this to parallel (the sine of their angle) are not triangulated: a
/// feature straight ahead or behind along the leg has no depth to give.
const MIN_PARALLAX: f64 = 0.035;
/// Points farther than this from either key image are not kept, metres (the far side of a
/// door seen through it, a wall behind the mirror's rim: their depths are noise).
const MAX_DEPTH_M: f64 = 40.0;

/// The planar points of one leg, by feature: `None` where a feature gave no point.
#[derive(Debug, Clone, PartialEq)]
pub struct LegMap {
    pub points: Vec<Option<Point2<f64>>>,
}

impl LegMap {
    /// Triangulates each feature's bearings in the key images at `from` and `to` (the
    /// route's frame). Since two rays in the plane meet exactly, each point lies on both of
    /// its rays: a robot at either key image that sees its bearings resects that pose.
    pub fn triangulate(from: &Pose2, to: &Pose2, bearings: &[(Bearing, Bearing)]) -> Self {
        let points = bearings
            .iter()
            .map(|&(a, b)| {
                let (ra, rb) = (
                    crate::bearing::ray_direction(from, a),
                    crate::bearing::ray_direction(to, b),
                );
                let sine = (ra.x * rb.y - ra.y * rb.x).abs();
                if sine < MIN_PARALLAX {
                    return None;
                }
                let t = triangulate((from, a), (to, b))?;
                let near = t.depths.iter().all(|d| *d > 0.05 && *d < MAX_DEPTH_M);
                near.then_some(t.point)
            })
            .collect();
        Self { points }
    }

    /// Features with a point.
    pub fn mapped(&self) -> usize {
        self.points.iter().flatten().count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_lie_where_the_rays_meet_and_parallel_ones_are_left_out() {
        let (from, to) = (Pose2::new(1.0, 2.0, 0.3), Pose2::new(1.4, 3.1, 0.1));
        let truth = [
            Point2::new(6.0, 4.0),
            Point2::new(-3.0, 2.5),
            Point2::new(2.0, 9.0),
            // On the line through both centres, ahead: no parallax.
            from.position() + (to.position() - from.position()) * 5.0,
        ];
        let bearings: Vec<_> = truth
            .iter()
            .map(|p| (Bearing::of_point(&from, p), Bearing::of_point(&to, p)))
            .collect();
        let map = LegMap::triangulate(&from, &to, &bearings);
        for (p, q) in truth.iter().zip(&map.points).take(3) {
            assert!((p - q.unwrap()).norm() < 1e-9);
        }
        assert_eq!(map.points[3], None);
        assert_eq!(map.mapped(), 3);
    }
}
