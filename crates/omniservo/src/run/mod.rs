//! The robot side of the loop from "a frame arrived, stamped t" to "this command goes to the
//! wheels", as one object every shell runs: the simulator, the ROS 2 node and a replay only
//! deliver frames with their stamps (or say a period passed without one) and apply the
//! commands they get back.
//!
//! A run starts at its first frame (the initial image), drives the pre-motion by the
//! stamps' clock through the command limits (docs/method.md, "Pre-motion"), starts the law
//! on the first frame after it, and steps the [`Servo`] on every frame after that, until the
//! law is done or the run stops. A gap in the stamps longer than the frame timeout is a
//! period without a frame, whatever the clock: the fail-safe holds the last command for its
//! hold, then stops (docs/decisions/2026-12-24-one-run.md).

mod period;
mod phase;
mod source;

pub use period::{Period, RunStop};
pub use phase::Phase;
pub use source::{FrameSource, Given};

use crate::control::{
    LawConfig, Measurement, SafetyState, Servo, ServoConfig, ServoConfigError, ServoStep,
};
use crate::geometry::Velocity;
use crate::param::ParamError;

/// What a run is set up with: the servo's configuration and the camera's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunConfig {
    pub servo: ServoConfig,
    /// The camera's nominal frame period, seconds: the first command's period, and that of
    /// a frame whose stamp repeats or goes backwards.
    pub period_s: f64,
    /// Longest gap after a frame while the robot moves before the watchdog counts a period
    /// without one, seconds; it counts one each `period_s` after that, and the fail-safe's
    /// `hold_s` decides when they stop the robot.
    pub frame_timeout_s: f64,
}

impl RunConfig {
    /// The default frame timeout, seconds: five periods of a 10 Hz camera.
    pub const FRAME_TIMEOUT_S: f64 = 0.5;

    /// The servo's configuration ([`ServoConfig::validate`]), then both times finite and
    /// positive (the watchdog counts gaps in them).
    pub fn validate(&self) -> Result<(), ServoConfigError> {
        self.servo.validate()?;
        let positive = |x: f64| x > 0.0;
        let times = [
            ("period_s", self.period_s),
            ("frame_timeout_s", self.frame_timeout_s),
        ];
        for (name, value) in times {
            ParamError::check(name, value, positive, "must be > 0 s")
                .map_err(ServoConfigError::Clock)?;
        }
        Ok(())
    }
}

/// The stamps a run has seen.
#[derive(Debug, Clone, Copy, Default)]
struct Clock {
    /// The first frame's.
    start: f64,
    /// The first control frame's: the law's time 0.
    control: Option<f64>,
    /// The last period's (a frame's, or the instant a missing one was counted at).
    last_period: Option<f64>,
    /// The last frame's.
    last_frame: f64,
}

/// The robot side of the loop; see the module documentation.
#[derive(Debug, Clone)]
pub struct Run {
    config: RunConfig,
    servo: Servo,
    phase: Phase,
    clock: Clock,
    /// The last command sent, and the metres the pre-motion's commands drove.
    sent: Velocity,
    driven_m: f64,
    /// Pre-motion periods without a frame in a row.
    blind: usize,
    stop: Option<RunStop>,
}

impl Run {
    pub fn new(config: &RunConfig) -> Self {
        Self {
            config: *config,
            servo: Servo::new(&config.servo),
            phase: Phase::WaitingForStart,
            clock: Clock::default(),
            sent: Velocity::ZERO,
            driven_m: 0.0,
            blind: 0,
            stop: None,
        }
    }

    pub fn config(&self) -> &RunConfig {
        &self.config
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Why the run stopped, once it has.
    pub fn stopped(&self) -> Option<&RunStop> {
        self.stop.as_ref()
    }

    /// Done or stopped: nothing more goes to the wheels.
    pub fn is_finished(&self) -> bool {
        matches!(self.phase, Phase::Done | Phase::Stopped)
    }

    /// The servo inside (its estimates of φ1 and of the projection centre, its horizon).
    pub fn servo(&self) -> &Servo {
        &self.servo
    }

    /// The law's time at `stamp`: seconds since control began, once it has.
    pub fn control_time(&self, stamp: f64) -> Option<f64> {
        self.clock.control.map(|c| stamp - c)
    }

    /// The stamp control began at, once it has.
    pub fn control_start(&self) -> Option<f64> {
        self.clock.control
    }

    /// Metres the pre-motion's commands drove (all of them, once control began).
    pub fn premotion_driven_m(&self) -> f64 {
        self.driven_m
    }

    /// The initial image's frame, stamped `stamp`: the pre-motion starts (the shell made its
    /// front end from this image, so nothing is measured in it).
    pub fn start(&mut self, stamp: f64) -> Period {
        if self.phase != Phase::WaitingForStart {
            return Period::quiet(stamp, self.control_time(stamp), self.phase, true);
        }
        self.clock = Clock {
            start: stamp,
            control: None,
            last_period: None,
            last_frame: stamp,
        };
        self.phase = Phase::Premotion;
        self.premotion_command(stamp, true)
    }

    /// A frame stamped `stamp`: the run asks `source` for what it needs of it.
    pub fn frame(&mut self, stamp: f64, source: &mut dyn FrameSource) -> Period {
        match self.phase {
            Phase::WaitingForStart => self.start(stamp),
            Phase::Premotion => {
                self.clock.last_frame = stamp;
                self.blind = 0;
                let premotion = self.config.servo.premotion;
                if premotion.is_over(stamp - self.clock.start) {
                    return self.begin(stamp, source.measure());
                }
                let tracking = if premotion.track {
                    source.track().err()
                } else {
                    None
                };
                Period {
                    tracking,
                    ..self.premotion_command(stamp, true)
                }
            }
            p if p.is_control() => {
                self.clock.last_frame = stamp;
                let dt = self.advance(stamp);
                self.control_step(stamp, dt, source.measure(), true)
            }
            _ => Period::quiet(stamp, self.control_time(stamp), self.phase, true),
        }
    }

    /// A period that passed without a frame, due at `stamp` (a lockstep simulator's dropped
    /// frame; the watchdog's gaps): the fail-safe holds the last command, then stops.
    pub fn missing(&mut self, stamp: f64) -> Period {
        match self.phase {
            Phase::Premotion => {
                self.blind += 1;
                if stamp - self.clock.last_frame > self.config.servo.failsafe.hold_s {
                    return self.halt(stamp, RunStop::no_frames(self.blind), false);
                }
                Period {
                    blind: Some(self.blind),
                    ..self.premotion_command(stamp, false)
                }
            }
            p if p.is_control() => {
                let dt = self.advance(stamp);
                self.control_step(stamp, dt, Measurement::Missing, false)
            }
            _ => Period::quiet(stamp, self.control_time(stamp), self.phase, false),
        }
    }

    /// The watchdog on stamps: with no frame for `frame_timeout_s` by `now` while the robot
    /// moves, the period without a frame that was due then, and one each `period_s` after
    /// (the fail-safe holds, then stops). Call it until `None` (a replay's gap may hold
    /// several); a live shell calls it with its clock in stamp time.
    pub fn watchdog(&mut self, now: f64) -> Option<Period> {
        if !self.phase.is_moving() {
            return None;
        }
        let last = self.clock.last_period?;
        let wait = if last == self.clock.last_frame {
            self.config.frame_timeout_s
        } else {
            self.config.period_s
        };
        let due = last + wait;
        // A wait that does not move the clock on (refused by `validate`) counts no gap:
        // calling this until `None` must end.
        (due > last && now >= due).then(|| self.missing(due))
    }

    /// Stops for good for a cause from outside the loop (an operator's order, a front end
    /// that could not start): one zero command, then nothing.
    pub fn stop(&mut self, stamp: f64, reason: RunStop) -> Option<Period> {
        if self.is_finished() {
            return None;
        }
        Some(self.halt(stamp, reason, false))
    }

    /// The first frame after the pre-motion: the law starts on it and steps on it.
    fn begin(&mut self, stamp: f64, measurement: Measurement<'_>) -> Period {
        let dt = self.advance(stamp);
        if let Err(e) = self.servo.begin(measurement, self.driven_m) {
            return self.halt(stamp, RunStop::Begin(e), true);
        }
        self.clock.control = Some(stamp);
        self.phase = match self.config.servo.law {
            LawConfig::Robust(_) | LawConfig::Homography(_) => Phase::Localize,
            LawConfig::Epipolar(_) => Phase::Align,
            LawConfig::Paper(_) | LawConfig::PaperEstimatedPhi1(_) => Phase::Step1,
        };
        self.control_step(stamp, dt, measurement, true)
    }

    /// The servo's step on this period's measurement, `dt` after the previous period.
    fn control_step(
        &mut self,
        stamp: f64,
        dt: f64,
        measurement: Measurement<'_>,
        frame: bool,
    ) -> Period {
        let t = stamp - self.clock.control.unwrap_or(stamp);
        let step = self.servo.step(t, dt, measurement);
        let mut command = step.command;
        let mut stopped = None;
        match &step.state {
            SafetyState::Stopped { reason } => {
                stopped = Some(RunStop::FailSafe(reason.clone()));
                self.stop.clone_from(&stopped);
                self.phase = Phase::Stopped;
                command = Velocity::ZERO;
            }
            _ => {
                if let Some(out) = step.output {
                    self.phase = Phase::of(&out);
                }
                if self.phase == Phase::Done {
                    command = Velocity::ZERO;
                }
            }
        }
        self.sent = command;
        Period {
            stop: stopped,
            ..self.record(stamp, Some(t), Some(command), Some(step), frame)
        }
    }

    /// The pre-motion's command at `stamp`, through the limits (zero once its time is over
    /// and no frame has come to start the law on).
    fn premotion_command(&mut self, stamp: f64, frame: bool) -> Period {
        let dt = self.advance(stamp);
        let premotion = self.config.servo.premotion;
        let wanted = if premotion.is_over(stamp - self.clock.start) {
            Velocity::ZERO
        } else {
            Velocity::new(premotion.speed, 0.0)
        };
        let command = self.servo.limit(wanted, dt);
        self.sent = command;
        self.record(stamp, None, Some(command), None, frame)
    }

    /// Stops for good: one zero command.
    fn halt(&mut self, stamp: f64, reason: RunStop, frame: bool) -> Period {
        if self.phase.is_moving() {
            self.advance(stamp);
        }
        self.stop = Some(reason.clone());
        self.phase = Phase::Stopped;
        self.sent = Velocity::ZERO;
        let t = self.control_time(stamp);
        Period {
            stop: Some(reason),
            ..self.record(stamp, t, Some(Velocity::ZERO), None, frame)
        }
    }

    /// Seconds since the previous period by the stamps (the nominal period for the first, or
    /// for a stamp that repeats or goes backwards); the pre-motion's drive accumulates.
    fn advance(&mut self, stamp: f64) -> f64 {
        let since = self.clock.last_period.map(|last| stamp - last);
        let dt = match since {
            Some(dt) if dt.is_finite() && dt > 0.0 => dt,
            _ => self.config.period_s,
        };
        if self.phase == Phase::Premotion && since.is_some() {
            self.driven_m += self.sent.v * dt;
        }
        if since.is_none_or(|dt| dt > 0.0) {
            self.clock.last_period = Some(stamp);
        }
        dt
    }

    fn record(
        &self,
        stamp: f64,
        t: Option<f64>,
        command: Option<Velocity>,
        step: Option<ServoStep>,
        frame: bool,
    ) -> Period {
        Period {
            command,
            step,
            ..Period::quiet(stamp, t, self.phase, frame)
        }
    }
}

#[cfg(test)]
mod tests;
