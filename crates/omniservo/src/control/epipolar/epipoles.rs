//! The epipoles of the current and target views, and where they come from. Two 1D views
//! have no epipolar constraint (any two bundles of bearings are consistent), so the
//! epipoles of the pair current–target are read off the three views the method has: the
//! decomposition of the frame's 1D trifocal tensor (eq. (3) inverted), the root whose
//! initial camera stays where the start found it; where the centres are collinear and the
//! decomposition has no geometry, a resection against the scene the initial and target
//! bearings triangulate. Only the two directions reach the law, never a distance.

use crate::bearing::{resect, triangulate, Bearing, BearingTriplet, Loss};
use crate::control::posture::Polar;
use crate::control::Observation;
use crate::geometry::{wrap_angle, Pose2};
use crate::tensor::{score_cheirality, TensorGeometry};
use nalgebra::Point2;
use std::f64::consts::PI;

/// The two epipoles as angles in the law's frame (counter-clockwise, radians): `current`,
/// the target's centre seen from the robot, from its heading; `target`, the robot's centre
/// seen from the target, from the target's heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Epipoles {
    pub current: f64,
    pub target: f64,
}

impl Epipoles {
    /// The epipoles of a current camera at `pose` (target frame, any scale).
    pub fn of_pose(pose: &Pose2) -> Self {
        let polar = Polar::of(pose);
        Self {
            current: polar.gamma,
            target: wrap_angle(polar.delta + PI),
        }
    }
}

/// Largest disagreement (units of the initial distance plus radians) between a root's
/// initial camera and the last one's for the root to be the same geometry: loose, since
/// the start's, from a drive of centimetres, is the least sure of all.
const SAME_ROOT: f64 = 0.5;

/// Cauchy scale of the fallback resection, radians.
const RESECT_SCALE: f64 = 0.01;

/// Epipoles frame after frame, in units of the initial camera's distance to the target.
#[derive(Debug, Clone)]
pub struct EpipoleTracker {
    /// The initial camera, target frame, at distance 1.
    initial: Pose2,
    /// The last current camera, the fallback's start.
    last: Pose2,
}

impl EpipoleTracker {
    /// From the start's geometry (any scale: it is brought to distance 1).
    pub fn new(initial: Pose2, current: Pose2) -> Option<Self> {
        let d = initial.distance_to_origin();
        if !(d.is_finite() && d > 0.0) {
            return None;
        }
        let unit = |p: Pose2| Pose2::new(p.x / d, p.y / d, p.phi);
        Some(Self {
            initial: unit(initial),
            last: unit(current),
        })
    }

    /// The initial camera, target frame, at unit distance.
    pub fn initial(&self) -> &Pose2 {
        &self.initial
    }

    /// The current camera (target frame, unit scale), or `None`. A
    /// decomposition also moves the initial camera to its root's: the baseline to the
    /// initial view grows as the robot drives, and with it the tensor's certainty.
    pub fn locate(&mut self, frame: &Observation<'_>) -> Option<Pose2> {
        let found = match self.by_tensor(frame) {
            Some(g) => {
                self.initial = g.initial;
                g.current
            }
            None => self.by_resection(frame.triplets)?,
        };
        self.last = found;
        Some(found)
    }

    fn by_tensor(&self, frame: &Observation<'_>) -> Option<TensorGeometry> {
        let tensor = frame.any_tensor()?;
        let initial = self.initial;
        let miss = |p: &Pose2| {
            (p.position() - initial.position()).norm() + wrap_angle(p.phi - initial.phi).abs()
        };
        let candidates = tensor.decompose();
        let scores: Vec<usize> = candidates
            .iter()
            .map(|g| score_cheirality(g, frame.triplets))
            .collect();
        let best = scores.iter().copied().max().filter(|&s| s > 0)?;
        candidates
            .into_iter()
            .zip(scores)
            .filter(|&(_, s)| s == best)
            .map(|(g, _)| g)
            .filter(|g| g.current.is_finite() && miss(&g.initial) < SAME_ROOT)
            .min_by(|a, b| miss(&a.initial).total_cmp(&miss(&b.initial)))
    }

    fn by_resection(&self, triplets: &[BearingTriplet]) -> Option<Pose2> {
        let (points, bearings): (Vec<Point2<f64>>, Vec<Bearing>) = triplets
            .iter()
            .filter_map(|t| {
                let p = triangulate((&Pose2::ORIGIN, t.target), (&self.initial, t.initial))?;
                (p.depths[0] > 0.0 && p.depths[1] > 0.0).then_some((p.point, t.current))
            })
            .unzip();
        let loss = Loss::Cauchy {
            scale: RESECT_SCALE,
        };
        resect(&points, &bearings, self.last, loss)
            .map(|r| r.pose)
            .filter(Pose2::is_finite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straight behind the target facing it, both epipoles are on the baseline: the target
    /// ahead (0) and the robot behind the target (π); abeam to the right facing forward,
    /// the target lies 90° to the left and the robot 90° to the target's right.
    #[test]
    fn epipoles_match_their_definition() {
        let behind = Epipoles::of_pose(&Pose2::new(0.0, -3.0, 0.0));
        assert!(behind.current.abs() < 1e-12);
        assert!((behind.target.abs() - PI).abs() < 1e-12);
        let abeam = Epipoles::of_pose(&Pose2::new(2.0, 0.0, 0.0));
        assert!((abeam.current - PI / 2.0).abs() < 1e-12);
        assert!((abeam.target + PI / 2.0).abs() < 1e-12);
        // Scale-free: the same directions at any distance.
        let far = Epipoles::of_pose(&Pose2::new(20.0, 0.0, 0.0));
        assert_eq!(far, abeam);
    }
}
