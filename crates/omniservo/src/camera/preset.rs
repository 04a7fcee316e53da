use super::{Distortion, ImageAxes, UnifiedCamera};

/// The simulator's reference cameras (docs/method.md, "The reference room"): 1024×768 images,
/// principal point (512, 384), identity image axes; and the paper's robot camera (§5.3).
///
/// | preset | ξ | γ (px) | elevations | image, principal point |
/// |---|---|---|---|---|
/// | `hyper` | 0.9 | 230 | −25° … 60° | 1024×768, (512, 384) |
/// | `para` | 1.0 | 170 | −25° … 70° | 1024×768, (512, 384) |
/// | `fisheye` | 1.8 | 500 | −15° … 90° | 1024×768, (512, 384) |
/// | `robot` | 0.9 | 180 | −25° … 60° | 800×600, (404, 316) |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum CameraPreset {
    /// Hypercatadioptric, as the paper's Neovision H3S mirror.
    #[default]
    Hyper,
    /// Paracatadioptric.
    Para,
    /// Fisheye, approximated by the unified model with ξ > 1.
    Fisheye,
    /// The paper's robot camera (§5.3): the hyper mirror on an 800×600 image centred at
    /// (404, 316), γ scaled with the image (230 · 600/768 ≈ 180).
    Robot,
}

impl CameraPreset {
    pub const ALL: [CameraPreset; 4] = [Self::Hyper, Self::Para, Self::Fisheye, Self::Robot];

    pub fn name(self) -> &'static str {
        match self {
            Self::Hyper => "hyper",
            Self::Para => "para",
            Self::Fisheye => "fisheye",
            Self::Robot => "robot",
        }
    }

    /// Parses a preset name as users type it.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn camera(self) -> UnifiedCamera {
        let (xi, gamma, lo, hi) = match self {
            Self::Hyper => (0.9, 230.0, -25.0_f64, 60.0_f64),
            Self::Para => (1.0, 170.0, -25.0, 70.0),
            Self::Fisheye => (1.8, 500.0, -15.0, 90.0),
            Self::Robot => (0.9, 180.0, -25.0, 60.0),
        };
        let (u0, v0, width, height) = match self {
            Self::Robot => (404.0, 316.0, 800, 600),
            _ => (512.0, 384.0, 1024, 768),
        };
        UnifiedCamera {
            xi,
            gamma_u: gamma,
            gamma_v: gamma,
            u0,
            v0,
            width,
            height,
            min_elevation: lo.to_radians(),
            max_elevation: hi.to_radians(),
            axes: ImageAxes::default(),
            distortion: Distortion::default(),
        }
    }
}
