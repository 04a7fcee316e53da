//! A run's result: where it ended, how, why, and what it recorded on the way; the law it ran
//! and what it was told of φ1; the paper's Table 1 cell it compares with.

use crate::failure::RunFailure;
use crate::sample::Sample;
use nalgebra::Point2;
use omniservo::geometry::wrap_angle;
use omniservo::Pose2;
use serde::{Deserialize, Serialize};

/// Which control law drives the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    /// The paper's two-step sliding-mode law, exactly as printed with docs/method.md's corrections.
    #[default]
    Paper,
    /// Ours: localize from the images, align, drive, rotate (docs/robust-law.md).
    Robust,
    /// A peer: position-based control, the posture law on our localizer's pose
    /// (docs/peers.md).
    Pbvs,
    /// A peer: epipole-based, alignment on the target's axis then translation by the
    /// feature points (docs/peers.md).
    Epipolar,
    /// A peer: homography-based, the pose each frame's homography of the dominant plane
    /// gives, turn, straight, turn (docs/peers.md).
    Homography,
}

impl LawKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Robust => "robust",
            Self::Pbvs => "pbvs",
            Self::Epipolar => "epipolar",
            Self::Homography => "homography",
        }
    }

    /// Whether the law steers on a pose it localizes from the images (so it needs no φ1).
    pub fn localizes(self) -> bool {
        matches!(self, Self::Robust | Self::Pbvs)
    }

    /// Whether the law is one of ours or a peer that reads the tensor robustly: the
    /// estimator defaults to MSAC for it (the paper's law keeps the paper's).
    pub fn prefers_msac(self) -> bool {
        self != Self::Paper
    }
}

/// What the paper's law is told of the initial heading φ1 (Table 1's two blocks), or that it
/// estimates it from the images (a third block).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phi1Mode {
    /// The true initial heading, as the paper's first block.
    #[default]
    Known,
    /// φ1 = 0 whatever the start, as the paper's second block.
    Zero,
    /// From the first tensor after the pre-motion, as the paper obtains it on its robot.
    Estimated,
}

impl Phi1Mode {
    pub fn name(self) -> &'static str {
        match self {
            Self::Known => "known",
            Self::Zero => "zero",
            Self::Estimated => "estimated",
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The stop rule fired with the robot within the success tolerances of the target.
    Reached,
    /// Outside the tolerances, or the loop stopped on an error (`RunResult::failure` says
    /// which, always).
    Failed,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Self::Reached => "reached",
            Self::Failed => "failed",
        }
    }
}

/// The record and score of one closed-loop run.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub start: Pose2,
    pub phi1: Phi1Mode,
    pub final_pose: Pose2,
    /// Control time of the switch to the bounded law (20), if it happened.
    pub switch_time: Option<f64>,
    /// Mean over step 1 of (e1² + e2²)/2, the outputs' squared tracking error (the paper's
    /// law's; `None` for a law without outputs or a run that never controlled).
    pub tracking_mse: Option<f64>,
    pub outcome: Outcome,
    /// Why the run did not reach: it stopped early, or the law finished outside the success
    /// tolerances ([`RunFailure::OutsideTolerance`]). `None` exactly when it reached.
    pub failure: Option<RunFailure>,
    /// φ1 as the robot estimated it from its first tensor (`robot.phi1 = "estimated"`), radians.
    pub phi1_estimated: Option<f64>,
    /// The projection centre's offset (u, v, pixels) the robust law had fitted at the end.
    pub centre_offset_px: Option<[f64; 2]>,
    pub samples: Vec<Sample>,
    /// How far the robot drove and how hard, over every sample (kept or not).
    pub motion: crate::MotionScore,
    /// Feature pixels of the three images over the run (empty tracks with the oracle).
    pub image: ImageRecord,
}

/// Where the features were in the images: the frozen initial and target views, and the
/// current view every [`ImageRecord::PERIOD_S`] seconds of control.
#[derive(Debug, Clone, Default)]
pub struct ImageRecord {
    pub width: u32,
    pub height: u32,
    pub initial: Vec<Option<Point2<f64>>>,
    pub target: Vec<Option<Point2<f64>>>,
    pub current: Vec<(f64, Vec<Option<Point2<f64>>>)>,
}

impl ImageRecord {
    /// Sampling period of the current-view record, seconds.
    pub const PERIOD_S: f64 = 0.5;
}

impl RunResult {
    pub fn position_error(&self) -> f64 {
        self.final_pose.distance_to_origin()
    }

    pub fn heading_error_deg(&self) -> f64 {
        wrap_angle(self.final_pose.phi).to_degrees().abs()
    }
}

/// One cell of the paper's Table 1: a start and the final location it reports, in cm, cm, °.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCell {
    /// Start (x m, y m, φ °).
    pub start: (f64, f64, f64),
    pub phi1: Phi1Mode,
    /// Final (x cm, y cm, φ °) as printed in Table 1.
    pub paper_final: (f64, f64, f64),
}

impl PaperCell {
    pub fn start_pose(&self) -> Pose2 {
        Pose2::from_degrees(self.start.0, self.start.1, self.start.2)
    }
}
