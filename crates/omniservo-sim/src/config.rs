//! The whole configuration of a simulated run, as a TOML file sets it: what the robot runs
//! (`[robot]`, the same [`RobotConfig`] a robot's node reads) and the simulated world, its
//! faults and its seed (`[sim]`); every value validated before a run. The defaults in full
//! are in docs/configuration.md, tested against `Config::default()`.

use crate::faults::Faults;
use crate::scene::{Room, SceneKind};
use omniservo::control::{compact, ServoConfig};
use omniservo::run::RunConfig;
use omniservo::{Camera, Pose2};
use omniservo_config::{check_moved, Phi1Source, RobotConfig, RobotConfigError};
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

/// The drive before control as configured (`[robot.premotion]`).
pub use omniservo_config::PremotionConfig;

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
    /// Camera centre above the floor, metres.
    pub camera_height: f64,
    /// Pixel noise σ per coordinate.
    pub noise_px: f64,
    /// The noise's correlation time, seconds: 0 draws it afresh each period (white); τ > 0
    /// lets each feature's error drift as a tracker's does (first-order Gauss–Markov, the
    /// same σ; docs/peers.md, "Tracking noise").
    pub noise_correlation_s: f64,
    /// Number of scene points.
    pub points: usize,
    pub seed: u64,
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
    /// What the simulator tells the paper's law of φ1 (known or zero; `robot.phi1 =
    /// "estimated"` has it estimate it instead).
    pub phi1: Phi1Mode,
    pub room: Room,
    /// Where a points run's features lie: `walls` (the reference room), `wall` (the far
    /// wall only: a planar scene) or `scattered` (no dominant plane).
    pub scene: SceneKind,
    pub success: Success,
    /// Measurement faults (all off by default).
    pub faults: Faults,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: 0.01,
            camera_height: 1.0,
            noise_px: 0.0,
            noise_correlation_s: 0.0,
            points: 30,
            seed: 1,
            tensor: TensorSource::Images,
            measure: Measure::Points,
            render_samples: 2,
            image_noise: 0.0,
            illumination: 1.0,
            phi1: Phi1Mode::Known,
            room: Room::default(),
            scene: SceneKind::Walls,
            success: Success::default(),
            faults: Faults::default(),
        }
    }
}

impl SimParams {
    /// The share of a feature's noise kept from one period to the next, exp(−dt/τ), for
    /// [`crate::MeasurementModel::noise_memory`] (0: white).
    pub fn noise_memory(&self) -> f64 {
        match self.noise_correlation_s > 0.0 {
            true => (-self.dt / self.noise_correlation_s).exp(),
            false => 0.0,
        }
    }
}

/// A whole configuration: what the robot runs and the simulated world. Every field may be
/// set from TOML (`[robot]`, `[sim]` tables); missing fields keep their defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub robot: RobotConfig,
    pub sim: SimParams,
}

/// A configuration that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    #[error(transparent)]
    Robot(#[from] RobotConfigError),
    #[error("sim.{name} = {value}: {reason}")]
    Sim {
        name: &'static str,
        value: String,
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

impl Config {
    /// Whether the loop's frames are rendered images (a robot's always are).
    pub fn images(&self) -> bool {
        self.sim.measure == Measure::Images
    }

    /// What the robot side of the loop is set up with, the paper's law told `phi1`
    /// (radians).
    pub fn servo(&self, phi1: f64) -> ServoConfig {
        self.robot.servo(phi1, self.images())
    }

    /// The robot's run: [`Config::servo`] with the simulated camera's period `sim.dt` (frames
    /// come in lockstep: the simulator counts a lost one itself, never by the watchdog).
    pub fn run(&self, phi1: f64) -> RunConfig {
        self.robot
            .run(phi1, self.images(), self.sim.dt, RunConfig::FRAME_TIMEOUT_S)
    }

    /// The camera the robot sees with.
    pub fn camera(&self) -> Camera {
        self.robot.camera()
    }

    /// What the paper's law knows of φ1 in this run: `sim.phi1`, or estimated.
    pub fn phi1_mode(&self) -> Phi1Mode {
        match self.robot.phi1 {
            Phi1Source::Estimated => Phi1Mode::Estimated,
            Phi1Source::Given => self.sim.phi1,
        }
    }

    /// This configuration with the paper's law told or estimating φ1 as `mode` says.
    pub fn set_phi1_mode(&mut self, mode: Phi1Mode) {
        (self.robot.phi1, self.sim.phi1) = match mode {
            Phi1Mode::Estimated => (Phi1Source::Estimated, Phi1Mode::Known),
            told => (Phi1Source::Given, told),
        };
    }

    /// The φ1 the simulated robot's paper law is told for a run from `start` (`sim.phi1`,
    /// with the `phi1_error_deg` fault).
    pub fn phi1(&self, start: Pose2) -> f64 {
        let told = match self.phi1_mode() {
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

    /// Parses TOML text, then validates it; a key of an older layout fails naming its new
    /// place.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let parse = |e: &toml::de::Error| RobotConfigError::toml(text, e);
        let table: toml::Table = toml::from_str(text).map_err(|e| parse(&e))?;
        check_moved(&table)?;
        let config: Config = toml::from_str(text).map_err(|e| parse(&e))?;
        // A file may name a calibration that is not read yet: its robot is checked but for that.
        config.robot.validate_values()?;
        config.validate_sim()?;
        Ok(config)
    }

    /// Checks every value a user may set; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.robot.validate()?;
        self.validate_sim()
    }

    /// The simulator's own values, and how they fit the robot's (the period within τ, the
    /// points at least the estimator's minimum, ξ faults only where the camera has a ξ).
    fn validate_sim(&self) -> Result<(), ConfigError> {
        let s = &self.sim;
        let law = &self.robot.paper;
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !pos(s.dt) {
            return Err(sim_err("dt", s.dt, "must be > 0 s"));
        }
        if s.dt > law.tau {
            return Err(sim_err("dt", s.dt, "must not exceed robot.paper.tau"));
        }
        let horizon = match self.robot.law {
            LawKind::Paper => law.tau + law.stop.max_seconds(),
            LawKind::Robust | LawKind::Pbvs => self.robot.robust.max_seconds,
            LawKind::Epipolar => self.robot.epipolar.max_seconds,
            LawKind::Homography => self.robot.homography.max_seconds,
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
        let tau = s.noise_correlation_s;
        if !(tau.is_finite() && (0.0..=3600.0).contains(&tau)) {
            return Err(sim_err("noise_correlation_s", tau, "must be 0 to 3600 s"));
        }
        if !s.camera_height.is_finite() {
            return Err(sim_err("camera_height", s.camera_height, "must be finite"));
        }
        if s.phi1 == Phi1Mode::Estimated {
            return Err(sim_err(
                "phi1",
                "estimated",
                "is the robot's: set robot.phi1 = \"estimated\"",
            ));
        }
        let min = self.robot.estimator.min_triplets();
        if s.points < min || s.points > 100_000 {
            return Err(sim_err(
                "points",
                s.points,
                "must be at least the estimator's minimum (5 calibrated, 7 linear) and at most 100000",
            ));
        }
        if !(pos(s.success.position_m) && pos(s.success.heading_deg)) {
            return Err(sim_err("success", "", "tolerances must be > 0"));
        }
        if let Err(reason) = s.room.validate() {
            return Err(sim_err("room", "", reason));
        }
        let camera = self.camera();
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
        if s.measure == Measure::Images && s.scene != SceneKind::Walls {
            let rule = "must be \"walls\" with measure = \"images\" (the renderer draws the room)";
            return Err(sim_err("scene", s.scene.name(), rule));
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
        Ok(())
    }
}
