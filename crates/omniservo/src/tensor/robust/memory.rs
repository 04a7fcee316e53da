/// Per-feature memory of the robust classification across frames. A wrong correspondence
/// persists while its feature is tracked, and it is easy to see where the geometry is good
/// but unobservable where it degenerates (near the start and near the target, where one view's
/// bearing stops mattering). Remembering lets the estimator drop a feature that was an outlier
/// while the geometry could tell.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InlierMemory {
    /// Exponential average of "classified outlier", per feature id.
    score: Vec<f64>,
    /// Frames each feature was classified in.
    seen: Vec<u32>,
}

/// Weight of the newest frame in the average.
const ALPHA: f64 = 0.1;
/// Frames a feature must have been seen in before it can be excluded.
const MIN_FRAMES: u32 = 10;

impl InlierMemory {
    pub fn new() -> Self {
        Self::default()
    }

    fn grow(&mut self, id: usize) {
        if id >= self.score.len() {
            self.score.resize(id + 1, 0.0);
            self.seen.resize(id + 1, 0);
        }
    }

    /// Records one frame: `ids[k]` is the feature of triplet k, `inlier[k]` its class.
    pub fn record(&mut self, ids: &[usize], inlier: &[bool]) {
        for (&id, &ok) in ids.iter().zip(inlier) {
            self.grow(id);
            let x = if ok { 0.0 } else { 1.0 };
            self.score[id] += ALPHA * (x - self.score[id]);
            self.seen[id] = self.seen[id].saturating_add(1);
        }
    }

    /// Whether a feature has been an outlier often enough to leave it out.
    pub fn excluded(&self, id: usize) -> bool {
        id < self.score.len() && self.seen[id] >= MIN_FRAMES && self.score[id] > 0.5
    }
}
