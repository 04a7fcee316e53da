//! The robust law's parameters, as `[robot.robust]` sets them.

use crate::control::{LocalizerParams, ParamError, PostureParams};

/// Every parameter of the robust law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct RobustLawParams {
    /// Cruise speed, m/s.
    pub v_max: f64,
    /// Largest turn rate, rad/s.
    pub omega_max: f64,
    /// Turn-rate gain on the bearing of the target position, 1/s.
    pub k_alpha: f64,
    /// Turn-rate gain on the heading error in the final rotation, 1/s.
    pub k_phi: f64,
    /// Below this distance the speed falls in proportion, metres. Keep `v_max /
    /// slow_radius_m` under `k_alpha`: inside it the target's bearing changes at
    /// (v/ρ − k_alpha)·α, so a faster approach would pass the target by.
    pub slow_radius_m: f64,
    /// Turn in place when the target position lies further off the heading than this, °.
    pub align_deg: f64,
    /// ... and drive again once it lies within this, °.
    pub drive_deg: f64,
    /// The position counts as reached within this distance, metres.
    pub position_tolerance_m: f64,
    /// The heading counts as reached within this, °.
    pub heading_tolerance_deg: f64,
    /// After the final rotation, approach again if the believed distance exceeds this, metres.
    pub reapproach_m: f64,
    /// Give up after this long, seconds.
    pub max_seconds: f64,
    /// The distance driven straight before control (the simulator sets it from its
    /// pre-motion; on a robot, whatever it drove): the metric scale.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub premotion_m: f64,
    /// An arrival where the view spreads farther than this from the target image (degrees,
    /// [`super::view_spread`]) is doubted: the law starts afresh from there (the servo sets
    /// it from its fail-safe's `arrival_view_deg`).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub arrival_view_deg: f64,
    pub localizer: LocalizerParams,
    /// Steer by the posture law on the same belief instead of align, drive, rotate: the
    /// `pbvs` peer (docs/peers.md). The configuration sets it from `law = "pbvs"`.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub posture: Option<PostureParams>,
}

impl Default for RobustLawParams {
    fn default() -> Self {
        Self {
            v_max: 0.3,
            omega_max: 0.6,
            k_alpha: 1.0,
            k_phi: 2.0,
            slow_radius_m: 1.0,
            align_deg: 45.0,
            drive_deg: 5.0,
            position_tolerance_m: 0.003,
            heading_tolerance_deg: 0.05,
            reapproach_m: 0.008,
            max_seconds: 600.0,
            premotion_m: 0.1,
            arrival_view_deg: crate::control::ARRIVAL_VIEW_DEG,
            localizer: LocalizerParams::default(),
            posture: None,
        }
    }
}

impl RobustLawParams {
    /// The longest [`Self::max_seconds`] accepted: a day.
    pub const MAX_SECONDS: f64 = 86_400.0;

    /// Rejects values the law cannot run with (a speed, gain or tolerance that is not
    /// positive, hysteresis the wrong way round, …); the error names the parameter. The
    /// posture law's are checked apart ([`PostureParams::validate`]): they are `[robot.pbvs]`.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        ParamError::check("v_max", self.v_max, pos, "must be > 0 m/s")?;
        ParamError::check("omega_max", self.omega_max, pos, "must be > 0 rad/s")?;
        ParamError::check("k_alpha", self.k_alpha, pos, "must be > 0 1/s")?;
        ParamError::check("k_phi", self.k_phi, pos, "must be > 0 1/s")?;
        ParamError::check("slow_radius_m", self.slow_radius_m, pos, "must be > 0 m")?;
        let align = |x: f64| x > 0.0 && x <= 180.0;
        ParamError::check("align_deg", self.align_deg, align, "must be in (0, 180]°")?;
        let drive = |x: f64| x > 0.0 && x <= self.align_deg;
        ParamError::check(
            "drive_deg",
            self.drive_deg,
            drive,
            "must be in (0, align_deg]°",
        )?;
        let tolerance = self.position_tolerance_m;
        ParamError::check("position_tolerance_m", tolerance, pos, "must be > 0 m")?;
        let heading = self.heading_tolerance_deg;
        ParamError::check("heading_tolerance_deg", heading, pos, "must be > 0°")?;
        let nonneg = |x: f64| x >= 0.0;
        ParamError::check("reapproach_m", self.reapproach_m, nonneg, "must be >= 0 m")?;
        let seconds = |x: f64| x > 0.0 && x <= Self::MAX_SECONDS;
        let reason = "must be in (0, 86400] s";
        ParamError::check("max_seconds", self.max_seconds, seconds, reason)?;
        self.localizer.validate()
    }
}
