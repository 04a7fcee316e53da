//! Calibration files as other tools write them, read into the camera model they describe:
//! OpenCV `cv::omnidir` (YAML or XML, `cv::FileStorage`), Kalibr camchains, Basalt's JSON,
//! OCamCalib's `calib_results.txt`, and omniservo's own TOML.
//!
//! A Kalibr camchain (here the example of Kalibr's documentation, `cam0` of its stereo pair),
//! and the ray of one of its pixels:
//!
//! ```
//! # let path = std::env::temp_dir().join(format!("camchain-{}.yaml", std::process::id()));
//! # std::fs::write(&path, "cam0:\n  camera_model: omni\n  distortion_model: radtan\n  \
//! #   distortion_coeffs: [-0.3524, 0.1621, 0.00037, 0.00099]\n  \
//! #   intrinsics: [0.6711, 770.78, 770.56, 362.16, 247.89]\n  resolution: [752, 480]\n")?;
//! use omniservo::CameraModel;
//! let camera = omniservo_calib::load(&path)?;
//! assert_eq!(camera.size(), (752, 480));
//! let ray = camera.unproject(&nalgebra::Point2::new(400.0, 300.0));
//! # assert!(ray.is_some());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The format is found from the content, not the name; the camera is whatever model the file
//! describes (the unified model with radial-tangential distortion, ξ = 0 being a pinhole;
//! Basalt's double sphere, EUCM, UCM and KB4; OCamCalib's polynomial model). A file that
//! describes a model this crate does not read is refused naming it; so is an empty file. Each
//! format's reader also takes the text itself ([`opencv`], [`kalibr`], [`basalt`],
//! [`ocamcalib`], [`from_toml`]), and [`from_str`] finds the format of a text.
//!
//! What a file does not say stays ours, with a documented default: the mounting (identity
//! image axes: u along the robot's right, v along its forward axis, optical axis up) and the
//! band of elevations (none: every pixel the model maps).

pub mod basalt;
mod camera_config;
pub mod kalibr;
pub mod ocamcalib;
pub mod opencv;

pub use camera_config::CameraConfig;
pub use omniservo::Camera;
use omniservo::UnifiedCamera;
use serde::Deserialize;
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

/// What the unified-model readers (OpenCV, our TOML) give before their camera is checked.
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
            Self::Toml => "omniservo TOML ([robot.camera])",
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

/// What is wrong with a calibration's text: the key (or `file`, `yaml`, `xml`, …) and why.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{key}: {what}")]
pub struct ParseError {
    pub key: String,
    pub what: String,
}

impl ParseError {
    pub fn new(key: impl Into<String>, what: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            what: what.into(),
        }
    }
}

/// The camera of the calibration file at `path`, whatever its format and model (a file of
/// several cameras: the first).
pub fn load(path: &Path) -> Result<Camera, CalibrationError> {
    load_named(path, None).map(|c| c.camera)
}

/// Reads the calibration in `path`, whatever its model; `camera_name` picks one camera of a
/// multi-camera file (Kalibr: `cam0` unless given; Basalt: camera 0).
pub fn load_named(path: &Path, camera_name: Option<&str>) -> Result<Calibration, CalibrationError> {
    let fail = |p: ParseError| CalibrationError {
        file: path.to_path_buf(),
        key: p.key,
        what: p.what,
    };
    let bytes = std::fs::read(path).map_err(|e| fail(ParseError::new("file", e.to_string())))?;
    let text =
        String::from_utf8(bytes).map_err(|_| fail(ParseError::new("file", "not UTF-8 text")))?;
    if let Some(named) = named_calibration(&text, path).map_err(fail)? {
        return named;
    }
    from_str(&text, camera_name).map_err(fail)
}

/// The calibration a text holds, its format found from its content (a TOML that names
/// another file, `[robot.camera] calibration`, is read from the current folder: [`load_named`] reads
/// it from the TOML's own).
pub fn from_str(text: &str, camera_name: Option<&str>) -> Result<Calibration, ParseError> {
    if text.trim().is_empty() {
        return Err(ParseError::new(
            "file",
            "empty: a calibration file holds a camera",
        ));
    }
    if text.trim_start().starts_with('{') {
        return basalt::from_json(text, camera_name);
    }
    if is_ocamcalib(text) {
        return ocamcalib::from_text(text);
    }
    if is_kalibr(text) {
        return kalibr::from_yaml(text, camera_name);
    }
    if let Some(named) = named_calibration(text, Path::new("")).transpose() {
        return named?.map_err(|e| ParseError::new(e.key, e.what));
    }
    let c = parse(text)?;
    Ok(c.into())
}

impl From<UnifiedCalibration> for Calibration {
    fn from(c: UnifiedCalibration) -> Self {
        Self {
            format: c.format,
            camera: Camera::Unified(c.camera),
            name: c.name,
        }
    }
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
fn parse(text: &str) -> Result<UnifiedCalibration, ParseError> {
    let head = text.trim_start();
    let calibration = if head.starts_with("<?xml") || head.starts_with("<opencv_storage") {
        opencv::unified_from_xml(text)?
    } else if head.starts_with("%YAML") || text.contains("camera_matrix") || has_key(text, "K") {
        opencv::unified_from_yaml(text)?
    } else {
        unified_from_toml(text)?
    };
    check(&calibration.camera)?;
    Ok(calibration)
}

/// [`check`] of a unified camera read by another format's reader.
pub(crate) fn checked(c: UnifiedCamera) -> Result<UnifiedCamera, ParseError> {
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

/// What omniservo's TOML says of its camera: `[robot.camera]` (the rest of a configuration
/// is the robot's law and the simulator's world, not read here).
#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct CameraToml {
    robot: RobotCamera,
    sim: toml::Table,
}

#[derive(Debug, Default, Deserialize)]
#[serde(default)]
struct RobotCamera {
    camera: CameraConfig,
}

/// The camera keys of `[sim]` before the `[robot]` table, and where they are now.
const MOVED: [(&str, &str); 4] = [
    ("camera", "robot.camera.preset"),
    ("camera_model", "robot.camera.model"),
    ("calibration", "robot.camera.calibration"),
    ("mount", "robot.camera.mount"),
];

/// The camera table of a TOML text; an error names the line it found wrong, or the old key
/// and its new place.
fn camera_toml(text: &str) -> Result<CameraConfig, ParseError> {
    let toml: CameraToml = toml::from_str(text).map_err(|e| {
        let place = e.span().map(|span| {
            let start = span.start.min(text.len());
            let line_no = text[..start].matches('\n').count() + 1;
            let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
            format!(" (line {line_no}: `{line}`)")
        });
        let what = format!("{}{}", e.message().trim(), place.unwrap_or_default());
        ParseError::new("toml", what)
    })?;
    if let Some((old, new)) = MOVED.iter().find(|(old, _)| toml.sim.contains_key(*old)) {
        return Err(ParseError::new(
            format!("sim.{old}"),
            format!("moved to {new} (docs/configuration.md, \"Moved keys\")"),
        ));
    }
    Ok(toml.robot.camera)
}

/// A configuration whose camera is another file (`[robot.camera] calibration`, relative to
/// the configuration's folder), read with its `mount` over it; `None` for any other text.
/// The named file may not name a third.
#[allow(clippy::type_complexity)]
fn named_calibration(
    text: &str,
    path: &Path,
) -> Result<Option<Result<Calibration, CalibrationError>>, ParseError> {
    let Ok(mut camera) = camera_toml(text) else {
        return Ok(None);
    };
    let (Some(file), None) = (&camera.calibration, &camera.model) else {
        return Ok(None);
    };
    let named = match path.parent() {
        Some(base) if file.is_relative() => base.join(file),
        _ => file.clone(),
    };
    let inner = std::fs::read_to_string(&named).unwrap_or_default();
    if camera_toml(&inner).is_ok_and(|c| c.calibration.is_some()) {
        return Err(ParseError::new(
            "robot.camera.calibration",
            format!("'{}' names another calibration in turn", named.display()),
        ));
    }
    if let Err(e) = camera.resolve(path.parent()) {
        return Ok(Some(Err(e)));
    }
    Ok(Some(Ok(Calibration {
        format: Format::Toml,
        camera: camera.camera(),
        name: None,
    })))
}

/// Our own TOML: a configuration's `[robot.camera]`: its `model`, else its `preset` (the
/// default preset when it names neither: the camera that configuration runs).
pub fn from_toml(text: &str) -> Result<Calibration, ParseError> {
    let c = unified_from_toml(text)?;
    check(&c.camera)?;
    Ok(c.into())
}

fn unified_from_toml(text: &str) -> Result<UnifiedCalibration, ParseError> {
    let given = camera_toml(text)?;
    if given.model.is_some() && given.calibration.is_some() {
        return Err(ParseError::new(
            "robot.camera.calibration and robot.camera.model",
            "name two cameras: keep one",
        ));
    }
    let camera = given.model.unwrap_or_else(|| given.preset.camera());
    camera
        .validate()
        .map_err(|why| ParseError::new("robot.camera.model", why))?;
    Ok(UnifiedCalibration {
        format: Format::Toml,
        camera,
        name: None,
    })
}

/// Every parameter finite and in its range: an imported model never silently misbehaves.
fn check(c: &UnifiedCamera) -> Result<(), ParseError> {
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
        return Err(ParseError::new(*key, format!("{v} is not a finite number")));
    }
    if c.xi < 0.0 {
        return Err(ParseError::new("xi", format!("{} is negative", c.xi)));
    }
    if !(c.gamma_u > 0.0 && c.gamma_v > 0.0) {
        return Err(ParseError::new(
            "focal length",
            format!("fx = {}, fy = {}: both must be > 0", c.gamma_u, c.gamma_v),
        ));
    }
    if c.width == 0 || c.height == 0 {
        return Err(ParseError::new(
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
pub(crate) fn dimension(key: &str, v: f64) -> Result<u32, ParseError> {
    if v.fract() == 0.0 && v >= 1.0 && v <= f64::from(u32::MAX) {
        Ok(v as u32)
    } else {
        Err(ParseError::new(key, format!("{v} is not a pixel count")))
    }
}
