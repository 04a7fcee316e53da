//! Shared fixtures: seeded random configurations of three cameras and planar points.
#![allow(dead_code)]

use nalgebra::Point2;
use omniservo::{BearingTriplet, Pose2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A pose in front of the target (target within ±60° of the heading and 2–15 m away).
pub fn random_pose(rng: &mut impl Rng) -> Pose2 {
    Pose2::new(
        rng.random_range(-8.0..8.0),
        rng.random_range(-15.0..-2.0),
        rng.random_range(-1.0..1.0),
    )
}

/// Planar points spread around the cameras, 3–25 m from the origin.
pub fn random_points(rng: &mut impl Rng, n: usize) -> Vec<Point2<f64>> {
    (0..n)
        .map(|_| {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let r = rng.random_range(3.0..25.0);
            Point2::new(r * a.cos(), r * a.sin() - 6.0)
        })
        .collect()
}

/// Exact bearing triplets of `points` seen from c1, c2 and the target C3 = origin.
pub fn triplets(c1: &Pose2, c2: &Pose2, points: &[Point2<f64>]) -> Vec<BearingTriplet> {
    points
        .iter()
        .map(|p| BearingTriplet::of_point(c1, c2, p))
        .collect()
}
