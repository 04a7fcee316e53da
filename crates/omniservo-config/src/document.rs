//! A robot's configuration from a TOML document: its `[robot]` table, the simulator's
//! `[sim]` beside it allowed and not read, so that one file serves `simulate` and `ros`.

use crate::{check_moved, RobotConfig, RobotConfigError};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Document {
    #[serde(default)]
    robot: RobotConfig,
    /// The simulator's table: not the robot's business.
    #[serde(default, rename = "sim")]
    _sim: toml::Table,
}

impl RobotConfig {
    /// The `[robot]` table of a TOML text, validated (a calibration file it names is not
    /// read: [`RobotConfig::load`] reads it).
    pub fn from_toml(text: &str) -> Result<Self, RobotConfigError> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| RobotConfigError::toml(text, &e))?;
        check_moved(&table)?;
        let doc: Document = toml::from_str(text).map_err(|e| RobotConfigError::toml(text, &e))?;
        doc.robot.validate_values()?;
        Ok(doc.robot)
    }

    /// The configuration file at `path`, with the calibration file it names (relative to its
    /// folder) read, validated.
    pub fn load(path: &Path) -> Result<Self, RobotConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| RobotConfigError::Read {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let mut robot = Self::from_toml(&text)?;
        robot.camera.resolve(path.parent())?;
        robot.validate()?;
        Ok(robot)
    }
}
