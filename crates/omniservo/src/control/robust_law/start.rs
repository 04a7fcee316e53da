//! Starting the localizer: on the first frame after a long enough pre-motion, else after a
//! straight drive to the baseline and an arc, a start tried on every frame; and starting it
//! afresh when the first geometry proves wrong (the belief stalled or raced off, or an
//! arrival is doubted).

use super::{RobustLaw, Stage};
use crate::control::{
    ControlError, ControlOutput, Controller, LocalizeError, Localizer, Mode, Observation,
};
use crate::geometry::{Pose2, Velocity};

/// When the first frame fits no geometry (too short a baseline, or the pre-motion ran along
/// the line to the target, where the three centres are collinear and the decomposition
/// has a double root), the law drives on along an arc — v m/s, ω rad/s — for at most
/// this far (m) from the start and this far along the arc, retrying every frame.
pub(super) const EXTRA_PREMOTION: (f64, f64, f64) = (0.1, 0.15, 1.5);

/// The law starts only once the robot has driven straight this far (m), at this speed
/// (m/s) past a shorter pre-motion: under 1 px of noise the first tensor from a 10 cm
/// baseline can put the belief metres off (docs/method.md asks ≥ 1 m for the same reason).
pub(crate) const MIN_BASELINE: (f64, f64) = (0.2, 1.0);

/// Fresh starts from a later frame (see [`RobustLaw::relocalize`]) before the law gives up.
pub(super) const MAX_RELOCALIZATIONS: usize = 1;

/// The drive while the localizer has not started.
#[derive(Debug, Clone)]
pub(super) struct Start {
    /// Where the robot went (initial camera's frame, metres): the straight pre-motion, then
    /// the arc.
    pub(super) odometry: Pose2,
    /// Metres driven along the arc of [`EXTRA_PREMOTION`] so far.
    arc_m: f64,
    /// The localizer of an arrival in doubt ([`RobustLaw::arrival_doubted`]), while the law
    /// tries to start afresh: if the frame fits no geometry, the arrival stands.
    doubted: Option<Box<Localizer>>,
}

impl Start {
    pub(super) fn at(odometry: Pose2, doubted: Option<Box<Localizer>>) -> Self {
        Self {
            odometry,
            arc_m: 0.0,
            doubted,
        }
    }
}

impl RobustLaw {
    /// The stage of a law begun on `initial` after the pre-motion: localized on it if the
    /// drive was long enough and it fits a geometry, else starting.
    pub(super) fn first_stage(&self, initial: &Observation<'_>) -> Stage {
        let odometry = Pose2::new(0.0, self.params.premotion_m, 0.0);
        let localizer = (self.params.premotion_m >= MIN_BASELINE.1)
            .then(|| Localizer::begin(self.params.localizer, initial, odometry).ok())
            .flatten();
        match localizer {
            Some(l) => Stage::Localized(Box::new(l)),
            None => Stage::Starting(Start::at(odometry, None)),
        }
    }

    /// Whether the next frame's tensor is needed: while starting, once the straight drive is
    /// within two periods of its baseline.
    pub(super) fn start_wants_tensor(&self) -> bool {
        let Stage::Starting(start) = &self.stage else {
            return false;
        };
        let ahead = 2.0 * MIN_BASELINE.0 * self.period_s;
        start.odometry.distance_to_origin() + ahead >= MIN_BASELINE.1
    }

    /// Extends the pre-motion until a frame fits a geometry (see [`EXTRA_PREMOTION`]).
    pub(super) fn start_late(
        &mut self,
        t: f64,
        dt: f64,
        sent: Velocity,
        frame: &Observation<'_>,
    ) -> Result<ControlOutput, ControlError> {
        let Stage::Starting(start) = &mut self.stage else {
            return Err(ControlError::NotStarted);
        };
        start.odometry = crate::robot::Unicycle::step(&start.odometry, sent, dt);
        if dt > 0.0 {
            self.period_s = dt;
        }
        let driven = start.odometry.distance_to_origin();
        if driven >= MIN_BASELINE.1 {
            start.arc_m += sent.v.abs() * dt;
        }
        let extra = (driven - self.params.premotion_m.max(MIN_BASELINE.1)).max(start.arc_m);
        let started = if driven < MIN_BASELINE.1 {
            Err(LocalizeError::ShortDrive {
                driven_m: driven,
                needed_m: MIN_BASELINE.1,
            })
        } else {
            Localizer::begin(self.params.localizer, frame, start.odometry)
        };
        if let (Err(_), Some(l)) = (&started, start.doubted.take()) {
            return Ok(self.arrival_stands(t, *l, frame));
        }
        match started {
            Ok(l) => {
                self.stage = Stage::Localized(Box::new(l));
                self.last = None;
                self.update(t, frame)
            }
            Err(e) if extra >= EXTRA_PREMOTION.2 => Err(ControlError::Localize(e)),
            Err(_) => {
                let command = if driven < MIN_BASELINE.1 {
                    Velocity::new(MIN_BASELINE.0, 0.0)
                } else {
                    Velocity::new(EXTRA_PREMOTION.0, EXTRA_PREMOTION.1)
                };
                self.last = Some((t, command));
                Ok(self.output(command, Mode::Drive, None, frame))
            }
        }
    }

    /// The belief stalled while the robot drove, or raced off (the motion check), or its
    /// arrival is doubted (then `doubted` is its localizer): the first geometry was wrong.
    /// The robot stops, and the next frame (its tensor asked for) starts the localizer
    /// afresh from the whole way driven, a far wider baseline than the first (the caller
    /// checks that a fresh start is left, [`MAX_RELOCALIZATIONS`]).
    pub(super) fn relocalize(
        &mut self,
        t: f64,
        frame: &Observation<'_>,
        doubted: Option<Box<Localizer>>,
    ) -> Result<ControlOutput, ControlError> {
        let Stage::Localized(localizer) = &self.stage else {
            return Err(ControlError::NotStarted);
        };
        self.stage = Stage::Starting(Start::at(localizer.odometry_m(), doubted));
        self.relocalizations += 1;
        self.motion.reset();
        self.approach.restart(&self.params);
        self.last = Some((t, Velocity::ZERO));
        Ok(self.output(Velocity::ZERO, Mode::Align, None, frame))
    }

    /// A doubted arrival that no fresh start could replace: the law goes back to where it
    /// was, its final rotation's dwell over, so the next frame decides done or another
    /// approach as before the doubt (this frame's bearings are MSAC's inliers of the fresh
    /// start's tensor; the fail-safe judges an arrival on the next one's, all of them).
    fn arrival_stands(
        &mut self,
        t: f64,
        localizer: Localizer,
        frame: &Observation<'_>,
    ) -> ControlOutput {
        let pose = localizer.pose_m();
        self.stage = Stage::Localized(Box::new(localizer));
        self.approach.stand();
        self.last = Some((t, Velocity::ZERO));
        self.output(Velocity::ZERO, Mode::Rotate, Some(pose), frame)
    }
}
