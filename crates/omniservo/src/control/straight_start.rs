//! The robust law's straight start for the peers that borrow it: after a pre-motion shorter
//! than the robust law's baseline, on straight at its speed until the drive is that long,
//! dead-reckoned from the commands the robot was sent. A 10 cm drive leaves the start's
//! geometry too unsure under 1 px of noise (docs/peers.md).

use super::robust_law::MIN_BASELINE;
use crate::geometry::{Pose2, Velocity};
use crate::robot::Unicycle;

/// Where the straight start is: the drive so far (initial camera's frame, metres) and the
/// stamp of its last update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StraightStart {
    driven: Pose2,
    last: Option<f64>,
}

/// One period of the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StartStep {
    /// Still short of the baseline: the command to send.
    Driving(Velocity),
    /// The baseline reached: the drive, dead-reckoned.
    Reached(Pose2),
}

impl StraightStart {
    /// After a pre-motion of `premotion_m` straight ahead: `None` when that was baseline
    /// enough and the law starts on that frame.
    pub(crate) fn after(premotion_m: f64) -> Option<Self> {
        (premotion_m < MIN_BASELINE.1).then_some(Self {
            driven: Pose2::new(0.0, premotion_m, 0.0),
            last: None,
        })
    }

    /// The drive `premotion_m` was, for a law that starts at once.
    pub(crate) fn premotion(premotion_m: f64) -> Pose2 {
        Pose2::new(0.0, premotion_m, 0.0)
    }

    /// The frame at `t` after `sent` since the last: on, or the drive reached.
    pub(crate) fn step(&mut self, t: f64, sent: Velocity) -> StartStep {
        let dt = self.last.map_or(0.0, |l| (t - l).max(0.0));
        self.driven = Unicycle::step(&self.driven, sent, dt);
        self.last = Some(t);
        if self.driven.distance_to_origin() >= MIN_BASELINE.1 {
            StartStep::Reached(self.driven)
        } else {
            StartStep::Driving(Velocity::new(MIN_BASELINE.0, 0.0))
        }
    }
}
