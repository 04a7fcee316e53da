//! The `[robot]` table: everything the robot side of the loop is set up with, and how it
//! becomes the method crate's [`ServoConfig`] and [`RunConfig`].

use crate::{CameraConfig, PremotionConfig, RobotConfigError};
use omniservo::control::{
    EpipolarParams, FailSafeParams, HomographyParams, LawConfig, PostureParams, RobustLawParams,
    Saturation, ServoConfig, ServoConfigError,
};
use omniservo::run::RunConfig;
use omniservo::{Camera, Estimator, LawParams, RobustParams};
use omniservo_record::LawKind;
use omniservo_vision::frontend::FrontendParams;
use serde::{Deserialize, Serialize};

/// Where the paper's law gets φ1, the initial heading (§5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phi1Source {
    /// Told: the simulator's `sim.phi1` mode, or a robot's `--phi1-deg`.
    #[default]
    Given,
    /// From the first tensor after the pre-motion, as the paper does on its robot.
    Estimated,
}

/// A robot's limits when its configuration sets none: a robot is never driven unlimited
/// (the simulator's paper tables are, as the paper's were).
pub const ROBOT_LIMITS: Saturation = Saturation {
    v_max: Some(0.5),
    omega_max: Some(1.0),
    accel_max: Some(0.5),
    alpha_max: Some(1.0),
};

/// What a robot runs; `Default` is the paper's law as §5.1 sets it, unlimited.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// The control law; its parameters are `paper`, `robust`, `pbvs` (with `robust`'s
    /// localizer, start and limits), `epipolar` or `homography`.
    pub law: LawKind,
    pub estimator: Estimator,
    /// The paper law's φ1.
    pub phi1: Phi1Source,
    /// The paper's law (§5.1's values).
    pub paper: LawParams,
    /// Our law (docs/robust-law.md).
    pub robust: RobustLawParams,
    /// The `pbvs` peer's posture law (docs/peers.md).
    pub pbvs: PostureParams,
    /// The `epipolar` peer's gains, limits and switches (docs/peers.md).
    pub epipolar: EpipolarParams,
    /// The `homography` peer's plane gates, gains and tolerances (docs/peers.md).
    pub homography: HomographyParams,
    /// The robust estimator's parameters (`estimator = "msac"`).
    pub msac: RobustParams,
    /// Command limits; none set: none in the simulator, [`ROBOT_LIMITS`] on a robot.
    pub limits: Saturation,
    pub premotion: PremotionConfig,
    /// How long the robot bridges missing estimates before it stops, and which arrivals it
    /// believes.
    pub failsafe: FailSafeParams,
    pub camera: CameraConfig,
    pub frontend: FrontendParams,
}

impl RobotConfig {
    /// The law, the paper's told `phi1` (radians) unless it estimates it.
    pub fn law_config(&self, phi1: f64) -> LawConfig {
        match (self.law, self.phi1) {
            (LawKind::Paper, Phi1Source::Estimated) => LawConfig::PaperEstimatedPhi1(self.paper),
            (LawKind::Paper, Phi1Source::Given) => {
                LawConfig::Paper(LawParams { phi1, ..self.paper })
            }
            (LawKind::Robust, _) => LawConfig::Robust(self.robust),
            (LawKind::Pbvs, _) => LawConfig::Robust(RobustLawParams {
                posture: Some(self.pbvs),
                ..self.robust
            }),
            (LawKind::Epipolar, _) => LawConfig::Epipolar(self.epipolar),
            (LawKind::Homography, _) => LawConfig::Homography(self.homography),
        }
    }

    /// The servo for frames that are images (`images`, every robot's) or exact points.
    pub fn servo(&self, phi1: f64, images: bool) -> ServoConfig {
        ServoConfig {
            law: self.law_config(phi1),
            estimator: self.estimator,
            msac: self.msac,
            failsafe: self.failsafe,
            limits: self.limits,
            premotion: self.premotion.resolve(images),
        }
    }

    /// The run of a camera with period `period_s` whose frames stop counting after
    /// `frame_timeout_s`.
    pub fn run(&self, phi1: f64, images: bool, period_s: f64, frame_timeout_s: f64) -> RunConfig {
        RunConfig {
            servo: self.servo(phi1, images),
            period_s,
            frame_timeout_s,
        }
    }

    /// This configuration on a robot: its limits, with [`ROBOT_LIMITS`] where none is set.
    pub fn on_robot(mut self) -> Self {
        self.limits = self.limits.or(ROBOT_LIMITS);
        self
    }

    /// The camera (see [`CameraConfig::camera`]).
    pub fn camera(&self) -> Camera {
        self.camera.camera()
    }

    /// Checks every value a user may set, both laws' included; the error names the first
    /// bad one as the TOML spells it (`robot.paper.tau`, `robot.frontend.lk.levels`, …).
    pub fn validate(&self) -> Result<(), RobotConfigError> {
        self.validate_values()?;
        if let (Some(file), None, None) = (
            &self.camera.calibration,
            &self.camera.model,
            &self.camera.calibrated,
        ) {
            return Err(value(
                "camera.calibration",
                file.display(),
                "is not read yet: load it (CameraConfig::resolve) before running",
            ));
        }
        Ok(())
    }

    /// [`RobotConfig::validate`] but for an unread `camera.calibration`: what a file may say
    /// before the calibration it names is read.
    pub fn validate_values(&self) -> Result<(), RobotConfigError> {
        self.paper.validate().map_err(ServoConfigError::Paper)?;
        self.robust.validate().map_err(ServoConfigError::Robust)?;
        self.pbvs.validate().map_err(ServoConfigError::Pbvs)?;
        self.epipolar
            .validate()
            .map_err(ServoConfigError::Epipolar)?;
        self.homography
            .validate()
            .map_err(ServoConfigError::Homography)?;
        // Both drives the premotion can resolve to, and the rest of the servo.
        for images in [false, true] {
            let mut servo = self.servo(self.paper.phi1, images);
            servo.estimator = Estimator::Msac;
            servo.validate()?;
        }
        self.frontend
            .validate()
            .map_err(RobotConfigError::Frontend)?;
        self.validate_camera()
    }

    fn validate_camera(&self) -> Result<(), RobotConfigError> {
        let c = &self.camera;
        if let (Some(_), Some(file)) = (&c.model, &c.calibration) {
            return Err(value(
                "camera.calibration",
                file.display(),
                "and robot.camera.model both give the camera: keep one",
            ));
        }
        if let Some(m) = &c.mount {
            if c.calibration.is_none() {
                return Err(value(
                    "camera.mount",
                    format!("{m:?}"),
                    "sets the mount of a camera read from robot.camera.calibration; a model has its own axes",
                ));
            }
            if !m.rotation.is_finite() {
                return Err(value(
                    "camera.mount.rotation",
                    m.rotation,
                    "must be finite (radians)",
                ));
            }
        }
        if let Err(reason) = self.camera().validate() {
            return Err(value("camera.model", "", reason));
        }
        Ok(())
    }
}

fn value(name: &'static str, v: impl ToString, reason: &'static str) -> RobotConfigError {
    RobotConfigError::Value {
        name,
        value: v.to_string(),
        reason,
    }
}
