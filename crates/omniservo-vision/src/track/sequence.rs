use super::{shi_tomasi, track_from, CornerParams, LkParams, Prepared, Pyramid, TrackStatus};
use image::GrayImage;
use nalgebra::{Matrix2, Point2, Vector2};

/// Feature tracks through a sequence: `positions[id][frame]`, `None` once lost.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracks {
    pub positions: Vec<Vec<Option<Point2<f64>>>>,
}

impl Tracks {
    /// Features seen in every one of `frames`.
    pub fn alive_in(&self, frames: &[usize]) -> Vec<usize> {
        (0..self.positions.len())
            .filter(|&i| {
                frames
                    .iter()
                    .all(|&f| self.positions[i].get(f).copied().flatten().is_some())
            })
            .collect()
    }
}

/// Tracks a fixed set of features frame by frame (a lost track stays lost): the incremental
/// form used in the loop, one pyramid per frame. Each frame is matched against a keyframe,
/// not the previous frame, with the last position and warp as the guess: a template resampled
/// every frame would add its interpolation error at every frame (drift over a thousand frames
/// of slow motion); the keyframe moves on only when the warps grow or after a while.
#[derive(Debug, Clone)]
pub struct SequenceTracker {
    params: LkParams,
    key: Pyramid,
    /// The live features' template windows in the keyframe, built when it was taken.
    key_templates: Vec<Option<Prepared>>,
    /// Keyframe → latest frame, per feature.
    warps: Vec<Matrix2<f64>>,
    /// The last frame-to-frame motion per feature (shift, and warp left-multiplied): the
    /// guess for the next frame is the last position and warp moved once more by it, which
    /// saves the coarse levels' iterations on smooth motion.
    motion: Vec<(Vector2<f64>, Matrix2<f64>)>,
    since_key: usize,
    /// Where each feature is in the latest frame, `None` once lost.
    pub current: Vec<Option<Point2<f64>>>,
}

/// Frames matched against one keyframe at most.
const KEY_FRAMES: usize = 200;
/// Largest deviation from the identity of a feature's warp before the keyframe moves on.
const KEY_WARP: f64 = 0.3;

impl SequenceTracker {
    /// Starts from given points in the first frame.
    pub fn new(first: &GrayImage, points: &[Point2<f64>], params: LkParams) -> Self {
        Self::start(Pyramid::new(first, params.levels), points, params)
    }

    fn start(key: Pyramid, points: &[Point2<f64>], params: LkParams) -> Self {
        let mut t = Self {
            params,
            key,
            key_templates: Vec::new(),
            warps: vec![Matrix2::identity(); points.len()],
            motion: vec![(Vector2::zeros(), Matrix2::identity()); points.len()],
            since_key: 0,
            current: points.iter().map(|p| Some(*p)).collect(),
        };
        t.prepare_key();
        t
    }

    /// Templates of the live features in the keyframe, built once for every frame tracked
    /// against it.
    fn prepare_key(&mut self) {
        let (key, p) = (&self.key, &self.params);
        self.key_templates = (self.current.iter())
            .map(|c| c.map(|c| Prepared::new(key, c, p)))
            .collect();
    }

    /// Starts from the corners of the first frame that `valid` accepts.
    pub fn from_corners(
        first: &GrayImage,
        corners: &CornerParams,
        params: LkParams,
        valid: impl Fn(f64, f64) -> bool,
    ) -> Self {
        let key = Pyramid::new(first, params.levels);
        let points = shi_tomasi(&key.levels[0], corners, valid);
        Self::start(key, &points, params)
    }

    /// Adds features found in the frame last pushed (`frame`, its pyramid with at least the
    /// tracker's levels): that frame becomes the keyframe, the features tracked so far keep
    /// their places. The new ones take the next indices.
    pub fn add(&mut self, frame: &Pyramid, points: &[Point2<f64>]) {
        let mut key = frame.clone();
        key.levels.truncate(self.params.levels.max(1));
        self.key = key;
        self.current.extend(points.iter().map(|p| Some(*p)));
        let n = self.current.len();
        self.warps = vec![Matrix2::identity(); n];
        self.motion
            .resize(n, (Vector2::zeros(), Matrix2::identity()));
        self.since_key = 0;
        self.prepare_key();
    }

    /// Where the next frame is expected to show each feature: its shift from the latest
    /// position and the warp of its window (a view known to be turned from the first, as a
    /// robot that drives a route backwards sees a key image turned by π). Features without an
    /// entry keep their own guess.
    pub fn expect(&mut self, motion: &[Option<(Vector2<f64>, Matrix2<f64>)>]) {
        for (m, e) in self.motion.iter_mut().zip(motion) {
            if let Some(e) = e {
                *m = *e;
            }
        }
    }

    /// The motion (shift, warp) each feature is expected to make into the next frame: its
    /// last frame-to-frame motion, or what [`SequenceTracker::expect`] set.
    pub fn motion(&self) -> &[(Vector2<f64>, Matrix2<f64>)] {
        &self.motion
    }

    /// Tracks every live feature into the next frame; returns the new positions.
    pub fn push(&mut self, frame: &GrayImage) -> &[Option<Point2<f64>>] {
        let next = Pyramid::new(frame, self.params.levels);
        for i in 0..self.current.len() {
            let (Some(at), Some(key)) = (self.current[i], &self.key_templates[i]) else {
                continue;
            };
            let (shift, turn) = self.motion[i];
            let warp = self.warps[i];
            let mut t = track_from(&self.key, key, &next, at + shift, turn * warp, &self.params);
            // A motion that reversed (a chattering command) puts the prediction twice as far
            // off as no prediction: then the last position is tried.
            if t.status != TrackStatus::Tracked && shift != Vector2::zeros() {
                t = track_from(&self.key, key, &next, at, warp, &self.params);
            }
            let ok = t.status == TrackStatus::Tracked;
            self.current[i] = ok.then_some(t.position);
            if ok {
                let turn = t.affine * warp.try_inverse().unwrap_or_else(Matrix2::identity);
                self.motion[i] = (t.position - at, turn);
                self.warps[i] = t.affine;
            }
        }
        self.since_key += 1;
        let warped = (0..self.current.len()).any(|i| {
            self.current[i].is_some()
                && (self.warps[i] - Matrix2::identity()).abs().max() > KEY_WARP
        });
        if warped || self.since_key >= KEY_FRAMES {
            self.key = next;
            self.prepare_key();
            self.warps.iter_mut().for_each(|w| *w = Matrix2::identity());
            self.since_key = 0;
        }
        &self.current
    }
}

/// Detects corners in the first frame where `valid` accepts them and tracks them frame to
/// frame through the sequence; `on_frame` sees the wall time of each frame's pyramid and
/// tracking.
pub fn track_sequence(
    frames: &[GrayImage],
    corners: &CornerParams,
    lk: &LkParams,
    valid: impl Fn(f64, f64) -> bool,
    mut on_frame: impl FnMut(std::time::Duration),
) -> Tracks {
    let Some(first) = frames.first() else {
        return Tracks {
            positions: Vec::new(),
        };
    };
    let mut tracker = SequenceTracker::from_corners(first, corners, *lk, valid);
    let mut positions: Vec<Vec<Option<Point2<f64>>>> =
        tracker.current.iter().map(|p| vec![*p]).collect();
    for frame in &frames[1..] {
        let clock = std::time::Instant::now();
        let now = tracker.push(frame);
        on_frame(clock.elapsed());
        for (track, p) in positions.iter_mut().zip(now) {
            track.push(*p);
        }
    }
    Tracks { positions }
}
