//! The `homography` peer's plane gates, gains and tolerances (docs/peers.md gives each
//! choice; the steering's defaults are the robust law's, so that the laws drive alike).

use crate::control::ParamError;

/// The plane's selection and the steering on the pose each homography gives.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct HomographyParams {
    /// A point lies on the plane when its bearing is within this of the homography's
    /// (MSAC's gate), radians.
    pub gate_rad: f64,
    /// Fewest points on the dominant plane for the law to start: fewer is no plane.
    pub min_plane_points: usize,
    /// Cruise speed, m/s.
    pub v_max: f64,
    /// Largest turn rate, rad/s.
    pub omega_max: f64,
    /// Turn-rate gain on the target position's bearing, 1/s.
    pub k_alpha: f64,
    /// Turn-rate gain on the heading error in the final rotation, 1/s.
    pub k_phi: f64,
    /// Below this distance the speed falls in proportion, metres.
    pub slow_radius_m: f64,
    /// Turn in place when the target position lies further off the heading than this, °.
    pub align_deg: f64,
    /// ... and drive again once it lies within this, °.
    pub drive_deg: f64,
    /// The position counts as reached within this distance, metres.
    pub position_tolerance_m: f64,
    /// Within ten position tolerances for this long, the position counts as reached
    /// (each frame's pose jitters with the noise, and nothing filters it), seconds.
    pub settle_s: f64,
    /// The heading counts as reached within this, °.
    pub heading_tolerance_deg: f64,
    /// The longest the law may take, seconds.
    pub max_seconds: f64,
}

impl Default for HomographyParams {
    fn default() -> Self {
        Self {
            gate_rad: 0.005,
            min_plane_points: 5,
            v_max: 0.3,
            omega_max: 0.6,
            k_alpha: 1.0,
            k_phi: 2.0,
            slow_radius_m: 1.0,
            align_deg: 45.0,
            drive_deg: 5.0,
            position_tolerance_m: 0.003,
            settle_s: 15.0,
            heading_tolerance_deg: 0.05,
            max_seconds: 600.0,
        }
    }
}

impl HomographyParams {
    /// Rejects a value out of range, naming it.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        ParamError::check(
            "gate_rad",
            self.gate_rad,
            |g| g > 0.0 && g < 1.0,
            "must be in (0, 1) rad",
        )?;
        let points = self.min_plane_points as f64;
        ParamError::check("min_plane_points", points, |n| n >= 4.0, "must be >= 4")?;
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
        ParamError::check("settle_s", self.settle_s, pos, "must be > 0 s")?;
        let heading = self.heading_tolerance_deg;
        ParamError::check("heading_tolerance_deg", heading, pos, "must be > 0°")?;
        ParamError::check(
            "max_seconds",
            self.max_seconds,
            |s| s > 0.0 && s <= 86_400.0,
            "must be in (0, 86400] s",
        )
    }
}
