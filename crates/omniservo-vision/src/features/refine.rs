use super::matcher::Match;
use crate::track::{track_guided, Guess, LkParams, Pyramid, TrackStatus};
use nalgebra::{Matrix2, Point2};

/// Sharpens matched positions in image b: a descriptor match is only as precise as the two
/// corner detections (1–3 px over a wide baseline), so each match is tracked from a into b
/// with an affine warp starting from what the match says — the turn between the two radial
/// frames and the ratio of the best scales. A result within `radius` pixels of the match
/// replaces it; otherwise the match stays as it was. Returns how many were refined.
pub fn refine_matches(
    a: &Pyramid,
    b: &Pyramid,
    centre: Point2<f64>,
    matches: &mut [Match],
    lk: &LkParams,
    radius: f64,
) -> usize {
    let angle = |p: &Point2<f64>| (p.y - centre.y).atan2(p.x - centre.x);
    let guesses: Vec<Guess> = matches
        .iter()
        .map(|m| {
            let (s, c) = (angle(&m.pb) - angle(&m.pa)).sin_cos();
            Guess {
                from: m.pa,
                at: m.pb,
                warp: Matrix2::new(c, -s, s, c) * m.scale,
            }
        })
        .collect();
    let lk = LkParams {
        affine_levels: lk.levels,
        ..*lk
    };
    let mut refined = 0;
    for (m, t) in matches.iter_mut().zip(track_guided(a, b, &guesses, &lk)) {
        if t.status == TrackStatus::Tracked && (t.position - m.pb).norm() <= radius {
            m.pb = t.position;
            refined += 1;
        }
    }
    refined
}
