//! The accuracy floor (DESIGN.md, "The reference room"): the pose that best fits the noisy
//! target image when the 3D points are known. No controller that sees only that image can be
//! expected to end closer to the target than this pose is.

use nalgebra::{Matrix3, Point2, Vector3};
use omniservo::geometry::wrap_angle;
use omniservo::{Bearing, Pose2};

/// Least-squares pose from bearings of known planar points (Gauss–Newton with central
///-difference Jacobians, from the origin). `None` with fewer than 3 points or no convergence.
pub fn best_fit_pose(points: &[Point2<f64>], bearings: &[Bearing]) -> Option<Pose2> {
    if points.len() < 3 || points.len() != bearings.len() {
        return None;
    }
    let residuals = |p: &Pose2| -> Vec<f64> {
        points
            .iter()
            .zip(bearings)
            .map(|(q, b)| wrap_angle(b.radians() - Bearing::of_point(p, q).radians()))
            .collect()
    };
    let mut pose = Pose2::ORIGIN;
    for _ in 0..30 {
        let r = residuals(&pose);
        let h = 1e-6;
        let cols: Vec<Vec<f64>> = (0..3)
            .map(|k| {
                let mut d = [0.0; 3];
                d[k] = h;
                let plus = residuals(&Pose2::new(pose.x + d[0], pose.y + d[1], pose.phi + d[2]));
                let minus = residuals(&Pose2::new(pose.x - d[0], pose.y - d[1], pose.phi - d[2]));
                // r = measured − predicted, so J_r = −J_predicted.
                plus.iter()
                    .zip(&minus)
                    .map(|(p, m)| (p - m) / (2.0 * h))
                    .collect()
            })
            .collect();
        let mut jtj = Matrix3::zeros();
        let mut jtr = Vector3::zeros();
        for i in 0..r.len() {
            let j = Vector3::new(cols[0][i], cols[1][i], cols[2][i]);
            jtj += j * j.transpose();
            jtr += j * r[i];
        }
        let step = jtj.lu().solve(&(-jtr))?;
        pose = Pose2::new(pose.x + step[0], pose.y + step[1], pose.phi + step[2]);
        if step.norm() < 1e-12 {
            break;
        }
    }
    pose.is_finite().then_some(pose)
}
