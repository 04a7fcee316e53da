use super::Bearing;
use crate::geometry::Pose2;
use nalgebra::{Matrix2, Point2, Vector2};

/// A planar point from two rays, with its depth along each (negative: behind that camera).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triangulated {
    pub point: Point2<f64>,
    pub depths: [f64; 2],
}

/// |sin| of the angle between two rays below which they are taken as parallel.
const PARALLEL: f64 = 1e-9;

/// The world direction of a bearing seen from `pose`: sin θ · right + cos θ · forward.
pub fn ray_direction(pose: &Pose2, bearing: Bearing) -> Vector2<f64> {
    let m = bearing.retina();
    if pose.phi == 0.0 {
        // The target camera's frame is the world's: no rotation.
        return m;
    }
    let (right, forward) = pose.axes();
    right * m.x + forward * m.y
}

/// Where the rays of two cameras meet; `None` for parallel rays or non-finite input.
pub fn triangulate(a: (&Pose2, Bearing), b: (&Pose2, Bearing)) -> Option<Triangulated> {
    let (da, db) = (ray_direction(a.0, a.1), ray_direction(b.0, b.1));
    let m = Matrix2::new(da.x, -db.x, da.y, -db.y);
    let det = m.determinant();
    if !det.is_finite() || det.abs() < PARALLEL {
        return None;
    }
    let depth = m.lu().solve(&(b.0.position() - a.0.position()))?;
    Some(Triangulated {
        point: a.0.position() + da * depth.x,
        depths: [depth.x, depth.y],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_through_bearings() {
        let p = Point2::new(3.0, -7.0);
        let (a, b) = (Pose2::new(1.0, -2.0, 0.4), Pose2::new(-4.0, -9.0, -2.0));
        let t = triangulate(
            (&a, Bearing::of_point(&a, &p)),
            (&b, Bearing::of_point(&b, &p)),
        )
        .unwrap();
        assert!((t.point - p).norm() < 1e-12);
        assert!((t.depths[0] - (p - a.position()).norm()).abs() < 1e-12);
        assert!((t.depths[1] - (p - b.position()).norm()).abs() < 1e-12);
    }

    #[test]
    fn a_ray_turned_by_pi_gives_a_negative_depth() {
        let p = Point2::new(3.0, -7.0);
        let (a, b) = (Pose2::ORIGIN, Pose2::new(-4.0, -9.0, -2.0));
        let back = Bearing::of_point(&a, &p).turned(std::f64::consts::PI);
        let t = triangulate((&a, back), (&b, Bearing::of_point(&b, &p))).unwrap();
        assert!(t.depths[0] < 0.0 && t.depths[1] > 0.0);
    }

    #[test]
    fn parallel_rays_do_not_meet() {
        let (a, b) = (Pose2::ORIGIN, Pose2::new(1.0, 0.0, 0.0));
        assert!(triangulate((&a, Bearing::new(0.0)), (&b, Bearing::new(0.0))).is_none());
        assert!(triangulate((&a, Bearing::new(f64::NAN)), (&b, Bearing::new(0.3))).is_none());
    }
}
