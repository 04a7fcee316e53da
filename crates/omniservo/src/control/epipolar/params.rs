//! The `epipolar` peer's gains, limits and switches (docs/peers.md gives each choice).

use crate::control::ParamError;

/// Gains, limits and the switches between the alignment and translation steps.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct EpipolarParams {
    /// How far the current epipole is steered off the baseline per radian of the target
    /// epipole's error (the robot heads for the target's axis, not the target).
    pub k_axis: f64,
    /// The current epipole's convergence rate onto its desired value, 1/s.
    pub k_heading: f64,
    /// The most the current epipole is steered off the baseline, °.
    pub max_offset_deg: f64,
    /// Translation step: speed per unit of the distance to go (units of the initial
    /// distance), m/s.
    pub k_translation: f64,
    /// Translation step: turn rate per radian of the heading's error, 1/s.
    pub k_rotation: f64,
    /// Speed cap, m/s (the robust law's).
    pub v_max: f64,
    /// Turn-rate cap, rad/s (the robust law's).
    pub omega_max: f64,
    /// Aligned when the target epipole is within this of the target's axis, °.
    pub axis_tolerance_deg: f64,
    /// ... and the current epipole within this of the baseline, °.
    pub heading_tolerance_deg: f64,
    /// The end-of-task switch: translate once the baseline is shorter than this fraction
    /// of the initial distance (the epipoles' directions are undefined at zero baseline).
    pub short_baseline: f64,
    /// Done when the distance to go is below this fraction of the initial distance
    /// (3 mm from 10 m).
    pub arrival_to_go: f64,
    /// ... and the heading's error below this, °.
    pub arrival_heading_deg: f64,
    /// The longest the law may take, seconds.
    pub max_seconds: f64,
}

impl Default for EpipolarParams {
    fn default() -> Self {
        Self {
            k_axis: 3.0,
            k_heading: 2.0,
            max_offset_deg: 80.0,
            k_translation: 1.0,
            k_rotation: 1.0,
            v_max: 0.3,
            omega_max: 0.6,
            axis_tolerance_deg: 0.05,
            heading_tolerance_deg: 1.0,
            short_baseline: 0.1,
            arrival_to_go: 3e-4,
            arrival_heading_deg: 0.05,
            max_seconds: 600.0,
        }
    }
}

impl EpipolarParams {
    /// Rejects a value out of range, naming it.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        ParamError::check("k_axis", self.k_axis, |k| k > 1.0, "must be > 1")?;
        ParamError::check("k_heading", self.k_heading, pos, "must be > 0 1/s")?;
        let offset = self.max_offset_deg;
        ParamError::check(
            "max_offset_deg",
            offset,
            |d| d > 0.0 && d < 90.0,
            "must be in (0, 90)°",
        )?;
        ParamError::check("k_translation", self.k_translation, pos, "must be > 0 m/s")?;
        ParamError::check("k_rotation", self.k_rotation, pos, "must be > 0 1/s")?;
        ParamError::check("v_max", self.v_max, pos, "must be > 0 m/s")?;
        ParamError::check("omega_max", self.omega_max, pos, "must be > 0 rad/s")?;
        let axis = self.axis_tolerance_deg;
        ParamError::check("axis_tolerance_deg", axis, pos, "must be > 0°")?;
        let heading = self.heading_tolerance_deg;
        ParamError::check("heading_tolerance_deg", heading, pos, "must be > 0°")?;
        let short = self.short_baseline;
        ParamError::check(
            "short_baseline",
            short,
            |b| (0.0..1.0).contains(&b),
            "must be in [0, 1)",
        )?;
        let to_go = self.arrival_to_go;
        ParamError::check("arrival_to_go", to_go, pos, "must be > 0")?;
        let arrival = self.arrival_heading_deg;
        ParamError::check("arrival_heading_deg", arrival, pos, "must be > 0°")?;
        ParamError::check(
            "max_seconds",
            self.max_seconds,
            |s| s > 0.0 && s <= 86_400.0,
            "must be in (0, 86400] s",
        )
    }
}
