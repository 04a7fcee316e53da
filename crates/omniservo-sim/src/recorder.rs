//! What a run keeps of its periods: every sample (a study's time series, figures and
//! report), or for a sweep, which scores thousands of runs and writes one row each, only
//! the scores — kept as the samples go by, so the record is never built.

use crate::record::{MotionScore, Phase, Sample};
use omniservo::{Mode, Pose2};

/// Every sample, or the last one alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    Everything,
    /// The last sample (its time is the run's duration) and the scores.
    Scores,
}

/// The samples of a run as they come, with the scores taken from them: the switch to the
/// bounded law (20) and the step-1 tracking error.
#[derive(Debug, Clone)]
pub(crate) struct Recorder {
    keep: Keep,
    tau: f64,
    samples: Vec<Sample>,
    switch_time: Option<f64>,
    /// The true pose where step 2 (the orientation law (18)) began.
    step2: Option<Pose2>,
    /// Sum and count of (e1² + e2²)/2 over step 1.
    tracking: (f64, usize),
    motion: MotionScore,
    /// The sample before the last pushed, for the motion's steps.
    last: Option<Sample>,
}

/// What [`Recorder::finish`] hands back.
pub(crate) struct Record {
    pub samples: Vec<Sample>,
    pub switch_time: Option<f64>,
    /// The true pose where step 2 began, if it did.
    pub step2: Option<Pose2>,
    /// Mean over step 1 of (e1² + e2²)/2; NaN with no step-1 output.
    pub tracking_mse: Option<f64>,
    pub motion: MotionScore,
}

impl Recorder {
    /// A recorder for a run whose step 1 lasts `tau` seconds.
    pub(crate) fn new(keep: Keep, tau: f64) -> Self {
        Self {
            keep,
            tau,
            samples: Vec::new(),
            switch_time: None,
            step2: None,
            tracking: (0.0, 0),
            motion: MotionScore::default(),
            last: None,
        }
    }

    pub(crate) fn push(&mut self, s: Sample) {
        if self.switch_time.is_none() && s.phase == Phase::Control(Mode::Bounded) {
            self.switch_time = Some(s.t);
        }
        if self.step2.is_none() && s.phase == Phase::Control(Mode::Orientation) {
            self.step2 = Some(s.pose);
        }
        if let (Phase::Control(_), Some(y), Some(r)) = (s.phase, s.outputs, s.references) {
            if s.t <= self.tau && y[0].is_finite() {
                let e = [y[0] - r[0], y[1] - r[1]];
                self.tracking.0 += 0.5 * (e[0] * e[0] + e[1] * e[1]);
                self.tracking.1 += 1;
            }
        }
        if let Some(last) = &self.last {
            self.motion.add(last, &s);
        }
        self.last = Some(s.clone());
        if self.keep == Keep::Scores {
            self.samples.clear();
        }
        self.samples.push(s);
    }

    /// Whether the current view's pixels are worth keeping.
    pub(crate) fn keeps_everything(&self) -> bool {
        self.keep == Keep::Everything
    }

    pub(crate) fn finish(self) -> Record {
        let (sum, n) = self.tracking;
        Record {
            samples: self.samples,
            switch_time: self.switch_time,
            step2: self.step2,
            tracking_mse: (n > 0).then(|| sum / n as f64),
            motion: self.motion,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omniservo::{Pose2, Velocity};

    fn sample(t: f64, phase: Phase, e: f64) -> Sample {
        Sample {
            t,
            pose: Pose2::ORIGIN,
            command: Velocity::ZERO,
            outputs: Some([e, 0.0]),
            references: Some([0.0, -e]),
            det: None,
            phase,
            tensor: None,
            triplets: 0,
            safety: "ok",
            miss: None,
            belief: None,
        }
    }

    /// Both ways of keeping score the same run alike; only the samples kept differ.
    #[test]
    fn the_scores_do_not_depend_on_what_is_kept() {
        let run: Vec<Sample> = (0..200)
            .map(|k| {
                let t = f64::from(k) * 0.5 - 2.0;
                let phase = match k {
                    0..4 => Phase::Premotion,
                    4..120 => Phase::Control(Mode::Decoupling),
                    120..150 => Phase::Control(Mode::Bounded),
                    _ => Phase::Control(Mode::Orientation),
                };
                sample(t, phase, (f64::from(k) * 0.37).sin() * 1e-2)
            })
            .collect();
        let record = |keep| {
            let mut r = Recorder::new(keep, 60.0);
            run.iter().cloned().for_each(|s| r.push(s));
            r.finish()
        };
        let (all, scores) = (record(Keep::Everything), record(Keep::Scores));
        // (Samples are compared by time.)
        let times = |s: &[Sample]| s.iter().map(|s| s.t).collect::<Vec<_>>();
        assert_eq!(times(&all.samples), times(&run));
        assert_eq!(times(&scores.samples), [run[run.len() - 1].t]);
        assert_eq!(all.switch_time, Some(58.0));
        assert_eq!(scores.switch_time, all.switch_time);
        // Step 1 ends at τ = 60 s: samples 4..=124 of 200.
        let step1 = &run[4..=124];
        let mse = step1
            .iter()
            .map(|s| s.outputs.unwrap()[0].powi(2))
            .sum::<f64>()
            / step1.len() as f64;
        let all_mse = all.tracking_mse.unwrap();
        assert!((all_mse - mse).abs() <= 1e-15 * mse, "{all_mse}");
        assert_eq!(
            scores.tracking_mse.map(f64::to_bits),
            Some(all_mse.to_bits())
        );
    }
}
