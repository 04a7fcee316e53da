//! How far a run drove and how hard: what a comparison of laws weighs beside the end point.

use crate::sample::Sample;
use serde::{Deserialize, Serialize};

/// The path's length and the control effort ∫ (v² + ω²) dt, each period's command held until
/// the next sample, over the samples given (pre-motion included).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MotionScore {
    /// Metres driven (the true path).
    pub path_m: f64,
    /// ∫ (v² + ω²) dt, m²/s and rad²/s added as numbers.
    pub effort: f64,
}

impl MotionScore {
    /// Adds the step from sample `a` to the next, `b`.
    pub fn add(&mut self, a: &Sample, b: &Sample) {
        let dt = (b.t - a.t).max(0.0);
        let step = (b.pose.position() - a.pose.position()).norm();
        if step.is_finite() {
            self.path_m += step;
        }
        let (v, w) = (a.command.v, a.command.omega);
        self.effort += (v * v + w * w) * dt;
    }

    /// The score of a whole record.
    pub fn of(samples: &[Sample]) -> Self {
        let mut s = Self::default();
        for w in samples.windows(2) {
            s.add(&w[0], &w[1]);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::Phase;
    use omniservo::{Pose2, Velocity};

    fn at(t: f64, y: f64, command: Velocity) -> Sample {
        Sample {
            t,
            pose: Pose2::new(0.0, y, 0.0),
            command,
            outputs: None,
            references: None,
            det: None,
            phase: Phase::Premotion,
            tensor: None,
            triplets: 0,
            safety: "ok",
            miss: None,
            belief: None,
        }
    }

    /// 2 s at 0.5 m/s and 0.3 rad/s, sampled at 10 Hz: 1 m driven, effort (0.25 + 0.09) · 2.
    #[test]
    fn a_steady_drive_scores_its_length_and_effort() {
        let c = Velocity::new(0.5, 0.3);
        let run: Vec<Sample> = (0..=20)
            .map(|k| at(f64::from(k) * 0.1, f64::from(k) * 0.05, c))
            .collect();
        let s = MotionScore::of(&run);
        assert!((s.path_m - 1.0).abs() < 1e-12, "{s:?}");
        assert!((s.effort - 0.68).abs() < 1e-12, "{s:?}");
        assert_eq!(MotionScore::of(&run[..1]), MotionScore::default());
    }
}
