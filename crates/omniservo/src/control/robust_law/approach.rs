//! The approach on the belief, once localized: turn toward the target position (align),
//! drive to it steering at it (drive), turn in place to the target heading (rotate), and
//! after a rotation that leaves the target off, approach again — straight along the
//! heading's line, or by a planned re-approach — until done. The modes and what their
//! transitions count (docs/robust-law.md; the tuning: docs/decisions/2026-12-24-robust-law-tuning.md).

use super::RobustLawParams;
use crate::control::reapproach::Reapproach;
use crate::control::Mode;
use crate::geometry::{wrap_angle, Pose2, Velocity};

/// Final approaches allowed before the law settles for where it is.
const MAX_APPROACHES: usize = 3;

/// Within this many position tolerances of the target, the approach gets this long (s) to
/// finish before the law settles where it is and turns to the heading: noise or a biased
/// belief can hold the believed distance just above the tolerance.
const SETTLE: (f64, f64) = (10.0, 15.0);

/// The most an alignment may turn in place (radians): a full turn that never brought the
/// target ahead means the belief turns with the robot (a miscalibrated camera's bearings
/// do); the law turns to the heading instead.
const MAX_ALIGN_TURN: f64 = std::f64::consts::TAU;

/// Frames the heading must stay reached before the final rotation decides between done and
/// another approach: the belief follows the resections at the localizer's gain per frame,
/// and only at the target heading do they stop misleading, so it is let catch up
/// (1 − 0.95⁴⁰ = 87 %).
pub(super) const ROTATE_DWELL_FRAMES: u32 = 40;

/// A second or later re-approach to a target believed nearer than this (metres, at the
/// target heading) is driven by dead reckoning ([`Reapproach`]): the first, by the belief,
/// did not bring the robot there.
pub(super) const PLANNED_REAPPROACH_M: f64 = 0.1;

/// Where the approach is, and what its transitions count.
#[derive(Debug, Clone)]
pub(super) struct Approach {
    pub(super) mode: Mode,
    /// Final rotations finished (see [`MAX_APPROACHES`]).
    approaches: usize,
    /// Radians turned in the current alignment (see [`MAX_ALIGN_TURN`]).
    turned: f64,
    /// Since when the approach has been within [`SETTLE`] of the target.
    near_since: Option<f64>,
    /// Frames since the heading was reached in the final rotation (see
    /// [`ROTATE_DWELL_FRAMES`]).
    heading_frames: u32,
    /// The re-approach under way, when it is driven by dead reckoning.
    plan: Option<Reapproach>,
}

impl Approach {
    /// The start of an approach: align, or the posture law when the law steers by it.
    pub(super) fn new(p: &RobustLawParams) -> Self {
        Self {
            mode: Self::first_mode(p),
            approaches: 0,
            turned: 0.0,
            near_since: None,
            heading_frames: 0,
            plan: None,
        }
    }

    /// The robot was sent `command` for `dt` seconds (a planned re-approach dead-reckons).
    pub(super) fn applied(&mut self, command: Velocity, dt: f64) {
        if let Some(plan) = &mut self.plan {
            plan.applied(command, dt);
        }
    }

    /// One period at time `t` on the believed `pose` whose target bearing is `alpha`, after
    /// `sent` for `dt` seconds: settles a lingering approach, counts the alignment's turn and
    /// takes the next mode. Returns the mode before that last step.
    pub(super) fn advance(
        &mut self,
        p: &RobustLawParams,
        t: f64,
        pose: &Pose2,
        alpha: f64,
        (sent, dt): (Velocity, f64),
    ) -> Mode {
        self.settle(p, t, pose);
        self.turned = match self.mode {
            Mode::Align => self.turned + sent.omega.abs() * dt,
            _ => 0.0,
        };
        let was = self.mode;
        self.mode = self.next_mode(p, pose, alpha);
        was
    }

    /// The mode an approach starts in.
    fn first_mode(p: &RobustLawParams) -> Mode {
        match p.posture {
            Some(_) => Mode::Posture,
            None => Mode::Align,
        }
    }

    /// A fresh start of the localizer: the first mode again, no plan.
    pub(super) fn restart(&mut self, p: &RobustLawParams) {
        self.plan = None;
        self.mode = Self::first_mode(p);
    }

    /// A doubted arrival that stands: back in the final rotation, its dwell over, the
    /// approach it finished not counted, so the next frame decides as before the doubt.
    pub(super) fn stand(&mut self) {
        self.mode = Mode::Rotate;
        self.heading_frames = ROTATE_DWELL_FRAMES;
        self.approaches = self.approaches.saturating_sub(1);
    }

    /// The next mode from the believed pose (metres).
    fn next_mode(&mut self, p: &RobustLawParams, pose: &Pose2, alpha: f64) -> Mode {
        if let Some(plan) = &mut self.plan {
            return plan.mode(p.position_tolerance_m).unwrap_or_else(|| {
                self.plan = None;
                Mode::Rotate
            });
        }
        if let Some(posture) = &p.posture {
            return posture.next_mode(self.mode, pose);
        }
        let rho = pose.distance_to_origin();
        let heading_ok = wrap_angle(pose.phi).abs() < p.heading_tolerance_deg.to_radians();
        match self.mode {
            Mode::Align | Mode::Drive if rho < p.position_tolerance_m => Mode::Rotate,
            Mode::Align if self.turned > MAX_ALIGN_TURN => Mode::Rotate,
            Mode::Straight if pose.target_in_frame().y.abs() < p.position_tolerance_m => {
                Mode::Rotate
            }
            Mode::Align if alpha.abs() < p.drive_deg.to_radians() => Mode::Drive,
            Mode::Drive if alpha.abs() > p.align_deg.to_radians() => Mode::Align,
            Mode::Rotate if heading_ok && self.heading_frames < ROTATE_DWELL_FRAMES => {
                self.heading_frames += 1;
                Mode::Rotate
            }
            Mode::Rotate if heading_ok => self.after_rotation(p, pose, alpha),
            m => m,
        }
    }

    /// The heading reached and dwelt on: done, or which approach next.
    fn after_rotation(&mut self, p: &RobustLawParams, pose: &Pose2, alpha: f64) -> Mode {
        self.heading_frames = 0;
        self.approaches += 1;
        let rho = pose.distance_to_origin();
        let behind = wrap_angle(alpha - std::f64::consts::PI).abs();
        if rho <= p.reapproach_m || self.approaches >= MAX_APPROACHES {
            Mode::Done
        } else if behind < p.align_deg.to_radians()
            || (alpha.abs() < p.align_deg.to_radians()
                && pose.target_in_frame().x.abs() < p.reapproach_m)
        {
            // Overshot or short, the target about on the heading's line: straight along
            // it rather than turn. Away from the target heading is where a miscalibrated
            // camera misleads most (the bearings' errors turn with the robot, and only at
            // the target heading do they cancel).
            Mode::Straight
        } else {
            if rho < PLANNED_REAPPROACH_M && self.approaches > 1 {
                self.plan = Some(Reapproach::new(pose.target_in_frame()));
            }
            Mode::Align
        }
    }

    /// Ends an approach that lingers near the target (see [`SETTLE`]).
    fn settle(&mut self, p: &RobustLawParams, t: f64, pose: &Pose2) {
        let approaching = matches!(self.mode, Mode::Align | Mode::Drive | Mode::Straight);
        let near = pose.distance_to_origin() < SETTLE.0 * p.position_tolerance_m;
        if !(approaching && near) {
            self.near_since = None;
            return;
        }
        let since = *self.near_since.get_or_insert(t);
        if t - since > SETTLE.1 {
            self.mode = Mode::Rotate;
            self.near_since = None;
            self.plan = None;
        }
    }

    /// The command of the mode on the believed `pose`.
    pub(super) fn command(&self, p: &RobustLawParams, pose: &Pose2, alpha: f64) -> Velocity {
        if let Some(plan) = &self.plan {
            return plan.command(p);
        }
        let rho = pose.distance_to_origin();
        let turn = |w: f64| w.clamp(-p.omega_max, p.omega_max);
        match self.mode {
            Mode::Align => Velocity::new(0.0, turn(-p.k_alpha * alpha)),
            Mode::Drive => {
                let v = p.v_max * (rho / p.slow_radius_m).min(1.0) * alpha.cos().max(0.0);
                Velocity::new(v, turn(-p.k_alpha * alpha))
            }
            Mode::Straight => {
                // The heading kept: only the distance along it is corrected.
                let ahead = pose.target_in_frame().y;
                Velocity::new(p.v_max * (ahead / p.slow_radius_m).clamp(-1.0, 1.0), 0.0)
            }
            Mode::Rotate => Velocity::new(0.0, turn(-p.k_phi * wrap_angle(pose.phi))),
            Mode::Posture => match &p.posture {
                Some(posture) => posture.command(pose, (p.v_max, p.omega_max)),
                None => Velocity::ZERO,
            },
            _ => Velocity::ZERO,
        }
    }
}
