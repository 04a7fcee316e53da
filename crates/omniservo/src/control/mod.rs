//! Controllers: from the normalized tensor to a unicycle command (§3).

mod arrival;
mod epipolar;
mod failsafe;
mod homography;
mod law;
mod limiter;
mod output;
mod params;
mod posture;
mod reapproach;
mod reference;
mod robust_law;
mod servo;
mod servo_config;
mod straight_start;

pub use crate::localize::{LocalizeError, Localizer, LocalizerParams};
pub use crate::observation::{NoTensor, Observation};
pub use arrival::{false_arrival, view_mismatch, view_spread, FalseArrival};
pub use epipolar::{AxisFit, EpipolarLaw, EpipolarParams, EpipoleTracker, Epipoles};
pub use failsafe::{FailSafe, FailSafeParams, Miss, SafetyState, StopReason, ARRIVAL_VIEW_DEG};
pub use homography::{HomographyLaw, HomographyParams};
pub use law::TwoStepLaw;
pub use limiter::CommandLimiter;
pub use output::{ControlOutput, Diagnostics};
pub use params::{compact, LawParams, ParamError, Saturation, StopRule};
pub use posture::PostureParams;
pub use reference::CosineReference;
pub use robust_law::{RobustLaw, RobustLawParams};
pub use servo::{LawConfig, Measurement, Premotion, Servo, ServoStep};
pub use servo_config::{ServoConfig, ServoConfigError};

use crate::geometry::Velocity;
use crate::tensor::Tensor1D;
use thiserror::Error;

/// Which part of the two-step law produced a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Mode {
    /// Step 1, decoupling-based sliding mode law (15).
    Decoupling,
    /// Step 1 after |det M| < T_h, bounded sliding mode law (16).
    Bounded,
    /// Step 2, orientation correction (18) with v_b of (16).
    Orientation,
    /// Robust law: turning in place toward the target position.
    Align,
    /// Robust law: driving to the target position while steering at it.
    Drive,
    /// Robust law: on the target position, turning in place to the target heading.
    Rotate,
    /// Robust law: after the final rotation, straight along the target heading onto the
    /// target position (back after an overshoot, on if short), the heading kept.
    Straight,
    /// The `pbvs` peer: position and heading at once by the posture law on the belief.
    Posture,
    /// The `epipolar` peer's first step: the epipoles onto the target's axis.
    Alignment,
    /// The `epipolar` peer's second step: along the axis by the feature points.
    Translation,
    /// The stop rule fired: zero command from now on.
    Done,
}

impl Mode {
    /// Every mode, in the order above.
    pub const ALL: [Mode; 11] = [
        Self::Decoupling,
        Self::Bounded,
        Self::Orientation,
        Self::Align,
        Self::Drive,
        Self::Rotate,
        Self::Straight,
        Self::Posture,
        Self::Alignment,
        Self::Translation,
        Self::Done,
    ];

    /// The mode a [`Mode::name`] names (status messages and logs carry names).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Decoupling => "decoupling",
            Self::Bounded => "bounded",
            Self::Orientation => "orientation",
            Self::Align => "align",
            Self::Drive => "drive",
            Self::Rotate => "rotate",
            Self::Straight => "straight",
            Self::Posture => "posture",
            Self::Alignment => "alignment",
            Self::Translation => "translation",
            Self::Done => "done",
        }
    }
}

/// Why a controller could not produce a command.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    #[error("the controller was updated before `begin` gave it the initial tensor")]
    NotStarted,
    #[error("tensor has non-finite elements")]
    NonFiniteTensor,
    #[error("T112 = {value:.3e} is too close to 0 to divide by in (18)")]
    NearZeroT112 { value: f64 },
    /// The frame had no tensor and the law needs one, and why.
    #[error("{0}")]
    Estimate(NoTensor),
    #[error("cannot localize: {0}")]
    Localize(LocalizeError),
    /// The `epipolar` peer found no epipoles in the frame: neither the tensor's
    /// decomposition nor the resection located the current view.
    #[error("no epipoles: neither the tensor's decomposition nor the resection locates the current view")]
    NoEpipoles,
    /// The `epipolar` peer's translation step found no fit of the features on the axis.
    #[error(
        "no fit on the target's axis: fewer than 3 features triangulate, or the fit explains none"
    )]
    NoAxisFit,
    /// The `homography` peer found no dominant plane at its start: too few of the points
    /// lie on one plane of the floor plan (a wall), or the plane locates no target.
    #[error("no dominant plane: {found} points lie on one plane (need {need})")]
    NoPlane { found: usize, need: usize },
    /// The `homography` peer's frame kept too few of the plane's points, or their
    /// homography explains too few to give a pose.
    #[error("no homography: {found} of the plane's points explained (need 4)")]
    NoHomography { found: usize },
    /// Refused by the fail-safe: no motor should ever be sent a NaN or an infinity.
    #[error("the law's command (v = {v}, omega = {omega}) is not finite")]
    NonFiniteCommand { v: f64, omega: f64 },
}

impl ControlError {
    /// A stable name of the cause, for grouping (sweeps, logs).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::NotStarted => "not_started",
            Self::NonFiniteTensor => "non_finite_tensor",
            Self::NearZeroT112 { .. } => "near_zero_t112",
            Self::Estimate(e) => e.kind(),
            Self::Localize(_) => "localize",
            Self::NoEpipoles => "no_epipoles",
            Self::NoAxisFit => "no_axis_fit",
            Self::NoPlane { .. } => "no_plane",
            Self::NoHomography { .. } => "no_homography",
            Self::NonFiniteCommand { .. } => "non_finite_command",
        }
    }
}

/// A visual controller fed by the normalized 1D trifocal tensor and the bearings behind it.
/// It never sees a pose, so the same object drives a simulated or a real robot.
pub trait Controller {
    /// Starts control on the first frame after the pre-motion (T^ini for the paper's law).
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError>;

    /// The command at time `t` (seconds since `begin`) for this frame.
    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError>;

    /// The longest the law may take to finish, seconds since `begin`.
    fn horizon_s(&self) -> f64;

    /// Whether the next frame's tensor will be used: estimating it is most of a frame's
    /// cost, and a law that localizes needs it only to start.
    fn wants_tensor(&self) -> bool {
        true
    }

    /// The command the robot was actually sent for the last update's (through its limits):
    /// a law that dead-reckons uses it instead of its own wish.
    fn applied(&mut self, _command: Velocity) {}
}

/// The tensor of a frame, or the estimator's reason as a control error.
fn tensor_of(frame: &Observation<'_>) -> Result<Tensor1D, ControlError> {
    frame.tensor.map_err(|e| ControlError::Estimate(e.clone()))
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        (**self).begin(initial)
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        (**self).update(t, frame)
    }

    fn horizon_s(&self) -> f64 {
        (**self).horizon_s()
    }

    fn wants_tensor(&self) -> bool {
        (**self).wants_tensor()
    }

    fn applied(&mut self, command: Velocity) {
        (**self).applied(command)
    }
}
