//! Whether the images still follow the motion: a belief built on a wrong first geometry
//! (the tensor's wrong root, or noise on a short baseline) stalls while the robot drives on,
//! and the robot leaves the room with the law still "approaching" a target it never nears
//! (seeds 554 of the 30 %-outlier and 6050 of the clean 1 px noise studies). Dead reckoning
//! from the commands sent says how far the robot went; the resected belief must have moved a
//! fair part of that, and not far more; and since the law drives toward the target it
//! believes in, that belief must near the target (a belief that drifts away with the robot,
//! 5 → 51 m from the target while it drove 13 m: the images loop's (1, −14, −6°) with 7
//! correspondences and the centre 10 px off). Whatever the window says, the belief may never
//! be farther from the target than the robot could have gone ([`FARTHEST`]).

use std::collections::VecDeque;

use crate::geometry::{Pose2, Velocity};
use crate::robot::Unicycle;

/// The window over which the belief's motion is compared with the commands', seconds.
const WINDOW_S: f64 = 10.0;

/// Below this straight-line distance driven over the window (metres) nothing is judged:
/// turning in place, the slow final approach.
const MIN_DRIVEN_M: f64 = 1.5;

/// The belief must move at least this fraction of the distance driven. A good geometry
/// moves it by about the whole (to the scale's accuracy, a few per cent); a robot whose
/// limits hold it far below the law's speeds moves less than commanded, which the servo
/// reports back ([`MotionCheck::applied`]).
const MIN_FRACTION: f64 = 0.25;

/// … and at most this multiple of it: the scale is learned from the distance driven, so a
/// right geometry cannot move the belief much faster than the robot.
const MAX_FRACTION: f64 = 2.0;

/// A belief that moves by more than this between two frames (metres, beyond what the
/// commands drove) has jumped: the localizer re-adjusted its map (`Map::jumped`), and the
/// window starts again from there. A correction backwards along the path would otherwise
/// pass for a stall.
const JUMP_M: f64 = 0.2;

/// A belief farther from the target than this multiple of (where the check began + every
/// metre driven since), plus this many metres, cannot be right however it got there (the
/// factor and margin leave room for the scale's and the first geometry's errors). Jumps
/// restart the window but not this: under 80 % feature dropout a belief that jumped every
/// few frames, its scale gone, drifted 3.6 km off while the robot wandered out of the room.
const FARTHEST: (f64, f64) = (1.5, 2.0);

/// A belief that gets farther from the target by more than this (metres) plus the metres
/// driven, within one window, whatever it jumped through, is off: jumps restart the window
/// of the fractions above, and a belief that leapt 8 m away from a target it believed 0.6 m
/// off while the robot turned in place then drove the robot out of the room (seed 8892 of
/// the 10 000-seed 1 px study; docs/decisions/2026-12-24-receding-belief.md).
const RECEDE_M: f64 = 3.0;

/// The last window of dead reckoning and belief, marked once a second.
#[derive(Debug, Clone, Default)]
pub(crate) struct MotionCheck {
    /// Dead reckoning from the commands applied, metres, in any fixed frame.
    odometry: Pose2,
    marks: VecDeque<(f64, Pose2, Pose2)>,
    /// The dead reckoning and belief at the last observation.
    last: Option<(Pose2, Pose2)>,
    /// Metres driven (forward or back) since the first observation, and the belief's
    /// distance to the target then (see [`FARTHEST`]).
    path_m: f64,
    first_distance: Option<f64>,
    /// (time, metres driven, the belief's distance to the target), once a second over the
    /// last window, never restarted by a jump (see [`RECEDE_M`]).
    distances: VecDeque<(f64, f64, f64)>,
}

/// What the check found wrong: metres driven and metres the belief moved over the window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OffMotion {
    pub driven_m: f64,
    pub believed_m: f64,
}

impl MotionCheck {
    /// Starts over (a new belief).
    pub(crate) fn reset(&mut self) {
        self.marks.clear();
        self.distances.clear();
        self.last = None;
        self.path_m = 0.0;
        self.first_distance = None;
    }

    /// `Err` when, within the last window, the belief got farther from the target than it
    /// was by more than [`RECEDE_M`] plus the metres driven since.
    fn check_receding(&mut self, t: f64, distance: f64) -> Result<(), OffMotion> {
        if self.distances.back().is_none_or(|m| t - m.0 >= 1.0) {
            self.distances.push_back((t, self.path_m, distance));
        }
        while self.distances.front().is_some_and(|m| t - m.0 > WINDOW_S) {
            self.distances.pop_front();
        }
        let receded = self
            .distances
            .iter()
            .find(|&&(_, path, then)| distance - then > RECEDE_M + (self.path_m - path));
        match receded {
            Some(&(_, path, then)) => Err(OffMotion {
                driven_m: self.path_m - path,
                believed_m: distance - then,
            }),
            None => Ok(()),
        }
    }

    /// The robot moved by `command` for `dt` seconds.
    pub(crate) fn applied(&mut self, command: Velocity, dt: f64) {
        self.odometry = Unicycle::step(&self.odometry, command, dt);
        if self.first_distance.is_some() {
            self.path_m += command.v.abs() * dt;
        }
    }

    /// The belief at time `t` (metres, in the target's frame); `Err` when, over the last
    /// window, the robot drove at least [`MIN_DRIVEN_M`] and the belief moved less than
    /// [`MIN_FRACTION`] of that or more than [`MAX_FRACTION`] of it, or ended further from
    /// the target than it began; or, at any time, the belief is farther from the target
    /// than [`FARTHEST`] allows.
    pub(crate) fn observe(&mut self, t: f64, belief: &Pose2) -> Result<(), OffMotion> {
        let distance = belief.distance_to_origin();
        let first = *self.first_distance.get_or_insert(distance);
        if distance > FARTHEST.0 * (first + self.path_m) + FARTHEST.1 {
            return Err(OffMotion {
                driven_m: self.path_m,
                believed_m: distance - first,
            });
        }
        self.check_receding(t, distance)?;
        if let Some((odometry, then)) = self.last {
            let driven = (self.odometry.position() - odometry.position()).norm();
            if (belief.position() - then.position()).norm() > JUMP_M + driven {
                self.marks.clear();
            }
        }
        self.last = Some((self.odometry, *belief));
        if self.marks.back().is_none_or(|m| t - m.0 >= 1.0) {
            self.marks.push_back((t, self.odometry, *belief));
        }
        while self.marks.len() > 1 && t - self.marks[1].0 >= WINDOW_S {
            self.marks.pop_front();
        }
        let &(t0, odometry, then) = self.marks.front().expect("a mark was just pushed");
        if t - t0 < WINDOW_S {
            return Ok(());
        }
        let driven_m = (self.odometry.position() - odometry.position()).norm();
        let believed_m = (belief.position() - then.position()).norm();
        let fraction = believed_m / driven_m;
        let receding = belief.distance_to_origin() > then.distance_to_origin();
        if driven_m >= MIN_DRIVEN_M
            && (receding || !(MIN_FRACTION..=MAX_FRACTION).contains(&fraction))
        {
            return Err(OffMotion {
                driven_m,
                believed_m,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives straight at 0.3 m/s for 30 s at 10 Hz toward a target 20 m ahead, the belief
    /// moving `follow` of the way: the time the check first fails, if it does.
    fn drive(follow: f64) -> Option<f64> {
        let mut check = MotionCheck::default();
        let (dt, v) = (0.1, 0.3);
        for k in 0..300 {
            let t = k as f64 * dt;
            let belief = Pose2::new(0.0, follow * v * t - 20.0, 0.0);
            if check.observe(t, &belief).is_err() {
                return Some(t);
            }
            check.applied(Velocity::new(v, 0.0), dt);
        }
        None
    }

    #[test]
    fn a_belief_that_follows_the_motion_passes() {
        assert_eq!(drive(1.0), None);
        assert_eq!(drive(0.5), None);
    }

    #[test]
    fn a_stalled_belief_fails_after_one_window() {
        let t = drive(0.1).expect("a belief moving a tenth of the way must fail");
        assert!((WINDOW_S..WINDOW_S + 1.5).contains(&t), "{t}");
        assert!(drive(0.0).is_some());
    }

    /// A belief racing ahead (thrice the way, under the jump per frame), or moving away
    /// from the target while the robot drives to it, fails as a stall does; one 1.5× the
    /// way (a scale still being learned) passes.
    #[test]
    fn a_belief_racing_off_or_receding_fails_after_one_window() {
        for follow in [3.0, -1.0] {
            let t = drive(follow).expect("a belief racing off or receding must fail");
            assert!((WINDOW_S..WINDOW_S + 1.5).contains(&t), "{follow}: {t}");
        }
        assert_eq!(drive(1.5), None);
    }

    /// A belief that jumps back along the path (a map re-adjusted) and then follows the
    /// motion passes: the window starts again at the jump.
    #[test]
    fn a_jump_starts_the_window_again() {
        let mut check = MotionCheck::default();
        for k in 0..300 {
            let t = k as f64 * 0.1;
            let back = if t >= 3.0 { 2.0 } else { 0.0 };
            let belief = Pose2::new(0.0, 0.3 * t - back - 20.0, 0.0);
            assert!(check.observe(t, &belief).is_ok(), "{t}");
            check.applied(Velocity::new(0.3, 0.0), 0.1);
        }
    }

    /// A belief that jumps at every frame restarts the window each time; one walking away
    /// (1 m a frame from 20 m out) is caught once 3 m farther than the metres driven
    /// ([`RECEDE_M`], after 4 frames; the bound on its distance, [`FARTHEST`], would after
    /// 13); one jumping about on its way to the target never fails.
    #[test]
    fn a_jumping_belief_is_caught_once_farther_than_any_motion_allows() {
        let run = |belief: &dyn Fn(f64) -> f64| {
            let mut check = MotionCheck::default();
            (0..600).find(|&k| {
                let pose = Pose2::new(0.0, -belief(f64::from(k)), 0.0);
                let failed = check.observe(f64::from(k) * 0.1, &pose).is_err();
                check.applied(Velocity::new(0.3, 0.0), 0.1);
                failed
            })
        };
        let k = run(&|k| 20.0 + k).expect("a belief walking away must fail");
        assert_eq!(k, 4);
        let zigzag = |k: f64| (20.0 - 0.03 * k).max(0.0) + if k % 2.0 == 0.0 { 0.5 } else { -0.5 };
        assert_eq!(run(&zigzag), None);
    }

    /// Turning in place, or creeping under the distance judged, never fails.
    #[test]
    fn turning_in_place_is_not_judged() {
        let mut check = MotionCheck::default();
        for k in 0..600 {
            let t = k as f64 * 0.1;
            assert!(check.observe(t, &Pose2::ORIGIN).is_ok(), "{t}");
            check.applied(Velocity::new(0.02, 0.6), 0.1);
        }
    }
}
