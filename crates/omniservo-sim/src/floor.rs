//! The accuracy floor (docs/method.md, "The reference room"): the pose that best fits the noisy
//! target image when the 3D points are known. No controller that sees only that image can be
//! expected to end closer to the target than this pose is.

use nalgebra::Point2;
use omniservo::bearing::{resect, Loss};
use omniservo::{Bearing, Pose2};

/// Least-squares pose from bearings of known planar points (the maximum-likelihood pose
/// under Gaussian bearing noise), from the origin. `None` with fewer than 3 points or no
/// convergence.
pub fn best_fit_pose(points: &[Point2<f64>], bearings: &[Bearing]) -> Option<Pose2> {
    if points.len() != bearings.len() {
        return None;
    }
    resect(points, bearings, Pose2::ORIGIN, Loss::Squared).map(|r| r.pose)
}
