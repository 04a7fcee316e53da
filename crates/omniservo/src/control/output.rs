//! What one control update gives: the command, the mode, and each law's own quantities.

use super::Mode;
use crate::geometry::Velocity;

/// One control update: the command and what it was computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    pub command: Velocity,
    pub mode: Mode,
    pub diagnostics: Diagnostics,
}

/// What a law computed its command from: each law's own quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Diagnostics {
    /// The paper's law (§3): (ξ1, ξ2) of eq. (8), their references (ξ1ᵈ, ξ2ᵈ) of eq. (17),
    /// and the scale-free determinant sin φ1·ξ2 − cos φ1·ξ1 tested against T_h in (20).
    Paper {
        outputs: [f64; 2],
        references: [f64; 2],
        det: f64,
    },
    /// Ours: where it believes the robot is (metres, target frame; none while it starts or
    /// starts afresh); the frame's (ξ1, ξ2) when it had a tensor (for plots: the law does not
    /// use them); the projection centre's offset (u, v, pixels) it reads bearings with, zero
    /// until it believes one (`None` with the fit off; robust-law.md, item 4).
    Robust {
        belief: Option<crate::geometry::Pose2>,
        outputs: Option<[f64; 2]>,
        centre_offset_px: Option<[f64; 2]>,
    },
    /// The `epipolar` peer: the frame's epipoles (current, target; radians, the law's
    /// frame) in its alignment step, and the features' fit on the axis (heading, radians;
    /// distance to go, units of the initial distance) in its translation step.
    Epipolar {
        epipoles: Option<[f64; 2]>,
        axis: Option<[f64; 2]>,
    },
    /// The `homography` peer: the pose this frame's homography gives (metres, target
    /// frame; none while it starts), and how many of the plane's points it explains.
    Homography {
        belief: Option<crate::geometry::Pose2>,
        plane_points: usize,
    },
}

impl ControlOutput {
    /// (ξ1, ξ2), eq. (8), when the law had them.
    pub fn outputs(&self) -> Option<[f64; 2]> {
        match self.diagnostics {
            Diagnostics::Paper { outputs, .. } => Some(outputs),
            Diagnostics::Robust { outputs, .. } => outputs,
            Diagnostics::Epipolar { .. } | Diagnostics::Homography { .. } => None,
        }
    }

    /// The paper's law's references (ξ1ᵈ, ξ2ᵈ), eq. (17).
    pub fn references(&self) -> Option<[f64; 2]> {
        match self.diagnostics {
            Diagnostics::Paper { references, .. } => Some(references),
            Diagnostics::Robust { .. }
            | Diagnostics::Epipolar { .. }
            | Diagnostics::Homography { .. } => None,
        }
    }

    /// The paper's law's determinant of (20).
    pub fn det(&self) -> Option<f64> {
        match self.diagnostics {
            Diagnostics::Paper { det, .. } => Some(det),
            Diagnostics::Robust { .. }
            | Diagnostics::Epipolar { .. }
            | Diagnostics::Homography { .. } => None,
        }
    }

    /// Where a law that localizes believes the robot is, metres, target frame.
    pub fn belief(&self) -> Option<crate::geometry::Pose2> {
        match self.diagnostics {
            Diagnostics::Paper { .. } | Diagnostics::Epipolar { .. } => None,
            Diagnostics::Robust { belief, .. } | Diagnostics::Homography { belief, .. } => belief,
        }
    }

    /// The projection centre's offset the robust law reads bearings with, pixels.
    pub fn centre_offset_px(&self) -> Option<[f64; 2]> {
        match self.diagnostics {
            Diagnostics::Paper { .. }
            | Diagnostics::Epipolar { .. }
            | Diagnostics::Homography { .. } => None,
            Diagnostics::Robust {
                centre_offset_px, ..
            } => centre_offset_px,
        }
    }
}
