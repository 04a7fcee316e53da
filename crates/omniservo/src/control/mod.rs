//! Controllers: from the normalized tensor to a unicycle command (§3).

mod failsafe;
mod law;
mod limiter;
mod params;
mod reference;

pub use failsafe::{FailSafe, FailSafeParams, Miss, SafetyState};
pub use law::TwoStepLaw;
pub use limiter::CommandLimiter;
pub use params::{LawParams, ParamError, Saturation, StopRule};
pub use reference::CosineReference;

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
    /// The stop rule fired: zero command from now on.
    Done,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Self::Decoupling => "decoupling",
            Self::Bounded => "bounded",
            Self::Orientation => "orientation",
            Self::Done => "done",
        }
    }
}

/// One control update: the command and what it was computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    pub command: Velocity,
    pub mode: Mode,
    /// (ξ1, ξ2), eq. (8).
    pub outputs: [f64; 2],
    /// (ξ1ᵈ, ξ2ᵈ), eq. (17).
    pub references: [f64; 2],
    /// The scale-free determinant sin φ1·ξ2 − cos φ1·ξ1 tested against T_h in (20).
    pub det: f64,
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
}

/// A visual controller fed by the normalized 1D trifocal tensor. It never sees a pose, so the
/// same object drives a simulated or a real robot.
pub trait Controller {
    /// Fixes the references from the tensor at the start of control, T^ini.
    fn begin(&mut self, initial: &Tensor1D) -> Result<(), ControlError>;

    /// The command at time `t` (seconds since `begin`) for the current normalized tensor.
    fn update(&mut self, t: f64, tensor: &Tensor1D) -> Result<ControlOutput, ControlError>;
}
