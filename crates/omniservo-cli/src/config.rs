//! Configuration files and the camera flags over them: the simulator's whole configuration
//! (`simulate`, `sweep`, `track`, `ros-sim`) and a robot's `[robot]` table alone (`ros`,
//! `replay`), one file serving both.

use crate::args::CameraArg;
use crate::error::CliError;
use omniservo_config::CameraConfig;
#[cfg(feature = "ros2")]
use omniservo_config::{RobotConfig, RobotConfigError};
use omniservo_sim::Config;
use std::path::Path;

/// A simulator configuration file, validated, with the calibration file it names read;
/// errors name the file.
pub fn load_config(path: &Path) -> Result<Config, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::bad(format!("cannot read config file '{}': {e}", path.display())))?;
    let mut config = Config::from_toml(&text)
        .map_err(|e| CliError::bad(format!("config file '{}': {e}", path.display())))?;
    config
        .robot
        .camera
        .resolve(path.parent())
        .map_err(|e| CliError::bad(e.to_string()))?;
    Ok(config)
}

/// A robot's configuration: the file's `[robot]` table (or the defaults) with the camera
/// preset or calibration file over it, and limits always on (`omniservo_config::ROBOT_LIMITS`
/// where none is set).
#[cfg(feature = "ros2")]
pub fn robot_config(
    file: Option<&Path>,
    camera: Option<CameraArg>,
    calibration: Option<&Path>,
) -> Result<RobotConfig, CliError> {
    let named = |e: RobotConfigError| match file {
        Some(path) if !matches!(e, RobotConfigError::Read { .. }) => {
            CliError::bad(format!("config file '{}': {e}", path.display()))
        }
        _ => CliError::bad(e.to_string()),
    };
    let robot = match file {
        Some(path) => RobotConfig::load(path).map_err(named)?,
        None => RobotConfig::default(),
    };
    let mut robot = robot.on_robot();
    apply_camera(&mut robot.camera, camera, calibration)?;
    robot.validate().map_err(named)?;
    Ok(robot)
}

/// `--camera PRESET` or `--calibration FILE` over a configuration: that camera replaces the
/// configuration's.
pub fn apply_camera(
    camera: &mut CameraConfig,
    preset: Option<CameraArg>,
    calibration: Option<&Path>,
) -> Result<(), CliError> {
    if let Some(p) = preset {
        *camera = CameraConfig::preset(p.preset());
    }
    if let Some(file) = calibration {
        *camera = CameraConfig::from_calibration(file).map_err(|e| CliError::bad(e.to_string()))?;
    }
    Ok(())
}
