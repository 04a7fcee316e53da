use super::{shi_tomasi, track, CornerParams, LkParams, Pyramid, TrackStatus};
use image::GrayImage;
use nalgebra::Point2;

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
/// form used in the loop, one pyramid per frame.
#[derive(Debug, Clone)]
pub struct SequenceTracker {
    params: LkParams,
    previous: Pyramid,
    /// Where each feature is in the latest frame, `None` once lost.
    pub current: Vec<Option<Point2<f64>>>,
}

impl SequenceTracker {
    /// Starts from given points in the first frame.
    pub fn new(first: &GrayImage, points: &[Point2<f64>], params: LkParams) -> Self {
        Self {
            params,
            previous: Pyramid::new(first, params.levels),
            current: points.iter().map(|p| Some(*p)).collect(),
        }
    }

    /// Starts from the corners of the first frame that `valid` accepts.
    pub fn from_corners(
        first: &GrayImage,
        corners: &CornerParams,
        params: LkParams,
        valid: impl Fn(f64, f64) -> bool,
    ) -> Self {
        let mut t = Self::new(first, &[], params);
        t.current = shi_tomasi(&t.previous.levels[0], corners, valid)
            .into_iter()
            .map(Some)
            .collect();
        t
    }

    /// Tracks every live feature into the next frame; returns the new positions.
    pub fn push(&mut self, frame: &GrayImage) -> &[Option<Point2<f64>>] {
        let next = Pyramid::new(frame, self.params.levels);
        let alive: Vec<(usize, Point2<f64>)> = self
            .current
            .iter()
            .enumerate()
            .filter_map(|(i, p)| Some((i, (*p)?)))
            .collect();
        let points: Vec<Point2<f64>> = alive.iter().map(|a| a.1).collect();
        let result = track(&self.previous, &next, &points, &self.params);
        for ((i, _), t) in alive.iter().zip(&result) {
            self.current[*i] = (t.status == TrackStatus::Tracked).then_some(t.position);
        }
        self.previous = next;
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
