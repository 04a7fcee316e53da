pub use crate::param::{compact, ParamError};

/// When the second step ends (docs/method.md, "Stop rule").
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "rule", rename_all = "snake_case", deny_unknown_fields)
)]
pub enum StopRule {
    /// Stop a fixed time after τ (20 s reproduces Table 1; the paper quotes 5/k_ω ≈ 16.7 s).
    Duration { seconds: f64 },
    /// Stop once |T122| (normalized) falls below a threshold in step 2, or at the duration.
    T122Below { threshold: f64, seconds: f64 },
}

impl StopRule {
    /// The longest step 2 can last under this rule, seconds.
    pub fn max_seconds(&self) -> f64 {
        match *self {
            Self::Duration { seconds } | Self::T122Below { seconds, .. } => seconds,
        }
    }
}

impl Default for StopRule {
    fn default() -> Self {
        Self::Duration { seconds: 20.0 }
    }
}

/// Symmetric command limits; the paper has none (`None`), a real robot needs them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Saturation {
    /// |v| limit, m/s.
    pub v_max: Option<f64>,
    /// |ω| limit, rad/s.
    pub omega_max: Option<f64>,
    /// |dv/dt| limit, m/s².
    pub accel_max: Option<f64>,
    /// |dω/dt| limit, rad/s².
    pub alpha_max: Option<f64>,
}

impl Saturation {
    /// Every set limit positive; the error names it (`v_max`, …).
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        for (name, limit, reason) in [
            ("v_max", self.v_max, "must be > 0 m/s"),
            ("omega_max", self.omega_max, "must be > 0 rad/s"),
            ("accel_max", self.accel_max, "must be > 0 m/s^2"),
            ("alpha_max", self.alpha_max, "must be > 0 rad/s^2"),
        ] {
            if let Some(v) = limit {
                ParamError::check(name, v, pos, reason)?;
            }
        }
        Ok(())
    }

    /// Each limit of `self`, or `fallback`'s where `self` sets none.
    pub fn or(self, fallback: Saturation) -> Saturation {
        Saturation {
            v_max: self.v_max.or(fallback.v_max),
            omega_max: self.omega_max.or(fallback.omega_max),
            accel_max: self.accel_max.or(fallback.accel_max),
            alpha_max: self.alpha_max.or(fallback.alpha_max),
        }
    }
}

/// Every parameter of the two-step law; `Default` is the paper's §5.1.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct LawParams {
    /// τ, duration of step 1 (position), seconds (17).
    pub tau: f64,
    /// T_h, switching threshold on the scale-free |det M| (20).
    pub threshold: f64,
    /// Pole-placement gains k1, k2 of (14).
    pub k1: f64,
    pub k2: f64,
    /// Switching gains k1ˢᵐ, k2ˢᵐ of (13).
    pub k1_sm: f64,
    pub k2_sm: f64,
    /// k_ω of (18).
    pub k_omega: f64,
    /// M of (16), m/s.
    pub m_gain: f64,
    /// N of (16), rad/s.
    pub n_gain: f64,
    /// T_N in the decoupling matrix (9): an assumed target distance in metres, a gain
    /// (docs/method.md, "Scale of T_N").
    pub target_distance: f64,
    /// φ1, the initial heading the controller assumes, radians (0 in Table 1's second block).
    /// Set by whoever knows the start (the simulator's `phi1` mode), not by a config file.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub phi1: f64,
    pub stop: StopRule,
    /// Width ε of a boundary layer around the sliding surfaces: sign(s) in (15) and (16)
    /// becomes sat(s/ε), so the commands stop chattering. `None` (the default, the paper):
    /// sign itself, and Table 1 as printed.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub boundary_layer: Option<f64>,
}

impl Default for LawParams {
    fn default() -> Self {
        Self {
            tau: 100.0,
            threshold: 0.04,
            k1: 1.0,
            k2: 2.0,
            k1_sm: 0.02,
            k2_sm: 0.02,
            k_omega: 0.3,
            m_gain: 0.1,
            n_gain: 0.05,
            target_distance: 10.0,
            phi1: 0.0,
            stop: StopRule::default(),
            boundary_layer: None,
        }
    }
}

impl LawParams {
    /// Rejects values the law cannot run with; the error names the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        let nonneg = |x: f64| x >= 0.0;
        let day = |x: f64| x > 0.0 && x <= 86_400.0;
        let within_day = |x: f64| (0.0..=86_400.0).contains(&x);
        ParamError::check("tau", self.tau, day, "must be in (0, 86400] s")?;
        ParamError::check("threshold", self.threshold, pos, "must be > 0")?;
        ParamError::check("k1", self.k1, nonneg, "must be >= 0")?;
        ParamError::check("k2", self.k2, nonneg, "must be >= 0")?;
        ParamError::check("k1_sm", self.k1_sm, pos, "must be > 0")?;
        ParamError::check("k2_sm", self.k2_sm, pos, "must be > 0")?;
        ParamError::check("k_omega", self.k_omega, pos, "must be > 0")?;
        ParamError::check("m_gain", self.m_gain, pos, "must be > 0")?;
        ParamError::check("n_gain", self.n_gain, pos, "must be > 0")?;
        ParamError::check(
            "target_distance",
            self.target_distance,
            pos,
            "must be > 0 m",
        )?;
        ParamError::check("phi1", self.phi1, |_| true, "must be finite")?;
        match self.stop {
            StopRule::Duration { seconds } => ParamError::check(
                "stop.seconds",
                seconds,
                within_day,
                "must be in [0, 86400] s",
            )?,
            StopRule::T122Below { threshold, seconds } => {
                ParamError::check("stop.threshold", threshold, pos, "must be > 0")?;
                ParamError::check(
                    "stop.seconds",
                    seconds,
                    within_day,
                    "must be in [0, 86400] s",
                )?;
            }
        }
        if let Some(e) = self.boundary_layer {
            ParamError::check("boundary_layer", e, pos, "must be > 0")?;
        }
        Ok(())
    }
}
