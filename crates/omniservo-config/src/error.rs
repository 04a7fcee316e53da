//! Why a robot configuration cannot be used: each error names the key, as the TOML spells it.

use omniservo::control::{ParamError, ServoConfigError};
use omniservo_calib::CalibrationError;
use thiserror::Error;

/// A `[robot]` table that cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RobotConfigError {
    #[error("cannot read config file '{path}': {reason}")]
    Read { path: String, reason: String },
    /// Not TOML, or a key of the wrong type or unknown, with the line.
    #[error("{0}")]
    Toml(String),
    /// A key of a configuration from before the `[robot]` table.
    #[error("{old}: moved to {new} (docs/configuration.md, \"Moved keys\")")]
    Moved { old: String, new: &'static str },
    #[error("robot.{0}")]
    Servo(#[from] ServoConfigError),
    #[error("robot.frontend.{0}")]
    Frontend(ParamError),
    #[error("robot.{name} = {value}: {reason}")]
    Value {
        name: &'static str,
        value: String,
        reason: &'static str,
    },
    #[error("{0}")]
    Calibration(String),
}

impl From<CalibrationError> for RobotConfigError {
    fn from(e: CalibrationError) -> Self {
        Self::Calibration(e.to_string())
    }
}

impl RobotConfigError {
    /// A TOML error as one line: the message, the line number and the offending line.
    pub fn toml(text: &str, e: &toml::de::Error) -> Self {
        let place = e.span().map(|span| {
            let start = span.start.min(text.len());
            let line_no = text[..start].matches('\n').count() + 1;
            let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
            format!(" (line {line_no}: `{line}`)")
        });
        Self::Toml(format!(
            "{}{}",
            e.message().trim(),
            place.unwrap_or_default()
        ))
    }
}
