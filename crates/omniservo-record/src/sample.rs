//! The samples a run leaves behind: pose, command, tensor, outputs and the loop's phase at
//! every control period, from which the CSV, the figures and the scores are made.

use omniservo::control::SafetyState;
use omniservo::run::{Period, Phase as RunPhase};
use omniservo::{Mode, Pose2, Tensor1D, Velocity};

/// What the loop was doing at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Driving forward before control, so that the current view leaves the initial one.
    Premotion,
    Control(Mode),
    /// The fail-safe held the last good command (no estimate this period).
    Hold,
    /// The fail-safe stopped the robot.
    Stopped,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Self::Premotion => "premotion",
            Self::Control(m) => m.name(),
            Self::Hold => "hold",
            Self::Stopped => "stopped",
        }
    }
}

/// One control period of a run. The law's quantities are `None` where the law gave none:
/// in the pre-motion, when the fail-safe held or stopped, and for a law without them (the
/// robust law has no outputs ξ nor det M).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Seconds since the start of control (negative during the pre-motion).
    pub t: f64,
    /// True pose at the sample (the simulator's knowledge, never the controller's).
    pub pose: Pose2,
    pub command: Velocity,
    /// ξ1, ξ2 of (10), and their references of (17).
    pub outputs: Option<[f64; 2]>,
    pub references: Option<[f64; 2]>,
    /// det M of (12), scale-free.
    pub det: Option<f64>,
    pub phase: Phase,
    /// Normalized tensor the controller used, if it used one.
    pub tensor: Option<Tensor1D>,
    /// Triplets the estimate used.
    pub triplets: usize,
    /// The fail-safe's state: "ok", "hold" or "stopped".
    pub safety: &'static str,
    /// Why this period had no estimate or command, if it had none.
    pub miss: Option<String>,
    /// Where the controller believed the robot was (laws that localize), metres.
    pub belief: Option<Pose2>,
}

impl Sample {
    /// The record of one period of a run (`omniservo::run::Run`): what it commanded, from
    /// which tensor, in which state, at `t` seconds of control, with the `pose` the recorder
    /// knows (the simulator's truth, a bag's odometry). One mapping for every shell.
    pub fn of(period: &Period, t: f64, pose: Pose2) -> Self {
        let step = period.step.as_ref();
        let out = step.and_then(|s| s.output);
        let state = step.map(|s| &s.state);
        let phase = match (period.phase, out, state) {
            (RunPhase::Premotion, _, _) => Phase::Premotion,
            (_, Some(o), _) => Phase::Control(o.mode),
            (_, None, Some(SafetyState::Holding { .. })) => Phase::Hold,
            _ => Phase::Stopped,
        };
        // A lost track in the pre-motion is no miss of the law's: the drive goes on.
        let miss = match period.reason() {
            Some((_, "images")) if period.stop.is_none() => None,
            r => r.map(|(why, _)| why),
        };
        Sample {
            t,
            pose,
            command: period.command.unwrap_or(Velocity::ZERO),
            outputs: out.and_then(|o| o.outputs()),
            references: out.and_then(|o| o.references()),
            det: out.and_then(|o| o.det()),
            phase,
            tensor: step.and_then(|s| s.tensor),
            triplets: step.map_or(0, |s| s.triplets),
            safety: period.safety(),
            miss,
            belief: out.and_then(|o| o.belief()),
        }
    }
}
