//! Calibration files as other tools write them, read into the camera model they describe:
//! OpenCV `cv::omnidir` (YAML or XML, `cv::FileStorage`), Kalibr camchains, Basalt's JSON,
//! OCamCalib's `calib_results.txt`, and our own TOML.
//! The format is found from the content, not the name; the camera is whatever model the file
//! describes (the unified model with radial-tangential distortion, ξ = 0 being a pinhole;
//! Basalt's double sphere, EUCM, UCM and KB4; OCamCalib's polynomial model), and every
//! command runs it. A file that describes a model this build does not know is refused
//! naming it.
//!
//! What a file does not say stays ours, with a documented default: the mounting (identity
//! image axes: u along the robot's right, v along its forward axis, optical axis up) and the
//! band of elevations (none: every pixel the model maps).

mod basalt;
mod kalibr;
mod ocamcalib;
mod opencv;

pub use omniservo::Camera;
use omniservo::UnifiedCamera;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A calibration file's camera (of any model this build reads), and what the file was.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub format: Format,
    pub camera: Camera,
    /// The camera's name in a file of several (Kalibr's `cam0`, …).
    pub name: Option<String>,
}

/// What the unified-model readers (OpenCV, our TOML) give.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct UnifiedCalibration {
    pub format: Format,
    pub camera: UnifiedCamera,
    pub name: Option<String>,
}

/// The formats read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    OpenCvYaml,
    OpenCvXml,
    Kalibr,
    Basalt,
    OcamCalib,
    Toml,
}

impl Format {
    pub fn describe(self) -> &'static str {
        match self {
            Self::OpenCvYaml => "OpenCV cv::omnidir, YAML (cv::FileStorage)",
            Self::OpenCvXml => "OpenCV cv::omnidir, XML (cv::FileStorage)",
            Self::Kalibr => "Kalibr camchain YAML",
            Self::Basalt => "Basalt calibration JSON",
            Self::OcamCalib => "OCamCalib calib_results.txt",
            Self::Toml => "omniservo TOML ([sim.camera_model] or [sim] camera)",
        }
    }
}

/// What is wrong with a calibration file: the file, the key, and why.
#[derive(Debug, Error, PartialEq)]
#[error("calibration '{file}': {key}: {what}")]
pub struct CalibrationError {
    pub file: PathBuf,
    pub key: String,
    pub what: String,
}

/// A problem found while reading a file's text, before the file's name is attached.
#[derive(Debug, PartialEq)]
pub(crate) struct Problem {
    pub key: String,
    pub what: String,
}

impl Problem {
    pub fn new(key: impl Into<String>, what: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            what: what.into(),
        }
    }
}

/// Reads the calibration in `path`, whatever its model; `camera_name` picks one camera of a
/// multi-camera file (Kalibr: `cam0` unless given; Basalt: camera 0).
pub fn load(path: &Path, camera_name: Option<&str>) -> Result<Calibration, CalibrationError> {
    let fail = |p: Problem| CalibrationError {
        file: path.to_path_buf(),
        key: p.key,
        what: p.what,
    };
    let bytes = std::fs::read(path).map_err(|e| fail(Problem::new("file", e.to_string())))?;
    let text =
        String::from_utf8(bytes).map_err(|_| fail(Problem::new("file", "not UTF-8 text")))?;
    if text.trim_start().starts_with('{') {
        return basalt::from_json(&text, camera_name).map_err(fail);
    }
    if is_ocamcalib(&text) {
        return ocamcalib::from_text(&text).map_err(fail);
    }
    if is_kalibr(&text) {
        return kalibr::from_yaml(&text, camera_name).map_err(fail);
    }
    if let Some(named) = named_calibration(&text, path).map_err(fail)? {
        return named;
    }
    let c = parse(&text).map_err(fail)?;
    Ok(Calibration {
        format: c.format,
        camera: Camera::Unified(c.camera),
        name: c.name,
    })
}

/// Whether a text is a Kalibr camchain (and not an OpenCV file).
fn is_kalibr(text: &str) -> bool {
    let head = text.trim_start();
    let opencv = head.starts_with("<?xml")
        || head.starts_with("<opencv_storage")
        || head.starts_with("%YAML")
        || text.contains("camera_matrix")
        || has_key(text, "K");
    !opencv && text.contains("camera_model") && text.contains("intrinsics")
}

/// [`load`] of an OpenCV or TOML file's text (the unified model).
fn parse(text: &str) -> Result<UnifiedCalibration, Problem> {
    let head = text.trim_start();
    let calibration = if head.starts_with("<?xml") || head.starts_with("<opencv_storage") {
        opencv::from_xml(text)?
    } else if head.starts_with("%YAML") || text.contains("camera_matrix") || has_key(text, "K") {
        opencv::from_yaml(text)?
    } else {
        from_toml(text)?
    };
    check(&calibration.camera)?;
    Ok(calibration)
}

/// [`check`] of a unified camera read by another format's reader.
pub(crate) fn checked(c: UnifiedCamera) -> Result<UnifiedCamera, Problem> {
    check(&c)?;
    Ok(c)
}

/// Whether a text is OCamCalib's `calib_results.txt` (its comment lines say so).
fn is_ocamcalib(text: &str) -> bool {
    text.contains("polynomial coefficients") || text.contains("#polynomial")
}

/// Whether a YAML text has `key:` at the start of a line.
fn has_key(text: &str, key: &str) -> bool {
    text.lines().any(|l| {
        l.strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with(':'))
    })
}

/// A configuration whose camera is another file (`[sim] calibration`, relative to the
/// configuration's folder), read with the configuration's `[sim] mount` over it; `None` for
/// any other text. The named file may not name a third.
#[allow(clippy::type_complexity)]
fn named_calibration(
    text: &str,
    path: &Path,
) -> Result<Option<Result<Calibration, CalibrationError>>, Problem> {
    let Ok(config) = omniservo_sim::Config::from_toml(text) else {
        return Ok(None);
    };
    let (Some(file), None) = (&config.sim.calibration, &config.sim.camera_model) else {
        return Ok(None);
    };
    let named = match path.parent() {
        Some(base) if file.is_relative() => base.join(file),
        _ => file.clone(),
    };
    let inner = std::fs::read_to_string(&named).unwrap_or_default();
    if omniservo_sim::Config::from_toml(&inner).is_ok_and(|c| c.sim.calibration.is_some()) {
        return Err(Problem::new(
            "sim.calibration",
            format!("'{}' names another calibration in turn", named.display()),
        ));
    }
    let mut any = match load(&named, None) {
        Ok(a) => a,
        Err(e) => return Ok(Some(Err(e))),
    };
    if let Some(mount) = config.sim.mount {
        any.camera = any.camera.with_axes(mount);
    }
    Ok(Some(Ok(any)))
}

/// Our own TOML: a configuration's `[sim.camera_model]`, else its `[sim] camera` preset.
fn from_toml(text: &str) -> Result<UnifiedCalibration, Problem> {
    let config =
        omniservo_sim::Config::from_toml(text).map_err(|e| Problem::new("toml", e.to_string()))?;
    Ok(UnifiedCalibration {
        format: Format::Toml,
        camera: config
            .sim
            .camera_model
            .unwrap_or(config.sim.camera.camera()),
        name: None,
    })
}

/// Every parameter finite and in its range: an imported model never silently misbehaves.
fn check(c: &UnifiedCamera) -> Result<(), Problem> {
    let d = &c.distortion;
    let values = [
        ("xi", c.xi),
        ("fx", c.gamma_u),
        ("fy", c.gamma_v),
        ("cx", c.u0),
        ("cy", c.v0),
        ("k1", d.k1),
        ("k2", d.k2),
        ("p1", d.p1),
        ("p2", d.p2),
    ];
    if let Some((key, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
        return Err(Problem::new(*key, format!("{v} is not a finite number")));
    }
    if c.xi < 0.0 {
        return Err(Problem::new("xi", format!("{} is negative", c.xi)));
    }
    if !(c.gamma_u > 0.0 && c.gamma_v > 0.0) {
        return Err(Problem::new(
            "focal length",
            format!("fx = {}, fy = {}: both must be > 0", c.gamma_u, c.gamma_v),
        ));
    }
    if c.width == 0 || c.height == 0 {
        return Err(Problem::new(
            "image size",
            format!("{} × {} pixels", c.width, c.height),
        ));
    }
    Ok(())
}

/// The unified model with identity mounting and no elevation band, from a calibration's
/// numbers (OpenCV's names: fx, fy, cx, cy; D = k1 k2 p1 p2).
pub(crate) fn unified(
    xi: f64,
    [fx, fy, cx, cy]: [f64; 4],
    [k1, k2, p1, p2]: [f64; 4],
    (width, height): (u32, u32),
) -> UnifiedCamera {
    UnifiedCamera {
        xi,
        gamma_u: fx,
        gamma_v: fy,
        u0: cx,
        v0: cy,
        width,
        height,
        min_elevation: -std::f64::consts::FRAC_PI_2,
        max_elevation: std::f64::consts::FRAC_PI_2,
        axes: omniservo::camera::ImageAxes::default(),
        distortion: omniservo::camera::Distortion { k1, k2, p1, p2 },
    }
}

/// An image dimension from a number read as f64.
pub(crate) fn dimension(key: &str, v: f64) -> Result<u32, Problem> {
    if v.fract() == 0.0 && v >= 1.0 && v <= f64::from(u32::MAX) {
        Ok(v as u32)
    } else {
        Err(Problem::new(key, format!("{v} is not a pixel count")))
    }
}
