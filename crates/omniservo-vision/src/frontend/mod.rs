//! The image front end of the loop: the target and initial images matched once (descriptors,
//! ratio test, planar two-view geometry; searched again with more corners where few match,
//! `first_match.rs`), the matched features tracked into every current image, and each
//! target position refined by tracking once the current view is close enough to the target
//! for it. As features are lost, new corners of the current image are
//! matched against the target and initial images (`redetect.rs`). Its output is what the
//! estimator needs: per feature, the pixel in the initial, current and target images.

mod first_match;
mod frame;
mod params;
mod redetect;

pub use frame::{Correspondences, ImageFrame};
pub use params::FrontendParams;

use first_match::FirstMatch;

use crate::features::Descriptor;
use crate::track::{track_guided, Guess, Image32, Pyramid, SequenceTracker, TrackStatus};
use image::GrayImage;
use nalgebra::{Matrix2, Point2};
use omniservo::bearing::{CentreSensitivity, TripletSensitivity};
use omniservo::{Bearing, BearingTriplet, Camera, CameraModel};

/// The front end's failures are the method crate's type, so that they reach the stop
/// reason as values.
pub use omniservo::observation::FrontendError;

/// One feature in the three images.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correspondence {
    pub id: usize,
    pub initial: Point2<f64>,
    pub current: Point2<f64>,
    pub target: Point2<f64>,
}

impl Correspondence {
    /// Its bearings through `camera`; `None` where a pixel has none.
    pub fn triplet<C: CameraModel + ?Sized>(&self, camera: &C) -> Option<BearingTriplet> {
        let b = |p| Bearing::from_pixel(camera, p);
        Some(BearingTriplet::new(
            b(&self.initial)?,
            b(&self.current)?,
            b(&self.target)?,
        ))
    }

    /// Its bearings' sensitivities to the projection centre through `camera` (zero where a
    /// pixel has none): what lets the robust law fit the centre.
    pub fn sensitivity<C: CameraModel + ?Sized>(&self, camera: &C) -> TripletSensitivity {
        let s = |p| CentreSensitivity::at(camera, p).unwrap_or_default();
        TripletSensitivity {
            initial: s(&self.initial),
            current: s(&self.current),
            target: s(&self.target),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Feature {
    initial: Point2<f64>,
    target: Point2<f64>,
    refined: bool,
}

/// The front end; see the module documentation.
#[derive(Debug, Clone)]
pub struct Frontend {
    params: FrontendParams,
    camera: Camera,
    target: Pyramid,
    /// The initial image's pyramid, for sharpening new features' initial pixels.
    initial: Pyramid,
    features: Vec<Feature>,
    tracker: SequenceTracker,
    frames: usize,
    /// The target and initial images' corners, described once: what new features of the
    /// current image are matched against.
    target_descriptors: Vec<Descriptor>,
    initial_descriptors: Vec<Descriptor>,
    /// Where a tracking window lies inside the image's valid region.
    valid: Mask,
}

impl Frontend {
    /// Matches `initial` to `target` through the (believed) `camera`, and starts tracking the
    /// matched features from `initial`.
    pub fn new(
        target: &GrayImage,
        initial: &GrayImage,
        camera: &Camera,
        params: FrontendParams,
    ) -> Result<Self, FrontendError> {
        let want = camera.size();
        for (which, img) in [("target", target), ("initial", initial)] {
            if img.dimensions() != want {
                return Err(FrontendError::Size {
                    which,
                    got: img.dimensions(),
                    want,
                });
            }
        }
        let levels = params.lk.levels.max(4);
        let (pt, pi) = (Pyramid::new(target, levels), Pyramid::new(initial, levels));
        let valid = Mask::inside(camera, params.lk.half_window as f64 + 4.0);
        let search = |p: &FrontendParams| FirstMatch::new(&pt, &pi, camera, &valid, p);
        let first = FirstMatch::widened(search, &params);
        let (features, dt, di) = (first.features, first.target, first.initial);
        if features.len() < 5 {
            return Err(FrontendError::TooFewMatches(features.len()));
        }
        let start: Vec<Point2<f64>> = features.iter().map(|f| f.initial).collect();
        let (mut pyramid_target, mut pyramid_initial) = (pt, pi);
        pyramid_target.levels.truncate(params.lk.levels.max(1));
        pyramid_initial.levels.truncate(params.lk.levels.max(1));
        Ok(Self {
            tracker: SequenceTracker::new(initial, &start, params.lk),
            camera: camera.clone(),
            target: pyramid_target,
            initial: pyramid_initial,
            features,
            params,
            frames: 0,
            target_descriptors: dt,
            initial_descriptors: di,
            valid,
        })
    }

    /// Features matched so far: at the start, and found again since.
    pub fn matched(&self) -> usize {
        self.features.len()
    }

    /// The matched features' pixels in the initial and target images (by id; the target
    /// positions as matched, before any refinement).
    pub fn matched_pixels(&self) -> (Vec<Point2<f64>>, Vec<Point2<f64>>) {
        self.features.iter().map(|f| (f.initial, f.target)).unzip()
    }

    /// Features tracked into the latest image.
    pub fn live(&self) -> usize {
        self.tracker.current.iter().flatten().count()
    }

    /// Target positions refined by tracking so far.
    pub fn refined(&self) -> usize {
        self.features.iter().filter(|f| f.refined).count()
    }

    /// Tracks into the next current image; returns the features seen in all three images.
    pub fn push(&mut self, current: &GrayImage) -> Result<Vec<Correspondence>, FrontendError> {
        let want = self.camera.size();
        if current.dimensions() != want {
            return Err(FrontendError::Size {
                which: "current",
                got: current.dimensions(),
                want,
            });
        }
        self.tracker.push(current);
        self.frames += 1;
        if self.frames.is_multiple_of(self.params.refine_every.max(1)) {
            self.refine_targets(current);
        }
        let every = self.params.redetect_every;
        if every > 0
            && self.frames.is_multiple_of(every)
            && self.live() < self.params.redetect_below
        {
            self.redetect(current);
        }
        Ok(self.correspondences())
    }

    fn correspondences(&self) -> Vec<Correspondence> {
        self.tracker
            .current
            .iter()
            .zip(&self.features)
            .enumerate()
            .filter_map(|(id, (c, f))| {
                Some(Correspondence {
                    id,
                    initial: f.initial,
                    current: (*c)?,
                    target: f.target,
                })
            })
            .collect()
    }

    /// Tracks unrefined features from the current image into the target image, starting
    /// from the current position turned about the projection centre by the features' median
    /// turn — near the target the views differ mostly by the robot's heading — once the
    /// turned current view lies within `refine_gate` of the target view. A result within
    /// `refine_radius` of the matched position replaces it for good.
    fn refine_targets(&mut self, current: &GrayImage) {
        let c = self.camera.principal_point();
        let angle = |p: &Point2<f64>| (p.y - c.y).atan2(p.x - c.x);
        let live: Vec<(usize, Point2<f64>)> = self
            .tracker
            .current
            .iter()
            .enumerate()
            .filter_map(|(i, p)| Some((i, (*p)?)))
            .collect();
        let mut turns: Vec<f64> = live
            .iter()
            .map(|(i, p)| {
                omniservo::geometry::wrap_angle(angle(&self.features[*i].target) - angle(p))
            })
            .collect();
        if turns.is_empty() {
            return;
        }
        turns.sort_by(f64::total_cmp);
        let turn = turns[turns.len() / 2];
        let (s, co) = turn.sin_cos();
        let rot = Matrix2::new(co, -s, s, co);
        let mut apart: Vec<f64> = live
            .iter()
            .map(|(i, p)| (c + rot * (p - c) - self.features[*i].target).norm())
            .collect();
        apart.sort_by(f64::total_cmp);
        if apart[apart.len() / 2] > self.params.refine_gate {
            return;
        }
        let todo: Vec<(usize, Guess)> = live
            .iter()
            .filter(|(i, _)| !self.features[*i].refined)
            .map(|&(i, p)| {
                (
                    i,
                    Guess {
                        from: p,
                        at: c + rot * (p - c),
                        warp: rot,
                    },
                )
            })
            .collect();
        if todo.is_empty() {
            return;
        }
        // Tracking assumes constant brightness; the target image may have been taken under
        // other light. Near the target the two views show the same scene, so the ratio of
        // their mean gray levels is the change of illumination.
        let matched = match_brightness(current, &self.target.levels[0]);
        let pyramid = Pyramid::new(matched.as_ref().unwrap_or(current), self.params.lk.levels);
        let guesses: Vec<Guess> = todo.iter().map(|t| t.1).collect();
        for ((i, _), t) in todo.iter().zip(track_guided(
            &pyramid,
            &self.target,
            &guesses,
            &self.params.lk,
        )) {
            let f = &mut self.features[*i];
            if t.status == TrackStatus::Tracked
                && (t.position - f.target).norm() <= self.params.refine_radius
            {
                f.target = t.position;
                f.refined = true;
            }
        }
    }
}

/// Gain changes below this are left alone (two views of one scene differ by less).
const BRIGHTNESS_TOLERANCE: f64 = 0.01;

/// `image` scaled to the brightness of `reference` (the ratio of their mean gray levels over
/// the pixels lit in both), or `None` when they differ by less than `BRIGHTNESS_TOLERANCE`.
fn match_brightness(image: &GrayImage, reference: &Image32) -> Option<GrayImage> {
    let reference = reference.data.iter().map(|&r| f64::from(r));
    brightness_gain(image, reference).map(|gain| with_gain(image, gain))
}

/// The gain that brings `image` to the brightness of `reference` (its gray levels, row by
/// row): the ratio of their mean gray levels over the pixels lit in both; `None` when it is
/// within 1 % of one or nothing is lit. Two views of one scene from about one place differ
/// by the change of illumination.
pub fn brightness_gain(image: &GrayImage, reference: impl Iterator<Item = f64>) -> Option<f64> {
    const LIT: f64 = 16.0;
    let (mut sum, mut sum_ref) = (0.0, 0.0);
    for (p, r) in image.pixels().zip(reference) {
        let v = f64::from(p.0[0]);
        if v > LIT && r > LIT {
            sum += v;
            sum_ref += r;
        }
    }
    if sum == 0.0 {
        return None;
    }
    let gain = sum_ref / sum;
    ((gain - 1.0).abs() >= BRIGHTNESS_TOLERANCE).then_some(gain)
}

/// `image` with every gray level times `gain`, rounded and clamped.
pub fn with_gain(image: &GrayImage, gain: f64) -> GrayImage {
    let mut out = image.clone();
    for p in out.pixels_mut() {
        p.0[0] = (gain * f64::from(p.0[0])).round().clamp(0.0, 255.0) as u8;
    }
    out
}

/// [`window_inside`] of every pixel, computed once: a corner search asks it of every pixel,
/// and a model that unprojects by iteration (Kannala–Brandt, OCamCalib) made that a frame's
/// worth of work.
#[derive(Debug, Clone)]
struct Mask {
    width: usize,
    bits: Vec<bool>,
}

impl Mask {
    fn inside(camera: &Camera, half: f64) -> Self {
        let (w, h) = camera.size();
        let inside = window_inside(camera, half);
        let bits = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| inside(f64::from(x), f64::from(y)))
            .collect();
        Self {
            width: w as usize,
            bits,
        }
    }

    /// Whether pixel (x, y) (whole pixels) is set; false off the image.
    fn get(&self, x: f64, y: f64) -> bool {
        let (x, y) = (x as usize, y as usize);
        x < self.width && self.bits.get(y * self.width + x).copied().unwrap_or(false)
    }

    /// Clears the disc of radius `r` about `at`.
    fn clear_disc(&mut self, at: Point2<f64>, r: f64) {
        let (x0, y0) = ((at.x - r).floor().max(0.0), (at.y - r).floor().max(0.0));
        let height = self.bits.len() / self.width.max(1);
        for y in (y0 as usize)..=((at.y + r).ceil().max(0.0) as usize).min(height.saturating_sub(1))
        {
            for x in (x0 as usize)
                ..=((at.x + r).ceil().max(0.0) as usize).min(self.width.saturating_sub(1))
            {
                if (x as f64 - at.x).hypot(y as f64 - at.y) <= r {
                    self.bits[y * self.width + x] = false;
                }
            }
        }
    }
}

/// Pixels whose tracking window lies inside the mirror (corners and centre unproject).
pub fn window_inside<C: CameraModel + ?Sized>(
    camera: &C,
    half: f64,
) -> impl Fn(f64, f64) -> bool + '_ {
    move |x, y| {
        [
            (-half, -half),
            (half, -half),
            (-half, half),
            (half, half),
            (0.0, 0.0),
        ]
        .iter()
        .all(|(dx, dy)| camera.unproject(&Point2::new(x + dx, y + dy)).is_some())
    }
}

#[cfg(test)]
mod brightness_tests {
    use super::*;

    fn picture(gain: f64) -> GrayImage {
        GrayImage::from_fn(64, 48, |x, y| {
            let v = if (x / 8 + y / 8) % 2 == 0 {
                200.0
            } else {
                60.0
            };
            image::Luma([(gain * v + f64::from(x)).round() as u8])
        })
    }

    #[test]
    fn a_darker_view_is_brought_to_the_reference_brightness_and_a_like_one_is_left_alone() {
        let reference = Image32::from_gray(&picture(1.0));
        let matched = match_brightness(&picture(0.8), &reference).expect("20 % darker");
        for (m, r) in matched.pixels().zip(picture(1.0).pixels()) {
            assert!(
                (i32::from(m.0[0]) - i32::from(r.0[0])).abs() <= 15,
                "{m:?} {r:?}"
            );
        }
        let mean = |img: &GrayImage| img.pixels().map(|p| f64::from(p.0[0])).sum::<f64>();
        let ratio = mean(&matched) / mean(&picture(1.0));
        assert!((ratio - 1.0).abs() < 0.005, "{ratio}");
        assert_eq!(match_brightness(&picture(1.0), &reference), None);
        assert_eq!(match_brightness(&GrayImage::new(64, 48), &reference), None);
    }
}
