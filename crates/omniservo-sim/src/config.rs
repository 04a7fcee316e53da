//! The whole configuration of a run, as a TOML file sets it: the paper's law, the robust
//! law, the fail-safe, and the simulated world (`[sim]`); every value validated before a run.
//! The defaults in full are in docs/configuration.md, tested against `Config::default()`.

use crate::faults::Faults;
use crate::scene::Room;
use omniservo::control::{compact, ParamError};
use omniservo::control::{FailSafeParams, LawConfig, RobustLawParams, ServoConfig};
use omniservo::run::RunConfig;
use omniservo::{Camera, CameraPreset, Estimator, LawParams, Pose2, RobustParams, UnifiedCamera};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Where the controller's tensor comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TensorSource {
    /// Estimated from bearings measured in simulated images (the real pipeline).
    #[default]
    Images,
    /// Computed from the true poses with (3): an oracle for analysis only.
    Oracle,
}

/// What the loop measures the current view with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Measure {
    /// Scene points projected through the camera, with their correspondences known.
    #[default]
    Points,
    /// Rendered pictures: matched once, then tracked (`omniservo_vision::frontend`).
    Images,
}

impl Measure {
    pub fn name(self) -> &'static str {
        match self {
            Self::Points => "points",
            Self::Images => "images",
        }
    }
}

pub use omniservo_record::{LawKind, Phi1Mode};

/// The forward drive before control: the robot's own (`omniservo::control::Premotion`).
pub use omniservo::control::Premotion;

/// `[sim.premotion]`: the drive before control as configured. An unset distance is the one
/// the measurement needs (docs/method.md, "Pre-motion"): 0.1 m with exact points, 1 m with
/// images or noise that is not exact — unset, not "whatever equals the default", so that an
/// explicit 0.1 m stays 0.1 m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PremotionConfig {
    /// Metres straight ahead; `None`: the measurement's default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// m/s.
    pub speed: f64,
    /// Whether the front end follows the drive's frames (rendered images are rendered for
    /// it); the law reads none of them.
    pub track: bool,
}

impl Default for PremotionConfig {
    fn default() -> Self {
        Self {
            distance: None,
            speed: Premotion::default().speed,
            track: Premotion::default().track,
        }
    }
}

impl PremotionConfig {
    /// The distance with images when none is set, metres.
    pub const IMAGES_M: f64 = 1.0;

    /// The drive for frames that are rendered images (`images`) or projected points.
    pub fn resolve(&self, images: bool) -> Premotion {
        let unset = if images {
            Self::IMAGES_M
        } else {
            Premotion::default().distance
        };
        Premotion {
            distance: self.distance.unwrap_or(unset),
            speed: self.speed,
            track: self.track,
        }
    }
}

/// When a run counts as having reached the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Success {
    pub position_m: f64,
    pub heading_deg: f64,
}

impl Default for Success {
    fn default() -> Self {
        Self {
            position_m: 0.05,
            heading_deg: 1.0,
        }
    }
}

/// Everything about the simulated world and loop; `Default` is the reference room.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Control period, seconds (the paper: 0.01 s in simulation, 0.1 s on the robot).
    pub dt: f64,
    pub camera: CameraPreset,
    /// A full camera model, overriding the preset.
    pub camera_model: Option<UnifiedCamera>,
    /// A calibration file in another tool's format (OpenCV cv::omnidir YAML or XML, Kalibr,
    /// Basalt, OCamCalib), relative to the TOML file's folder. The command line reads it into
    /// `calibrated`; a library caller must do so itself (a configuration with only this is
    /// refused).
    pub calibration: Option<std::path::PathBuf>,
    /// The camera read from `calibration`, of any model, mounted: written out (a run's JSON
    /// says what camera it ran) but never read from a TOML (the file is), set by whoever
    /// reads the file.
    #[serde(skip_deserializing, skip_serializing_if = "Option::is_none")]
    pub calibrated: Option<Camera>,
    /// How the camera read from `calibration` sits on the robot, which no calibration file
    /// says: the image's rotation and mirroring (`ImageAxes`); absent, the identity (image u
    /// along the robot's right, v along its forward axis, optical axis up). Only with
    /// `calibration`: a `[sim.camera_model]` has its own `axes`.
    pub mount: Option<omniservo::camera::ImageAxes>,
    /// Camera centre above the floor, metres.
    pub camera_height: f64,
    /// Pixel noise σ per coordinate.
    pub noise_px: f64,
    /// Number of scene points.
    pub points: usize,
    pub seed: u64,
    pub estimator: Estimator,
    /// The control law; its parameters are `[law]` (paper) or `[robust]` (robust).
    pub controller: LawKind,
    pub tensor: TensorSource,
    /// Projected points or rendered images.
    pub measure: Measure,
    /// Rays per pixel side where rendered pixels straddle an edge (`measure = "images"`).
    pub render_samples: u32,
    /// Sensor noise of rendered images, gray levels (standard deviation, every pixel, every
    /// image; `measure = "images"`).
    pub image_noise: f64,
    /// Brightness of the initial and current views relative to the target image's (a global
    /// illumination change, e.g. 0.8; `measure = "images"`).
    pub illumination: f64,
    pub phi1: Phi1Mode,
    pub premotion: PremotionConfig,
    pub room: Room,
    pub success: Success,
    /// Measurement faults (all off by default).
    pub faults: Faults,
    /// Parameters of the robust estimator (`estimator = "msac"`).
    pub msac: RobustParams,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: 0.01,
            camera: CameraPreset::Hyper,
            camera_model: None,
            calibration: None,
            calibrated: None,
            mount: None,
            camera_height: 1.0,
            noise_px: 0.0,
            points: 30,
            seed: 1,
            estimator: Estimator::Calibrated,
            controller: LawKind::Paper,
            tensor: TensorSource::Images,
            measure: Measure::Points,
            render_samples: 2,
            image_noise: 0.0,
            illumination: 1.0,
            phi1: Phi1Mode::Known,
            premotion: PremotionConfig::default(),
            room: Room::default(),
            success: Success::default(),
            faults: Faults::default(),
            msac: RobustParams::default(),
        }
    }
}

impl SimParams {
    /// The camera: the one read from `calibration`, else `camera_model`, else the preset.
    pub fn camera(&self) -> Camera {
        match (&self.calibrated, self.camera_model) {
            (Some(c), _) => c.clone(),
            (None, Some(m)) => m.into(),
            (None, None) => self.camera.camera().into(),
        }
    }
}

/// A whole configuration: the law's parameters and the simulator's. Every field may be set
/// from TOML (`[law]`, `[sim]` tables); missing fields keep their defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub law: LawParams,
    /// Parameters of the robust law (`sim.controller = "robust"`).
    pub robust: RobustLawParams,
    /// How long the robot bridges missing estimates before it stops.
    pub failsafe: FailSafeParams,
    pub sim: SimParams,
}

/// A configuration that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    #[error("{0}")]
    Toml(String),
    #[error("law.{0}")]
    Law(#[from] ParamError),
    #[error("robust.{0}")]
    Robust(ParamError),
    #[error("sim.{name} = {value}: {reason}")]
    Sim {
        name: &'static str,
        value: String,
        reason: &'static str,
    },
    #[error("failsafe.{name} = {value}: {reason}")]
    FailSafe {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
}

/// The most control periods a run may take (horizon / dt): past it, a run would not end
/// in any time a user waits for.
const MAX_PERIODS: f64 = 1e8;

fn sim_err(name: &'static str, value: impl ToString, reason: &'static str) -> ConfigError {
    ConfigError::Sim {
        name,
        value: value.to_string(),
        reason,
    }
}

/// A TOML error as one line: the message, the line number and the offending line.
fn toml_error(text: &str, e: &toml::de::Error) -> ConfigError {
    let place = e.span().map(|span| {
        let start = span.start.min(text.len());
        let line_no = text[..start].matches('\n').count() + 1;
        let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
        format!(" (line {line_no}: `{line}`)")
    });
    ConfigError::Toml(format!(
        "{}{}",
        e.message().trim(),
        place.unwrap_or_default()
    ))
}

impl Config {
    /// What the robot side of the loop is set up with: the law (the paper's told `phi1`,
    /// radians), estimator, fail-safe, limits and pre-motion.
    pub fn servo(&self, phi1: f64) -> ServoConfig {
        let law = match self.sim.controller {
            LawKind::Paper if self.sim.phi1 == Phi1Mode::Estimated => {
                LawConfig::PaperEstimatedPhi1(self.law)
            }
            LawKind::Paper => LawConfig::Paper(LawParams { phi1, ..self.law }),
            LawKind::Robust => LawConfig::Robust(self.robust),
        };
        ServoConfig {
            law,
            estimator: self.sim.estimator,
            msac: self.sim.msac,
            failsafe: self.failsafe,
            limits: self.law.saturation,
            premotion: self
                .sim
                .premotion
                .resolve(self.sim.measure == Measure::Images),
        }
    }

    /// The robot's run: [`Config::servo`] with the simulated camera's period `sim.dt` (frames
    /// come in lockstep: the simulator counts a lost one itself, never by the watchdog).
    pub fn run(&self, phi1: f64) -> RunConfig {
        RunConfig {
            servo: self.servo(phi1),
            period_s: self.sim.dt,
            frame_timeout_s: RunConfig::FRAME_TIMEOUT_S,
        }
    }

    /// The φ1 the simulated robot's paper law is told for a run from `start` (`sim.phi1`,
    /// with the `phi1_error_deg` fault).
    pub fn phi1(&self, start: Pose2) -> f64 {
        let told = match self.sim.phi1 {
            // Estimated: the servo replaces it with its estimate (and the fault does not apply).
            Phi1Mode::Known | Phi1Mode::Estimated => start.phi,
            Phi1Mode::Zero => 0.0,
        };
        told + self.sim.faults.phi1_error_deg.to_radians()
    }

    /// With rendered images the correspondences are found, not simulated: the faults and
    /// noise that act on simulated correspondences do not apply.
    fn validate_images(&self) -> Result<(), ConfigError> {
        let s = &self.sim;
        let f = &s.faults;
        let rule = "must be 0 with measure = \"images\" (it acts on simulated correspondences)";
        for (name, v) in [
            ("noise_px", s.noise_px),
            ("faults.outliers", f.outliers),
            ("faults.mismatches", f.mismatches),
            ("faults.dropout", f.dropout),
        ] {
            if v != 0.0 {
                return Err(sim_err(name, v, rule));
            }
        }
        if s.tensor == TensorSource::Oracle {
            return Err(sim_err(
                "tensor",
                "oracle",
                "must be \"images\" with measure = \"images\"",
            ));
        }
        if !(1..=8).contains(&s.render_samples) {
            return Err(sim_err(
                "render_samples",
                s.render_samples,
                "must be 1 to 8",
            ));
        }
        Ok(())
    }

    /// Parses TOML text, then validates it.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Config = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        config.validate_values()?;
        Ok(config)
    }

    /// Checks every value a user may set; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.sim;
        if let (Some(file), None, None) = (&s.calibration, &s.camera_model, &s.calibrated) {
            return Err(sim_err(
                "calibration",
                file.display(),
                "is read by the command line into sim.calibrated; load it before running",
            ));
        }
        self.validate_values()
    }

    /// [`Config::validate`] but for an unread `sim.calibration`: what a file may say before
    /// the calibration it names is loaded.
    fn validate_values(&self) -> Result<(), ConfigError> {
        self.law.validate()?;
        self.robust.validate().map_err(ConfigError::Robust)?;
        let s = &self.sim;
        if let Some(m) = &s.mount {
            if s.calibration.is_none() {
                return Err(sim_err(
                    "mount",
                    format!("{m:?}"),
                    "sets the mount of a camera read from sim.calibration; a [sim.camera_model] has its own axes",
                ));
            }
            if !m.rotation.is_finite() {
                return Err(sim_err(
                    "mount.rotation",
                    m.rotation,
                    "must be finite (radians)",
                ));
            }
        }
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(s.dt) {
            return Err(sim_err("dt", s.dt, "must be > 0 s"));
        }
        if s.dt > self.law.tau {
            return Err(sim_err("dt", s.dt, "must not exceed law.tau"));
        }
        let horizon = match s.controller {
            LawKind::Paper => self.law.tau + self.law.stop.max_seconds(),
            LawKind::Robust => self.robust.max_seconds,
        };
        if horizon / s.dt > MAX_PERIODS {
            return Err(ConfigError::Sim {
                name: "dt",
                value: format!("{} (the law may run {horizon} s)", compact(s.dt)),
                reason: "gives a run of more than 10^8 control periods",
            });
        }
        if !(s.noise_px.is_finite() && s.noise_px >= 0.0) {
            return Err(sim_err("noise_px", s.noise_px, "must be >= 0 px"));
        }
        if !s.camera_height.is_finite() {
            return Err(sim_err("camera_height", s.camera_height, "must be finite"));
        }
        let min = s.estimator.min_triplets();
        if s.points < min || s.points > 100_000 {
            return Err(sim_err(
                "points",
                s.points,
                "must be at least the estimator's minimum (5 calibrated, 7 linear) and at most 100000",
            ));
        }
        if let Some(d) = s.premotion.distance {
            if !(d.is_finite() && d >= 0.0) {
                return Err(sim_err("premotion.distance", d, "must be >= 0 m"));
            }
        }
        if !pos(s.premotion.speed) {
            let v = s.premotion.speed;
            return Err(sim_err("premotion.speed", v, "must be > 0 m/s"));
        }
        if !(pos(s.success.position_m) && pos(s.success.heading_deg)) {
            return Err(sim_err("success", "", "tolerances must be > 0"));
        }
        if let Err(reason) = s.room.validate() {
            return Err(sim_err("room", "", reason));
        }
        let camera = s.camera();
        if let Err(reason) = camera.validate() {
            return Err(sim_err("camera_model", "", reason));
        }
        if s.faults.xi_error != 0.0 && camera.xi().is_none() {
            return Err(sim_err(
                "faults.xi_error",
                s.faults.xi_error,
                "the camera's model has no ξ (only unified and double sphere have)",
            ));
        }
        if let Err((name, value)) = s.faults.validate() {
            return Err(ConfigError::Sim {
                name,
                value: value.to_string(),
                reason: "is out of range (probabilities in [0, 1), latency 0..10 s, finite errors)",
            });
        }
        if let Err(reason) = s.msac.validate() {
            return Err(sim_err("msac", "", reason));
        }
        if !(s.image_noise.is_finite() && (0.0..=64.0).contains(&s.image_noise)) {
            return Err(sim_err(
                "image_noise",
                s.image_noise,
                "must be 0 to 64 gray levels",
            ));
        }
        if !(s.illumination.is_finite() && s.illumination > 0.0 && s.illumination <= 4.0) {
            return Err(sim_err("illumination", s.illumination, "must be in (0, 4]"));
        }
        if s.measure == Measure::Images {
            self.validate_images()?;
        } else if s.image_noise != 0.0 || s.illumination != 1.0 {
            let rule = "is a property of rendered images: needs measure = \"images\"";
            let (name, value) = if s.image_noise != 0.0 {
                ("image_noise", s.image_noise)
            } else {
                ("illumination", s.illumination)
            };
            return Err(sim_err(name, value, rule));
        }
        let failsafe = |name, value, reason| ConfigError::FailSafe {
            name,
            value,
            reason,
        };
        let hold = self.failsafe.hold_s;
        if !(hold.is_finite() && hold >= 0.0) {
            return Err(failsafe("hold_s", hold, "must be >= 0 s"));
        }
        // The arrival checks: positive, or inf to believe every arrival.
        for (name, value, reason) in [
            (
                "arrival_view_deg",
                self.failsafe.arrival_view_deg,
                "must be > 0 degrees (inf: believe every arrival)",
            ),
            (
                "arrival_belief_m",
                self.failsafe.arrival_belief_m,
                "must be > 0 m (inf: believe every arrival)",
            ),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(failsafe(name, value, reason));
            }
        }
        Ok(())
    }
}
