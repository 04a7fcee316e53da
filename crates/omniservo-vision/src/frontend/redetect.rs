//! New features as the first ones are lost: corners of the current image away from the
//! tracked ones, matched against the target and the initial images' corners (described once,
//! for the first match), kept when both matches fit the planar two-view geometry that the
//! tracked features and they agree on, and sharpened by tracking into both images. From a far
//! start the first match's features leave the view or hide behind others on the way (7–20 of
//! them reached the end); near the target its view is the target image again, and corners
//! there match it easily.

use super::{Feature, Frontend};
use crate::features::{
    describe, match_features, planar_motion, refine_matches, DescriptorParams, Match,
};
use crate::track::{shi_tomasi, CornerParams, Pyramid};
use image::GrayImage;
use nalgebra::{Point2, Vector3};
use omniservo::CameraModel;

/// A new match whose target or initial pixel lies this close (pixels) to a tracked
/// feature's is that feature again.
const SAME_PX: f64 = 4.0;

/// At most this many new corners per search, each described at one scale against the
/// stored descriptors' five: a twelfth of the first match's cost (which compares 300 × 300
/// corners at 5 × 5 scales), so that a search costs about a frame's tracking.
const CORNERS: usize = 100;

impl Frontend {
    /// Adds the current image's new features (see the module documentation).
    pub(super) fn redetect(&mut self, current: &GrayImage) {
        let p = &self.params;
        let pyramid = Pyramid::new(current, p.lk.levels.max(4));
        let live: Vec<(usize, Point2<f64>)> = (self.tracker.current.iter().enumerate())
            .filter_map(|(i, c)| Some((i, (*c)?)))
            .collect();
        let mut free = self.valid.clone();
        for (_, q) in &live {
            free.clear_disc(*q, p.corners.min_distance);
        }
        let few = CornerParams {
            max_corners: CORNERS,
            ..p.corners
        };
        let corners = shi_tomasi(&pyramid.levels[0], &few, |x, y| free.get(x, y));
        let centre = self.camera.principal_point();
        let one_scale = DescriptorParams {
            scales: vec![1.0],
            ..p.descriptor.clone()
        };
        let found = describe(&pyramid, centre, &corners, &one_scale);
        let to_target = match_features(&found, &self.target_descriptors, &p.matching);
        let to_initial = match_features(&found, &self.initial_descriptors, &p.matching);
        let mut initial_of: Vec<Option<Match>> = vec![None; found.len()];
        for m in to_initial {
            initial_of[m.a] = Some(m);
        }
        let near = |a: &Point2<f64>, b: &Point2<f64>| (a - b).norm() <= SAME_PX;
        let known = |t: &Match, i: &Match| {
            live.iter().any(|(k, _)| {
                let f = &self.features[*k];
                near(&f.target, &t.pb) || near(&f.initial, &i.pb)
            })
        };
        let (mut targets, mut initials): (Vec<Match>, Vec<Match>) = to_target
            .into_iter()
            .filter_map(|t| Some((t, initial_of[t.a]?)))
            .filter(|(t, i)| !known(t, i))
            .unzip();
        if targets.is_empty() {
            return;
        }
        let keep = self.fits_the_motion(&live, &targets, &initials);
        let mut k = keep.iter();
        targets.retain(|_| *k.next().unwrap_or(&false));
        let mut k = keep.iter();
        initials.retain(|_| *k.next().unwrap_or(&false));
        if targets.is_empty() {
            return;
        }
        let (lk, radius) = (self.params.lk, self.params.match_radius);
        refine_matches(&pyramid, &self.target, centre, &mut targets, &lk, radius);
        refine_matches(&pyramid, &self.initial, centre, &mut initials, &lk, radius);
        self.features
            .extend(targets.iter().zip(&initials).map(|(t, i)| Feature {
                initial: i.pb,
                target: t.pb,
                refined: false,
            }));
        let at: Vec<Point2<f64>> = targets.iter().map(|t| t.pa).collect();
        self.tracker.add(&pyramid, &at);
    }

    /// Which candidates fit, in both the current-to-target and the current-to-initial
    /// pairs, the planar motion that the tracked features and they agree on most.
    fn fits_the_motion(
        &self,
        live: &[(usize, Point2<f64>)],
        targets: &[Match],
        initials: &[Match],
    ) -> Vec<bool> {
        let ray = |p: &Point2<f64>| self.camera.unproject(p).map(|r| r.into_inner());
        let check = |other: &dyn Fn(usize) -> Point2<f64>, new: &[Match]| -> Vec<bool> {
            let mut pairs: Vec<(Vector3<f64>, Vector3<f64>)> = live
                .iter()
                .filter_map(|(k, c)| Some((ray(c)?, ray(&other(*k))?)))
                .collect();
            let tracked = pairs.len();
            let seen: Vec<bool> = new
                .iter()
                .map(|m| match (ray(&m.pa), ray(&m.pb)) {
                    (Some(a), Some(b)) => {
                        pairs.push((a, b));
                        true
                    }
                    _ => false,
                })
                .collect();
            let (a, b): (Vec<_>, Vec<_>) = pairs.into_iter().unzip();
            let inliers = planar_motion(&a, &b, self.params.epipolar_threshold)
                .map_or_else(|| vec![false; a.len()], |g| g.inliers);
            let mut fit = inliers[tracked..].iter();
            seen.iter()
                .map(|&s| s && *fit.next().unwrap_or(&false))
                .collect()
        };
        let to_target = check(&|k| self.features[k].target, targets);
        let to_initial = check(&|k| self.features[k].initial, initials);
        to_target
            .iter()
            .zip(&to_initial)
            .map(|(a, b)| *a && *b)
            .collect()
    }
}
