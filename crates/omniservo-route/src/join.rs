//! Joining a route from anywhere near it, with no pose given (docs/teach-repeat.md,
//! "Joining"): the key images that most of the current view's corners vote for (one-scale
//! patches, rotation-invariant: on the tangential and radial axes), their legs' features
//! matched to the current view's corners by the full descriptor, the pose resected from each
//! leg's map, and the leg that best explains the view kept.

use crate::mask::Mask;
use image::GrayImage;
use nalgebra::Point2;
use omniservo::bearing::{Loss, Resector};
use omniservo::{Bearing, Camera, Pose2};
use omniservo_vision::features::{describe, match_features, DescriptorParams, MatchParams};
use omniservo_vision::track::{shi_tomasi, CornerParams, Pyramid};

/// Key images tried: those that most of the current view's corners vote for.
pub(crate) const CANDIDATES: usize = 8;
/// Features of each key image that take part in the vote.
const VOTERS: usize = 80;
/// A vote: a corner whose one-scale patch is this close to a key image's feature
/// (distance² = 2 − 2·NCC).
const VOTE_DISTANCE: f32 = 0.6;
/// Fewest features a join's resection must explain.
pub(crate) const MIN_INLIERS: usize = 12;
/// A bearing within this of its point's predicted bearing is explained, radians.
const INLIER_RAD: f64 = 0.01;

/// The current view described once for every candidate leg, and at one scale for the vote.
pub(crate) struct View {
    descriptors: Vec<omniservo_vision::features::Descriptor>,
    patches: Vec<Vec<f32>>,
}

/// Every key image's voters: one-scale patches of some of its features, built once.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Voters(Vec<Vec<Vec<f32>>>);

/// One-scale patches (the descriptor's middle scale) of `pixels`, flat ones left out.
fn patches(pyramid: &Pyramid, camera: &Camera, pixels: &[Point2<f64>]) -> Vec<Vec<f32>> {
    let one = DescriptorParams {
        scales: vec![1.0],
        ..DescriptorParams::default()
    };
    describe(pyramid, camera.principal_point(), pixels, &one)
        .into_iter()
        .filter_map(|d| d.patches.into_iter().next().flatten())
        .collect()
}

impl Voters {
    /// `pixels[k]`: features of key image k (its legs' pixels in it), of which the first
    /// [`VOTERS`] vote.
    pub(crate) fn new(camera: &Camera, images: &[GrayImage], pixels: &[Vec<Point2<f64>>]) -> Self {
        Self(
            images
                .iter()
                .zip(pixels)
                .map(|(img, px)| {
                    let step = (px.len() / VOTERS).max(1);
                    let some: Vec<_> = px.iter().step_by(step).take(VOTERS).copied().collect();
                    patches(&Pyramid::new(img, 4), camera, &some)
                })
                .collect(),
        )
    }

    /// Key images by the votes of the view's corners, most first.
    pub(crate) fn ranked(&self, view: &View) -> Vec<usize> {
        let votes: Vec<usize> = (self.0.iter())
            .map(|key| {
                (view.patches.iter())
                    .filter(|p| {
                        key.iter().any(|q| {
                            let ncc: f32 = p.iter().zip(q).map(|(a, b)| a * b).sum();
                            2.0 - 2.0 * ncc < VOTE_DISTANCE
                        })
                    })
                    .count()
            })
            .collect();
        let mut order: Vec<usize> = (0..votes.len()).collect();
        order.sort_by_key(|k| std::cmp::Reverse(votes[*k]));
        order
    }
}

/// A leg that explains the current view: the pose resected from its map, and which of its
/// features the view shows where.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegFit {
    pub(crate) route_leg: usize,
    pub(crate) key: usize,
    pub(crate) pose: Pose2,
    pub(crate) inliers: usize,
    /// (feature id, pixel in the current view) of the explained features.
    pub(crate) seen: Vec<(usize, Point2<f64>)>,
}

fn descriptor_params() -> DescriptorParams {
    DescriptorParams::default()
}

impl View {
    pub(crate) fn new(image: &GrayImage, camera: &Camera, mask: &Mask) -> Self {
        let pyramid = Pyramid::new(image, 4);
        let corners = CornerParams {
            max_corners: 400,
            quality: 0.02,
            min_distance: 8.0,
            half_window: 2,
        };
        let pixels = shi_tomasi(&pyramid.levels[0], &corners, |x, y| mask.get(x, y));
        let descriptors = describe(
            &pyramid,
            camera.principal_point(),
            &pixels,
            &descriptor_params(),
        );
        Self {
            descriptors,
            patches: patches(&pyramid, camera, &pixels),
        }
    }

    /// How well leg `route_leg`'s features, whose pixels in key image `key` (at `key_pose`)
    /// are `pixels`, with planar points `points`, explain this view.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn fit(
        &self,
        camera: &Camera,
        key_image: &GrayImage,
        key: usize,
        key_pose: Pose2,
        route_leg: usize,
        pixels: &[Point2<f64>],
        points: &[Option<Point2<f64>>],
    ) -> Option<LegFit> {
        let key_pyramid = Pyramid::new(key_image, 4);
        let leg = describe(
            &key_pyramid,
            camera.principal_point(),
            pixels,
            &descriptor_params(),
        );
        let matches = match_features(&self.descriptors, &leg, &MatchParams::default());
        let mut found: Vec<(usize, Point2<f64>, Point2<f64>, Bearing)> = Vec::new();
        let (mut s, mut c) = (0.0, 0.0);
        for m in &matches {
            let (Some(Some(point)), Some(b)) =
                (points.get(m.b), Bearing::from_pixel(camera, &m.pa))
            else {
                continue;
            };
            if let Some(k) = Bearing::from_pixel(camera, &pixels[m.b]) {
                // A robot turned counter-clockwise by Δ sees every bearing grow by Δ.
                let d = b.radians() - k.radians();
                (s, c) = (s + d.sin(), c + d.cos());
            }
            found.push((m.b, m.pa, *point, b));
        }
        if found.len() < MIN_INLIERS {
            return None;
        }
        let start = Pose2::new(key_pose.x, key_pose.y, key_pose.phi + s.atan2(c));
        let pts: Vec<Point2<f64>> = found.iter().map(|f| f.2).collect();
        let bearings: Vec<Bearing> = found.iter().map(|f| f.3).collect();
        let mut resector = Resector::default();
        let pose = resector.resect(&pts, &bearings, start, Loss::Cauchy { scale: INLIER_RAD })?;
        if (pose.position() - key_pose.position()).norm() > 3.0 {
            return None;
        }
        let seen: Vec<(usize, Point2<f64>)> = (found.iter().zip(resector.residuals()))
            .filter(|(_, r)| r.abs() < INLIER_RAD)
            .map(|(f, _)| (f.0, f.1))
            .collect();
        if seen.len() < MIN_INLIERS {
            return None;
        }
        Some(LegFit {
            route_leg,
            key,
            pose,
            inliers: seen.len(),
            seen,
        })
    }
}
