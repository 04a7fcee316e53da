//! Our law ("robust"): localize from the images (see [`Localizer`]), turn toward the target
//! position, drive to it steering at it, then turn in place to the target heading. It starts
//! from any heading, needs no φ1, and its end point is the image-matching pose.
//!
//! Its state is explicit: a [`Stage`] — starting (no localizer yet: the drive to a baseline,
//! `start.rs`) or localized — and the [`Approach`] on the belief (`approach.rs`: align,
//! drive, rotate, straight, done), with the checks that span both: the motion check of the
//! belief against the commands, the seconds without a frame that fits, the fresh starts
//! used. The tuning behind its constants: docs/decisions/2026-12-24-robust-law-tuning.md.

mod approach;
mod params;
mod start;
#[cfg(test)]
mod tests;

pub use params::RobustLawParams;
pub(crate) use start::MIN_BASELINE;

use super::{
    false_arrival, view_spread, ControlError, ControlOutput, Controller, Diagnostics,
    LocalizeError, Localizer, Mode, Observation,
};
use crate::geometry::{Pose2, Velocity};
use crate::localize::motion_check::MotionCheck;
use approach::{Approach, PLANNED_REAPPROACH_M};
use start::{Start, MAX_RELOCALIZATIONS};

/// Seconds of frames in a row that fit no pose which the law rides out on dead reckoning
/// while it believes the target nearer than [`PLANNED_REAPPROACH_M`] (over centimetres the
/// commands drift far less than a pose from a handful of bearings): a fisheye turning in
/// place to re-approach can lose most of its tracks for a while. Enough for a half turn at
/// the default turn rate and the short drive after.
const MAX_BLIND_NEAR_S: f64 = 10.0;

/// Whether the law has a belief yet.
#[derive(Debug, Clone)]
enum Stage {
    /// No localizer: the drive to a baseline, a start tried each frame.
    Starting(Start),
    /// Localized: the approach runs on its belief.
    Localized(Box<Localizer>),
}

/// The robust law's state (see the module doc).
#[derive(Debug, Clone)]
pub struct RobustLaw {
    params: RobustLawParams,
    stage: Stage,
    approach: Approach,
    /// The belief against the commands applied, over every start (a fresh one resets it).
    motion: MotionCheck,
    /// Seconds since the last frame that fit a pose (see [`MAX_BLIND_NEAR_S`]).
    blind_s: f64,
    /// Fresh starts used (see [`MAX_RELOCALIZATIONS`]).
    relocalizations: usize,
    /// The last update's time and command.
    last: Option<(f64, Velocity)>,
    /// The last control period seen while starting, seconds.
    period_s: f64,
    /// The command the robot was last sent (through its limits), if the caller says.
    applied: Option<Velocity>,
}

impl RobustLaw {
    /// The straight drive before `begin`, as the commands sent drove it, metres.
    pub fn set_premotion_m(&mut self, m: f64) {
        self.params.premotion_m = m;
    }

    pub fn new(params: RobustLawParams) -> Self {
        Self {
            params,
            stage: Stage::Starting(Start::at(Pose2::ORIGIN, None)),
            approach: Approach::new(&params),
            motion: MotionCheck::default(),
            blind_s: 0.0,
            relocalizations: 0,
            last: None,
            period_s: 0.0,
            applied: None,
        }
    }

    pub fn params(&self) -> &RobustLawParams {
        &self.params
    }

    fn localizer(&self) -> Option<&Localizer> {
        match &self.stage {
            Stage::Localized(l) => Some(l),
            Stage::Starting(_) => None,
        }
    }

    /// The projection centre's offset (u, v, pixels) the localizer reads bearings with,
    /// when it fits one (zero until it believes an offset).
    pub fn centre_offset_px(&self) -> Option<[f64; 2]> {
        let c = self.localizer()?.centre_offset_px();
        self.params.localizer.estimate_centre.then_some([c.x, c.y])
    }

    /// Whether an arrival is doubted: the spread of the bearing differences between the
    /// current view and the target image ([`view_spread`]) past the limit, while a fresh start
    /// is left. Less robust to wrong matches than the median, it only tries a fresh start,
    /// once. Where the robot
    /// really is at the target, the current and target views coincide, no geometry fits, and
    /// the arrival stands (for the fail-safe's median check, robust to wrong matches below
    /// half, to judge); metres away, the whole way driven is a wide baseline and the law
    /// starts again from there.
    fn arrival_doubted(&self, frame: &Observation<'_>) -> bool {
        let limit = self.params.arrival_view_deg;
        self.relocalizations < MAX_RELOCALIZATIONS
            && false_arrival(view_spread(frame.triplets), frame.triplets.len(), limit).is_some()
    }

    /// This period's output.
    fn output(
        &self,
        command: Velocity,
        mode: Mode,
        belief: Option<Pose2>,
        frame: &Observation<'_>,
    ) -> ControlOutput {
        ControlOutput {
            command,
            mode,
            diagnostics: Diagnostics::Robust {
                belief,
                outputs: frame.tensor.map(|t| t.outputs()).ok(),
                centre_offset_px: self.centre_offset_px(),
            },
        }
    }

    /// A frame that fit no pose: ridden out near the target for a while, else the run's end.
    fn blind(&mut self, dt: f64, pose: &Pose2, why: LocalizeError) -> Result<(), ControlError> {
        self.blind_s += dt;
        let near = pose.distance_to_origin() < PLANNED_REAPPROACH_M;
        if near && self.blind_s <= MAX_BLIND_NEAR_S {
            Ok(())
        } else {
            Err(ControlError::Localize(why))
        }
    }
}

/// The bearing of the target position from `pose`: 0 dead ahead, positive to the right.
fn target_bearing(pose: &Pose2) -> f64 {
    let t = pose.target_in_frame();
    t.x.atan2(t.y)
}

impl Controller for RobustLaw {
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        self.approach = Approach::new(&self.params);
        self.motion = MotionCheck::default();
        self.blind_s = 0.0;
        self.relocalizations = 0;
        self.last = None;
        self.period_s = 0.0;
        self.applied = None;
        self.stage = self.first_stage(initial);
        Ok(())
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        let (t0, sent) = self.last.unwrap_or((t, Velocity::ZERO));
        let dt = t - t0;
        let Stage::Localized(localizer) = &mut self.stage else {
            return self.start_late(t, dt, sent, frame);
        };
        let seen = localizer.update(frame, sent, dt);
        let pose = localizer.pose_m();
        let applied = self.applied.unwrap_or(sent);
        self.motion.applied(applied, dt);
        self.approach.applied(applied, dt);
        // The motion is counted up to now whatever the frame: on a miss the fail-safe holds
        // `sent`, and the next period starts here.
        self.last = Some((t, sent));
        match seen {
            Ok(()) => self.blind_s = 0.0,
            // The belief moved by the commands; near the target, it stands for a while.
            Err(why) => self.blind(dt, &pose, why)?,
        }
        if let Err(off) = self.motion.observe(t, &pose) {
            if self.relocalizations >= MAX_RELOCALIZATIONS {
                return Err(ControlError::Localize(LocalizeError::OffMotion {
                    believed_m: off.believed_m,
                    driven_m: off.driven_m,
                }));
            }
            return self.relocalize(t, frame, None);
        }
        let alpha = target_bearing(&pose);
        if t > self.params.max_seconds {
            self.approach.mode = Mode::Done;
        }
        let was = self
            .approach
            .advance(&self.params, t, &pose, alpha, (sent, dt));
        if self.approach.mode == Mode::Done && was != Mode::Done {
            if self.blind_s > 0.0 {
                // An arrival is judged on a frame that fits (the fail-safe checks its view).
                self.approach.mode = was;
            } else if self.arrival_doubted(frame) {
                let doubted = self.localizer().cloned().map(Box::new);
                return self.relocalize(t, frame, doubted);
            }
        }
        let command = self.approach.command(&self.params, &pose, alpha);
        self.last = Some((t, command));
        Ok(self.output(command, self.approach.mode, Some(pose), frame))
    }

    fn horizon_s(&self) -> f64 {
        self.params.max_seconds
    }

    /// Only to start the localizer, so not while the straight start is still short of
    /// its 1 m baseline (two periods' margin): from then on the bearings suffice.
    fn wants_tensor(&self) -> bool {
        self.start_wants_tensor()
    }

    fn applied(&mut self, command: Velocity) {
        self.applied = Some(command);
    }
}
