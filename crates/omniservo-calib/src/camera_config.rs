//! `[robot.camera]`: the camera a configuration runs, given as a preset, a full unified
//! model, or another tool's calibration file with how the camera sits on the robot.

use crate::{load_named, CalibrationError};
use omniservo::camera::ImageAxes;
use omniservo::{Camera, CameraPreset, UnifiedCamera};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The camera of a configuration; `Default` is the hyper-catadioptric preset.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraConfig {
    /// A built-in camera (docs/cameras.md).
    pub preset: CameraPreset,
    /// A full unified model, overriding the preset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<UnifiedCamera>,
    /// A calibration file in another tool's format (OpenCV cv::omnidir YAML or XML, Kalibr,
    /// Basalt, OCamCalib), relative to the TOML file's folder; [`CameraConfig::resolve`]
    /// reads it into `calibrated`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<PathBuf>,
    /// How the camera read from `calibration` sits on the robot, which no calibration file
    /// says: the image's rotation and mirroring; absent, the identity (image u along the
    /// robot's right, v along its forward axis, optical axis up). A `model` has its own axes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mount: Option<ImageAxes>,
    /// The camera read from `calibration`, mounted: written out (a run's JSON says what
    /// camera it ran) but never read from a TOML (the file is).
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub calibrated: Option<Camera>,
}

impl CameraConfig {
    /// A preset alone.
    pub fn preset(preset: CameraPreset) -> Self {
        Self {
            preset,
            ..Self::default()
        }
    }

    /// The camera: the one read from `calibration`, else `model`, else the preset.
    pub fn camera(&self) -> Camera {
        match (&self.calibrated, self.model) {
            (Some(c), _) => c.clone(),
            (None, Some(m)) => m.into(),
            (None, None) => self.preset.camera().into(),
        }
    }

    /// The calibration file `file` in place of whatever camera was given, read.
    pub fn from_calibration(file: &Path) -> Result<Self, CalibrationError> {
        let mut c = Self {
            calibration: Some(file.to_path_buf()),
            ..Self::default()
        };
        c.resolve(None)?;
        Ok(c)
    }

    /// Reads `calibration` (relative to `base`, the TOML file's folder) into `calibrated`,
    /// with `mount` over it, unless a camera is there already; the path kept is the one read.
    pub fn resolve(&mut self, base: Option<&Path>) -> Result<(), CalibrationError> {
        let (Some(file), None, None) = (&self.calibration, &self.model, &self.calibrated) else {
            return Ok(());
        };
        let path = match base {
            Some(base) if file.is_relative() => base.join(file),
            _ => file.clone(),
        };
        let read = load_named(&path, None)?;
        self.calibrated = Some(match self.mount {
            Some(mount) => read.camera.with_axes(mount),
            None => read.camera,
        });
        self.calibration = Some(path);
        Ok(())
    }
}
