//! A short re-approach planned at the target heading and driven by dead reckoning: there
//! the belief is right whatever the camera's error (a centre or mirror error turns with
//! the camera, and cancels only at the target heading), while turned away from it the belief
//! can be centimetres off; over centimetres the commands drift far less.

use super::{Mode, RobustLawParams};
use crate::geometry::{wrap_angle, Pose2, Velocity};
use crate::robot::Unicycle;
use nalgebra::Vector2;

/// The turn counts as done within this, radians (0.2°).
const TURN_TOLERANCE: f64 = 0.0035;

/// Turn in place toward where the target was seen, then drive straight that far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Reapproach {
    /// Left turn to make, radians, and the distance to drive after it, metres.
    turn: f64,
    distance: f64,
    /// Dead reckoning since the plan was made, from the commands applied.
    moved: Pose2,
    driving: bool,
}

impl Reapproach {
    /// A plan to the target seen at `target` (robot frame: right, forward; metres).
    pub(crate) fn new(target: Vector2<f64>) -> Self {
        Self {
            turn: -target.x.atan2(target.y),
            distance: target.norm(),
            moved: Pose2::ORIGIN,
            driving: false,
        }
    }

    /// The robot moved by `command` for `dt` seconds.
    pub(crate) fn applied(&mut self, command: Velocity, dt: f64) {
        self.moved = Unicycle::step(&self.moved, command, dt);
    }

    fn remaining_turn(&self) -> f64 {
        wrap_angle(self.turn - self.moved.phi)
    }

    fn remaining_distance(&self) -> f64 {
        self.distance - self.moved.distance_to_origin()
    }

    /// The mode the plan is in, or `None` once it has driven its distance (to `tolerance`
    /// metres).
    pub(crate) fn mode(&mut self, tolerance: f64) -> Option<Mode> {
        if !self.driving && self.remaining_turn().abs() < TURN_TOLERANCE {
            self.driving = true;
        }
        match self.driving {
            false => Some(Mode::Align),
            true if self.remaining_distance() > tolerance => Some(Mode::Drive),
            true => None,
        }
    }

    /// The command toward the plan's end: the turn at the final rotation's gain, then
    /// straight on, slowing in proportion inside the law's slow radius.
    pub(crate) fn command(&self, p: &RobustLawParams) -> Velocity {
        if !self.driving {
            let w = (p.k_phi * self.remaining_turn()).clamp(-p.omega_max, p.omega_max);
            return Velocity::new(0.0, w);
        }
        let v = p.v_max * (self.remaining_distance() / p.slow_radius_m).clamp(0.0, 1.0);
        Velocity::new(v, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Driven by its own commands, the plan ends where the target was seen, to the
    /// tolerance, for targets on every side.
    #[test]
    fn the_plan_ends_where_the_target_was_seen() {
        let p = RobustLawParams::default();
        for (x, y) in [(0.01, 0.002), (-0.04, -0.01), (0.0, -0.05), (0.03, 0.03)] {
            let target = Vector2::new(x, y);
            let mut plan = Reapproach::new(target);
            let mut pose = Pose2::ORIGIN;
            let dt = 0.01;
            let mut steps = 0;
            while plan.mode(p.position_tolerance_m).is_some() {
                let c = plan.command(&p);
                plan.applied(c, dt);
                pose = Unicycle::step(&pose, c, dt);
                steps += 1;
                assert!(steps < 10_000, "the plan to {target} never ends");
            }
            // The starting frame is the robot's: x to its right, y ahead.
            let reached = Vector2::new(pose.x, pose.y);
            let miss = (reached - target).norm();
            assert!(miss <= p.position_tolerance_m + 1e-4, "{target}: {miss}");
        }
    }
}
