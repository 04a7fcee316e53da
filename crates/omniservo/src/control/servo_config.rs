//! What the robot side of the loop is set up with, and its own checks: a configuration
//! that passes them runs (a robot's node validates it before it starts, not the simulator).

use super::{FailSafeParams, LawConfig, ParamError, Premotion, Saturation};
use crate::tensor::{Estimator, RobustParams};
use thiserror::Error;

/// Everything the robot side of the loop is set up with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoConfig {
    pub law: LawConfig,
    pub estimator: Estimator,
    /// MSAC's parameters, when `estimator` is [`Estimator::Msac`].
    pub msac: RobustParams,
    pub failsafe: FailSafeParams,
    /// The robot's command limits (none for the paper's tables).
    pub limits: Saturation,
    pub premotion: Premotion,
}

/// A servo configuration that cannot run: the part and the value, in the words of the
/// `[robot]` table that sets it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ServoConfigError {
    #[error("paper.{0}")]
    Paper(ParamError),
    #[error("robust.{0}")]
    Robust(ParamError),
    #[error("pbvs.{0}")]
    Pbvs(ParamError),
    #[error("epipolar.{0}")]
    Epipolar(ParamError),
    #[error("homography.{0}")]
    Homography(ParamError),
    #[error("limits.{0}")]
    Limits(ParamError),
    #[error("failsafe.{0}")]
    FailSafe(ParamError),
    #[error("premotion.{0}")]
    Premotion(ParamError),
    #[error("msac: {0}")]
    Msac(&'static str),
    /// The camera's clock of a run: its period or frame timeout.
    #[error("{0}")]
    Clock(ParamError),
}

impl ServoConfig {
    /// Checks every part; the error names the first bad value.
    pub fn validate(&self) -> Result<(), ServoConfigError> {
        match &self.law {
            LawConfig::Paper(p) | LawConfig::PaperEstimatedPhi1(p) => {
                p.validate().map_err(ServoConfigError::Paper)?
            }
            LawConfig::Robust(r) => {
                r.validate().map_err(ServoConfigError::Robust)?;
                if let Some(posture) = &r.posture {
                    posture.validate().map_err(ServoConfigError::Pbvs)?;
                }
            }
            LawConfig::Epipolar(e) => e.validate().map_err(ServoConfigError::Epipolar)?,
            LawConfig::Homography(h) => h.validate().map_err(ServoConfigError::Homography)?,
        }
        self.limits.validate().map_err(ServoConfigError::Limits)?;
        self.failsafe
            .validate()
            .map_err(ServoConfigError::FailSafe)?;
        self.premotion
            .validate()
            .map_err(ServoConfigError::Premotion)?;
        if self.estimator == Estimator::Msac {
            self.msac.validate().map_err(ServoConfigError::Msac)?;
        }
        Ok(())
    }
}

impl FailSafeParams {
    /// The hold finite and non-negative; the arrival checks positive, or `inf` to believe
    /// every arrival.
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check(
            "hold_s",
            self.hold_s,
            |h| (0.0..=86_400.0).contains(&h),
            "must be in [0, 86400] s",
        )?;
        for (name, value, reason) in [
            (
                "arrival_view_deg",
                self.arrival_view_deg,
                "must be > 0 degrees (inf: believe every arrival)",
            ),
            (
                "arrival_belief_m",
                self.arrival_belief_m,
                "must be > 0 m (inf: believe every arrival)",
            ),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(ParamError {
                    name,
                    value,
                    reason,
                });
            }
        }
        Ok(())
    }
}

impl Premotion {
    /// A finite distance of at least 0 m at a positive speed.
    pub fn validate(&self) -> Result<(), ParamError> {
        ParamError::check("distance", self.distance, |d| d >= 0.0, "must be >= 0 m")?;
        ParamError::check("speed", self.speed, |v| v > 0.0, "must be > 0 m/s")
    }
}
