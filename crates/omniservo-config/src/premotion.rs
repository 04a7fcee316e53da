//! `[robot.premotion]`: the drive before control as configured (docs/method.md,
//! "Pre-motion").

use omniservo::control::Premotion;
use serde::{Deserialize, Serialize};

/// An unset distance is the one the frames need: 0.1 m with exact points, 1 m with images
/// (a robot's frames are images) — unset, not "whatever equals the default", so that an
/// explicit 0.1 m stays 0.1 m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PremotionConfig {
    /// Metres straight ahead; `None`: the frames' default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// m/s.
    pub speed: f64,
    /// Whether the front end follows the drive's frames; the law reads none of them.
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

    /// The drive for frames that are images (`images`) or exact projected points.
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
