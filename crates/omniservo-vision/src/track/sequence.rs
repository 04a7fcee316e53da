use super::{shi_tomasi, track, CornerParams, Image32, LkParams, Pyramid, TrackStatus};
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

/// Detects corners in the first frame where `valid` accepts them and tracks them frame to
/// frame through the sequence (a lost track stays lost).
pub fn track_sequence(
    frames: &[GrayImage],
    corners: &CornerParams,
    lk: &LkParams,
    valid: impl Fn(f64, f64) -> bool,
) -> Tracks {
    let Some(first) = frames.first() else {
        return Tracks {
            positions: Vec::new(),
        };
    };
    let mut prev = Pyramid::new(first, lk.levels);
    let img0: &Image32 = &prev.levels[0].image;
    let start = shi_tomasi(img0, corners, valid);
    let mut positions: Vec<Vec<Option<Point2<f64>>>> =
        start.iter().map(|p| vec![Some(*p)]).collect();
    for frame in &frames[1..] {
        let next = Pyramid::new(frame, lk.levels);
        let alive: Vec<usize> = (0..positions.len())
            .filter(|&i| positions[i].last().copied().flatten().is_some())
            .collect();
        let pts: Vec<Point2<f64>> = alive
            .iter()
            .filter_map(|&i| positions[i].last().copied().flatten())
            .collect();
        let result = track(&prev, &next, &pts, lk);
        let mut now: Vec<Option<Point2<f64>>> = vec![None; positions.len()];
        for (&i, t) in alive.iter().zip(&result) {
            if t.status == TrackStatus::Tracked {
                now[i] = Some(t.position);
            }
        }
        for (track, p) in positions.iter_mut().zip(now) {
            track.push(p);
        }
        prev = next;
    }
    Tracks { positions }
}
