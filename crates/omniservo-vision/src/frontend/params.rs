//! The front end's parameters, as `[robot.frontend]` sets them, and their checks.

use crate::features::{DescriptorParams, MatchParams};
use crate::track::{CornerParams, LkParams};
use omniservo::param::ParamError;

/// Everything the front end can be tuned by.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct FrontendParams {
    pub corners: CornerParams,
    pub descriptor: DescriptorParams,
    pub matching: MatchParams,
    /// Largest |b · (t̂ × R a)| of a match kept by the two-view check (≈ radians).
    pub epipolar_threshold: f64,
    pub lk: LkParams,
    /// Farthest a match's refined position may be from the matched corner, pixels.
    pub match_radius: f64,
    /// Farthest a refined target position may be from the matched one, pixels.
    pub refine_radius: f64,
    /// Target positions are refined only once the current view is this close to the target
    /// view: the median distance, pixels, between the features' target positions and their
    /// current ones turned by the median turn.
    pub refine_gate: f64,
    /// Try refining target positions every this many frames.
    pub refine_every: usize,
    /// Look for new features every this many frames while fewer than `redetect_below` are
    /// tracked (0: never).
    pub redetect_every: usize,
    pub redetect_below: usize,
    /// With fewer first matches than this, the first match is searched again with three
    /// times `corners.max_corners` (0: never): from 16 m away, 5–7 of 300 corners match.
    pub widen_below: usize,
}

impl Default for FrontendParams {
    fn default() -> Self {
        Self {
            corners: CornerParams {
                max_corners: 300,
                min_distance: 8.0,
                ..CornerParams::default()
            },
            descriptor: DescriptorParams::default(),
            matching: MatchParams::default(),
            epipolar_threshold: 0.01,
            lk: LkParams::default(),
            match_radius: 6.0,
            refine_radius: 4.0,
            refine_gate: 3.0,
            refine_every: 5,
            redetect_every: 10,
            redetect_below: 40,
            widen_below: 20,
        }
    }
}

impl FrontendParams {
    /// Checks every value a user may set; the error names the first bad one
    /// (`corners.quality`, `lk.levels`, …).
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        let count = |name, n: usize, lo: usize, hi: usize, reason| {
            ParamError::check(
                name,
                n as f64,
                |x| (lo as f64..=hi as f64).contains(&x),
                reason,
            )
        };
        let c = &self.corners;
        count(
            "corners.max_corners",
            c.max_corners,
            5,
            100_000,
            "must be 5 to 100000",
        )?;
        ParamError::check(
            "corners.quality",
            c.quality,
            |q| q > 0.0 && q <= 1.0,
            "must be in (0, 1]",
        )?;
        ParamError::check(
            "corners.min_distance",
            c.min_distance,
            |d| d >= 0.0,
            "must be >= 0 px",
        )?;
        count(
            "corners.half_window",
            c.half_window,
            1,
            16,
            "must be 1 to 16 px",
        )?;
        let d = &self.descriptor;
        count("descriptor.grid", d.grid, 2, 64, "must be 2 to 64 samples")?;
        ParamError::check("descriptor.spacing", d.spacing, pos, "must be > 0 px")?;
        count(
            "descriptor.scales",
            d.scales.len(),
            1,
            16,
            "must list 1 to 16 scales",
        )?;
        for &s in &d.scales {
            ParamError::check(
                "descriptor.scales",
                s,
                |s| (0.1..=10.0).contains(&s),
                "each must be 0.1 to 10",
            )?;
        }
        let m = &self.matching;
        ParamError::check(
            "matching.ratio",
            m.ratio,
            |r| r > 0.0 && r <= 1.0,
            "must be in (0, 1]",
        )?;
        ParamError::check(
            "matching.max_distance",
            m.max_distance,
            |x| x > 0.0 && x <= 2.0,
            "must be in (0, 2]",
        )?;
        ParamError::check(
            "epipolar_threshold",
            self.epipolar_threshold,
            pos,
            "must be > 0 rad",
        )?;
        let lk = &self.lk;
        count(
            "lk.half_window",
            lk.half_window,
            1,
            32,
            "must be 1 to 32 px",
        )?;
        count("lk.levels", lk.levels, 1, 8, "must be 1 to 8")?;
        count("lk.iterations", lk.iterations, 1, 1000, "must be 1 to 1000")?;
        ParamError::check("lk.epsilon", lk.epsilon, pos, "must be > 0 px")?;
        count(
            "lk.affine_levels",
            lk.affine_levels,
            0,
            lk.levels,
            "must not exceed lk.levels",
        )?;
        ParamError::check("lk.max_fb_error", lk.max_fb_error, pos, "must be > 0 px")?;
        ParamError::check("match_radius", self.match_radius, pos, "must be > 0 px")?;
        ParamError::check("refine_radius", self.refine_radius, pos, "must be > 0 px")?;
        ParamError::check(
            "refine_gate",
            self.refine_gate,
            |g| g >= 0.0,
            "must be >= 0 px",
        )?;
        count(
            "refine_every",
            self.refine_every,
            1,
            1_000_000,
            "must be at least 1 frame",
        )?;
        let features = "must be at most 100000 features";
        count("redetect_below", self.redetect_below, 0, 100_000, features)?;
        count("widen_below", self.widen_below, 0, 100_000, features)?;
        Ok(())
    }
}
