//! What one period of a run produced, and why a run stopped: the typed record every shell
//! keeps (the simulator's samples, the status topic, a replay's rows) instead of its own.

use super::Phase;
use crate::control::{ControlError, Miss, SafetyState, ServoStep, StopReason};
use crate::geometry::Velocity;
use crate::observation::FrontendError;

/// Why a run stopped for good.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStop {
    /// The front end could not start from the initial and target images (the first match).
    Start(FrontendError),
    /// An order from outside (an operator's "stop"), with its words.
    Requested(String),
    /// The first frame after the pre-motion could not start the law.
    Begin(ControlError),
    /// The fail-safe stopped the robot: misses beyond its hold, or a false arrival.
    FailSafe(StopReason),
}

impl std::fmt::Display for RunStop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Start(why) => write!(f, "matching the initial and target images: {why}"),
            Self::Requested(why) => f.write_str(why),
            Self::Begin(e) => write!(f, "initial tensor: {e}"),
            Self::FailSafe(r) => r.fmt(f),
        }
    }
}

impl RunStop {
    /// A stable name of the cause, for grouping: `images`, `requested`, `begin`, or the
    /// fail-safe's [`StopReason::kind`].
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Start(_) => "images",
            Self::Requested(_) => "requested",
            Self::Begin(_) => "begin",
            Self::FailSafe(r) => r.kind(),
        }
    }

    /// Misses beyond the hold with no frame at all: what the watchdog's gaps end in.
    pub(super) fn no_frames(misses: usize) -> Self {
        Self::FailSafe(StopReason::Misses {
            miss: Miss::NoFrame,
            misses,
        })
    }
}

/// One period of a run: a frame, or a frame's absence, turned into what goes to the wheels.
#[derive(Debug, Clone, PartialEq)]
pub struct Period {
    /// The frame's stamp (or, for a period without one, the instant it was due), seconds.
    pub stamp: f64,
    /// Seconds since control began (the law's clock); `None` before it.
    pub t: Option<f64>,
    /// Where the run is after this period.
    pub phase: Phase,
    /// What goes to the wheels; `None`: nothing (the run had ended, and its zero went out).
    pub command: Option<Velocity>,
    /// The servo's step, once the law runs.
    pub step: Option<ServoStep>,
    /// Whether a frame came this period.
    pub frame: bool,
    /// Why the front end could not follow a pre-motion frame (the law reads none).
    pub tracking: Option<FrontendError>,
    /// Pre-motion periods without a frame in a row, the drive held through them (the law's
    /// holds are its step's [`SafetyState::Holding`]).
    pub blind: Option<usize>,
    /// Why the run stopped, on the period it stopped at.
    pub stop: Option<RunStop>,
}

impl Period {
    /// A period that only says where the run is.
    pub(super) fn quiet(stamp: f64, t: Option<f64>, phase: Phase, frame: bool) -> Self {
        Self {
            stamp,
            t,
            phase,
            command: None,
            step: None,
            frame,
            tracking: None,
            blind: None,
            stop: None,
        }
    }

    /// The fail-safe's word for the period: `ok`, `hold` (a command held through a missing
    /// or failed frame) or `stopped`.
    pub fn safety(&self) -> &'static str {
        match (&self.stop, self.step.as_ref().map(|s| &s.state)) {
            (Some(_), _) | (_, Some(SafetyState::Stopped { .. })) => "stopped",
            (_, Some(SafetyState::Holding { .. })) => "hold",
            _ if self.blind.is_some() => "hold",
            _ => "ok",
        }
    }

    /// Why the period gave the law nothing, or why the run stopped: a sentence and its
    /// stable kind ([`RunStop::kind`], [`Miss::kind`], `images` for a lost track).
    pub fn reason(&self) -> Option<(String, &'static str)> {
        if let Some(stop) = &self.stop {
            return Some((stop.to_string(), stop.kind()));
        }
        match self.step.as_ref().map(|s| &s.state) {
            Some(SafetyState::Holding { reason, .. }) => Some((reason.to_string(), reason.kind())),
            Some(SafetyState::Stopped { reason }) => Some((reason.to_string(), reason.kind())),
            _ if self.blind.is_some() => Some((Miss::NoFrame.to_string(), Miss::NoFrame.kind())),
            _ => self.tracking.map(|t| (t.to_string(), "images")),
        }
    }
}
