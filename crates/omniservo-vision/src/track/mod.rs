//! Feature tracking: Shi–Tomasi corners and a pyramidal Lucas–Kanade tracker whose warp is
//! affine at the fine levels, so that the image rotation of a robot turning in place does
//! not bias the tracks (a translation-only window drifts by ~0.1 px per 1.5°).
//!
//! The solver is inverse compositional (Baker–Matthews): the template's gradients and
//! Gauss–Newton matrix are computed once per level, each iteration only resamples the other
//! image, and a pure shift samples with one set of bilinear weights.
//!
//! Written by hand: kornia-imgproc's LK takes only a translation model in a fixed 21-px
//! window, and imageproc has no pyramids or optical flow.

mod corners;
mod image32;
mod lk;
mod sequence;

pub use corners::{shi_tomasi, CornerParams};
pub use image32::{Image32, Pyramid};
pub use lk::{track, track_from, track_guided, Guess, LkParams, Prepared, Track, TrackStatus};
pub use sequence::{track_sequence, SequenceTracker, Tracks};
