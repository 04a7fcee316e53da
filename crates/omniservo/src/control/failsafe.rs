use super::arrival::{false_arrival, view_mismatch, FalseArrival};
use super::{ControlError, ControlOutput, Controller, Mode, NoTensor, Observation};
use crate::geometry::Velocity;

/// Why a frame gave the controller nothing to work with.
#[derive(Debug, Clone, PartialEq)]
pub enum Miss {
    /// No image arrived for this control period.
    NoFrame,
    /// The frame had no tensor for the law: the front end gave nothing, or the estimator or
    /// the normalization refused.
    Estimate(NoTensor),
    /// The law refused the tensor.
    Control(ControlError),
}

impl std::fmt::Display for Miss {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoFrame => f.write_str("no frame"),
            Self::Estimate(e) => write!(f, "estimate failed: {e}"),
            Self::Control(e) => write!(f, "control failed: {e}"),
        }
    }
}

impl Miss {
    /// A stable name of the cause, for grouping (sweeps, logs): `no_frame`, the missing
    /// tensor's [`NoTensor::kind`] (`images`, `degenerate`, `too_few_triplets`, …), or the
    /// law's [`ControlError::kind`].
    pub fn kind(&self) -> &'static str {
        match self {
            Self::NoFrame => "no_frame",
            Self::Estimate(e) => e.kind(),
            Self::Control(e) => e.kind(),
        }
    }
}

/// Why the fail-safe stopped the robot for good.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// Misses for longer than the hold; the last one.
    Misses { miss: Miss, misses: usize },
    /// A localizing law arrived where the view is not the target image.
    FalseArrival(FalseArrival),
    /// A localizing law finished believing itself farther from the target than
    /// `arrival_belief_m` (it gave up its approaches): metres believed, and the limit.
    ShortOfTarget { believed_m: f64, limit_m: f64 },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Misses { miss, misses } => {
                write!(f, "{miss} (after {misses} consecutive misses)")
            }
            Self::FalseArrival(a) => a.fmt(f),
            Self::ShortOfTarget {
                believed_m,
                limit_m,
            } => write!(
                f,
                "the law finished short of the target: it believes itself {:.2} cm from it \
                 (limit {:.2} cm)",
                100.0 * believed_m,
                100.0 * limit_m
            ),
        }
    }
}

impl StopReason {
    /// A stable name of the cause ([`Miss::kind`], `false_arrival` or `short_of_target`).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Misses { miss, .. } => miss.kind(),
            Self::FalseArrival(_) => "false_arrival",
            Self::ShortOfTarget { .. } => "short_of_target",
        }
    }
}

/// What the fail-safe did this period.
#[derive(Debug, Clone, PartialEq)]
pub enum SafetyState {
    /// The law's command went out.
    Nominal,
    /// The last good command is held after `misses` consecutive misses, the last one's
    /// reason.
    Holding { misses: usize, reason: Miss },
    /// Stopped (v = ω = 0) for good.
    Stopped { reason: StopReason },
}

impl SafetyState {
    /// A one-word label for tables and CSV.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Nominal => "ok",
            Self::Holding { .. } => "hold",
            Self::Stopped { .. } => "stopped",
        }
    }
}

/// How long the fail-safe bridges missing estimates before it stops the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct FailSafeParams {
    /// Longest run of misses bridged by holding the last good command, seconds.
    pub hold_s: f64,
    /// A localizing law's arrival is believed only if the current view is the target image:
    /// the median bearing difference between them ([`super::view_mismatch`]) at most this,
    /// degrees (`inf`: believe every arrival). The robust law asks it also of the spread of
    /// its trusted correspondences' differences ([`super::view_spread`]).
    pub arrival_view_deg: f64,
    /// A localizing law's arrival is believed only where it believes itself within this of
    /// the target, metres (the simulator's success tolerance): past it, it gave up short.
    pub arrival_belief_m: f64,
}

impl Default for FailSafeParams {
    fn default() -> Self {
        Self {
            hold_s: 1.0,
            arrival_view_deg: ARRIVAL_VIEW_DEG,
            arrival_belief_m: 0.05,
        }
    }
}

/// The default arrival check, degrees: docs/decisions/2026-12-18-no-silent-failure.md.
pub const ARRIVAL_VIEW_DEG: f64 = 1.0;

/// Wraps a controller so that the robot fails safe: a miss holds the last good command for
/// at most `hold_s`, after which the robot stops and stays stopped, with the reason kept.
#[derive(Debug, Clone)]
pub struct FailSafe<C> {
    inner: C,
    params: FailSafeParams,
    last: Option<(f64, ControlOutput)>,
    misses: usize,
    stopped: Option<StopReason>,
}

impl<C: Controller> FailSafe<C> {
    pub fn new(inner: C, params: FailSafeParams) -> Self {
        Self {
            inner,
            params,
            last: None,
            misses: 0,
            stopped: None,
        }
    }

    pub fn inner(&self) -> &C {
        &self.inner
    }

    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }

    /// Starts the wrapped controller on its first frame and clears any stop.
    pub fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        self.last = None;
        self.misses = 0;
        self.stopped = None;
        self.inner.begin(initial)
    }

    /// The command for time `t` given this period's tensor or the reason there is none.
    /// `None` output means "no law output to report" (held or stopped).
    pub fn update(
        &mut self,
        t: f64,
        frame: Result<&Observation<'_>, Miss>,
    ) -> (Velocity, Option<ControlOutput>, SafetyState) {
        if let Some(reason) = &self.stopped {
            let state = SafetyState::Stopped {
                reason: reason.clone(),
            };
            return (Velocity::ZERO, None, state);
        }
        let triplets = frame.as_ref().ok().map(|f| f.triplets);
        let result = frame.and_then(|f| {
            self.inner.update(t, f).map_err(|e| match e {
                ControlError::Estimate(reason) => Miss::Estimate(reason),
                e => Miss::Control(e),
            })
        });
        match result {
            Ok(out) if !out.command.is_finite() => {
                let (v, omega) = (out.command.v, out.command.omega);
                self.miss(
                    t,
                    Miss::Control(ControlError::NonFiniteCommand { v, omega }),
                )
            }
            // Only a law that believes where it is can be wrong about it; the paper's ends
            // by its stop rule (§3), as the paper's tables do.
            Ok(out) if out.mode == Mode::Done && out.belief().is_some() => {
                let believed_m = out.belief().map_or(0.0, |b| b.distance_to_origin());
                let limit_m = self.params.arrival_belief_m;
                let limit = self.params.arrival_view_deg;
                let n = triplets.map_or(0, <[_]>::len);
                let reason = if believed_m > limit_m {
                    Some(StopReason::ShortOfTarget {
                        believed_m,
                        limit_m,
                    })
                } else {
                    false_arrival(triplets.and_then(view_mismatch), n, limit)
                        .map(StopReason::FalseArrival)
                };
                match reason {
                    Some(reason) => {
                        self.stopped = Some(reason.clone());
                        (Velocity::ZERO, None, SafetyState::Stopped { reason })
                    }
                    None => (out.command, Some(out), SafetyState::Nominal),
                }
            }
            Ok(out) => {
                self.last = Some((t, out));
                self.misses = 0;
                (out.command, Some(out), SafetyState::Nominal)
            }
            Err(miss) => self.miss(t, miss),
        }
    }

    fn miss(&mut self, t: f64, miss: Miss) -> (Velocity, Option<ControlOutput>, SafetyState) {
        self.misses += 1;
        match self.last {
            Some((t_good, out)) if t - t_good <= self.params.hold_s => {
                let state = SafetyState::Holding {
                    misses: self.misses,
                    reason: miss,
                };
                (out.command, None, state)
            }
            _ => {
                let reason = StopReason::Misses {
                    miss,
                    misses: self.misses,
                };
                self.stopped = Some(reason.clone());
                (Velocity::ZERO, None, SafetyState::Stopped { reason })
            }
        }
    }
}
