//! A planar camera's pose from bearings of known points in closed form, with no start: the
//! linear system the collinearity of each ray with its point gives (a start for
//! [`super::resect`] where no other is known).

use super::{Bearing, BearingTriplet};
use crate::geometry::Pose2;
use nalgebra::{Point2, SMatrix, SVector};

/// Rows of the linear system: one per point.
type Rows = nalgebra::OMatrix<f64, nalgebra::Dyn, nalgebra::U4>;

/// The pose whose rays through `bearings` pass through `points`, or `None` with fewer than
/// four finite pairs or a degenerate layout. A ray of heading φ from c, with retina point
/// m, passes through p when d(φ) × (p − c) = 0, d = (m_x cos φ − m_y sin φ,
/// m_x sin φ + m_y cos φ): linear in (cos φ, sin φ, a, b) with a = c_x cos φ + c_y sin φ,
/// b = c_x sin φ − c_y cos φ, the null vector of the stacked rows. Of φ and φ + π (the same
/// lines), the one that sees the points ahead along their rays.
pub fn resect_linear(points: &[Point2<f64>], bearings: &[Bearing]) -> Option<Pose2> {
    let pairs: Vec<(Point2<f64>, Bearing)> = points
        .iter()
        .zip(bearings)
        .filter(|(p, b)| p.x.is_finite() && p.y.is_finite() && b.is_finite())
        .map(|(p, b)| (*p, *b))
        .collect();
    if pairs.len() < 4 {
        return None;
    }
    let rows = Rows::from_fn(pairs.len(), |i, j| {
        let (p, b) = pairs[i];
        let m = b.retina();
        [m.x * p.y - m.y * p.x, -(m.x * p.x + m.y * p.y), m.y, m.x][j]
    });
    let normal: SMatrix<f64, 4, 4> = rows.transpose() * &rows;
    let eigen = normal.symmetric_eigen();
    let (smallest, next) = smallest_two(&eigen.eigenvalues);
    // A second null direction: the points do not fix the pose.
    let fixed = eigen.eigenvalues[next] > 1e-9 * eigen.eigenvalues.amax();
    if !fixed {
        return None;
    }
    let u: SVector<f64, 4> = eigen.eigenvectors.column(smallest).into();
    let scale = u[0].hypot(u[1]);
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    let (c, s, a, b) = (u[0] / scale, u[1] / scale, u[2] / scale, u[3] / scale);
    let centre = Point2::new(c * a + s * b, s * a - c * b);
    let pose = Pose2::new(centre.x, centre.y, s.atan2(c));
    let ahead = pairs
        .iter()
        .filter(|(p, b)| super::ray_direction(&pose, *b).dot(&(p - centre)) > 0.0)
        .count();
    let pose = if 2 * ahead >= pairs.len() {
        pose
    } else {
        Pose2::new(
            pose.x,
            pose.y,
            crate::geometry::wrap_angle(pose.phi + std::f64::consts::PI),
        )
    };
    pose.is_finite().then_some(pose)
}

/// Indices of the smallest and second smallest of four values.
fn smallest_two(v: &SVector<f64, 4>) -> (usize, usize) {
    let mut order = [0, 1, 2, 3];
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    (order[0], order[1])
}

/// The initial and current cameras' geometry in the target's frame after a straight drive
/// `drive` (the current camera's pose in the initial camera's frame, metres): the scene
/// triangulated from the initial and current bearings, the target camera resected against
/// it, linearly then by Gauss–Newton. What the tensor's decomposition cannot give where the
/// three centres are collinear (a drive along the line to the target). `None` when fewer
/// than six points triangulate in front of both cameras or the resection fails.
pub fn geometry_from_drive(triplets: &[BearingTriplet], drive: Pose2) -> Option<(Pose2, Pose2)> {
    let (points, bearings): (Vec<Point2<f64>>, Vec<Bearing>) = triplets
        .iter()
        .filter_map(|t| {
            let p = super::triangulate((&Pose2::ORIGIN, t.initial), (&drive, t.current))?;
            (p.depths[0] > 0.0 && p.depths[1] > 0.0).then_some((p.point, t.target))
        })
        .unzip();
    let start = resect_linear(&points, &bearings)?;
    let target = super::resect(&points, &bearings, start, super::Loss::Squared)?.pose;
    // The target's pose in the initial frame, inverted: the initial camera in the target's.
    let initial_in_target = target.inverse();
    let current_in_target = initial_in_target.compose(&drive);
    Some((initial_in_target, current_in_target))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Vec<Point2<f64>> {
        (0..24)
            .map(|k| {
                let a = k as f64 * 0.7;
                Point2::new(9.0 * a.cos() + 1.0, 7.0 * a.sin() - 3.0)
            })
            .collect()
    }

    /// Exact bearings give back the pose, whichever the heading.
    #[test]
    fn the_linear_resection_recovers_the_pose() {
        for pose in [
            Pose2::from_degrees(1.5, -2.0, 30.0),
            Pose2::from_degrees(-3.0, 4.0, -150.0),
            Pose2::from_degrees(0.0, 0.0, 179.0),
        ] {
            let points = ring();
            let bearings: Vec<Bearing> =
                points.iter().map(|p| Bearing::of_point(&pose, p)).collect();
            let got = resect_linear(&points, &bearings).unwrap();
            assert!((got.position() - pose.position()).norm() < 1e-9, "{got:?}");
            assert!(
                crate::geometry::wrap_angle(got.phi - pose.phi).abs() < 1e-9,
                "{got:?}"
            );
        }
    }

    #[test]
    fn too_few_or_no_finite_points_fix_nothing() {
        let points = ring();
        let pose = Pose2::from_degrees(1.0, 1.0, 10.0);
        let mut bearings: Vec<Bearing> =
            points.iter().map(|p| Bearing::of_point(&pose, p)).collect();
        assert!(resect_linear(&points[..3], &bearings[..3]).is_none());
        bearings
            .iter_mut()
            .for_each(|b| *b = Bearing::new(f64::NAN));
        assert!(resect_linear(&points, &bearings).is_none());
    }

    /// A drive straight at the target (collinear centres, where the tensor has a double
    /// root): the geometry from the drive is the true one.
    #[test]
    fn a_drive_along_the_line_to_the_target_gives_the_geometry() {
        let points = ring();
        let initial = Pose2::from_degrees(0.0, -8.0, 0.0);
        let drive = Pose2::new(0.0, 0.1, 0.0);
        let current = initial.compose(&drive);
        let triplets: Vec<BearingTriplet> = points
            .iter()
            .map(|p| {
                BearingTriplet::new(
                    Bearing::of_point(&initial, p),
                    Bearing::of_point(&current, p),
                    Bearing::of_point(&Pose2::ORIGIN, p),
                )
            })
            .collect();
        let (i, c) = geometry_from_drive(&triplets, drive).unwrap();
        assert!((i.position() - initial.position()).norm() < 1e-6, "{i:?}");
        assert!(i.phi.abs() < 1e-9, "{i:?}");
        assert!((c.position() - current.position()).norm() < 1e-6, "{c:?}");
    }
}
