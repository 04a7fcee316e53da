//! Joining a route from anywhere near it, with no pose given (docs/teach-repeat.md,
//! "Joining"): the key images whose rotation-invariant ring signature is nearest the current
//! view's, their legs' features matched to the current view's corners by descriptor, the
//! pose resected from each leg's map, and the leg that best explains the view kept.

use crate::mask::Mask;
use image::GrayImage;
use nalgebra::Point2;
use omniservo::bearing::{Loss, Resector};
use omniservo::{Bearing, Camera, Pose2};
use omniservo_vision::features::{describe, match_features, DescriptorParams, MatchParams};
use omniservo_vision::track::{shi_tomasi, CornerParams, Pyramid};

/// Ring width of a signature, pixels.
const RING_PX: f64 = 6.0;
/// Key images whose signatures are nearest that are tried.
pub(crate) const CANDIDATES: usize = 4;
/// Fewest features a join's resection must explain.
pub(crate) const MIN_INLIERS: usize = 12;
/// A bearing within this of its point's predicted bearing is explained, radians.
const INLIER_RAD: f64 = 0.01;

/// An omnidirectional image's mean gray and its spread on rings about the principal point:
/// the same whatever the robot's heading, which turns the image about that point. Normalized
/// to zero mean and unit norm, so that the light's level does not count.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Signature(Vec<f64>);

impl Signature {
    pub(crate) fn of(image: &GrayImage, camera: &Camera, mask: &Mask) -> Self {
        let c = camera.principal_point();
        let (w, h) = image.dimensions();
        let rings = ((f64::from(w).hypot(f64::from(h))) / RING_PX) as usize + 1;
        let mut acc = vec![(0.0f64, 0.0f64, 0usize); rings];
        for (x, y, p) in image.enumerate_pixels() {
            let (fx, fy) = (f64::from(x), f64::from(y));
            if !mask.get(fx, fy) {
                continue;
            }
            let r = ((fx - c.x).hypot(fy - c.y) / RING_PX) as usize;
            let g = f64::from(p.0[0]);
            let a = &mut acc[r.min(rings - 1)];
            *a = (a.0 + g, a.1 + g * g, a.2 + 1);
        }
        let mut v: Vec<f64> = Vec::with_capacity(2 * rings);
        for (sum, sq, n) in acc.into_iter().filter(|a| a.2 > 20) {
            let mean = sum / n as f64;
            v.push(mean);
            v.push((sq / n as f64 - mean * mean).max(0.0).sqrt());
        }
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        v.iter_mut().for_each(|x| *x -= mean);
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
        v.iter_mut().for_each(|x| *x /= norm);
        Self(v)
    }

    pub(crate) fn distance(&self, other: &Self) -> f64 {
        if self.0.len() != other.0.len() {
            return f64::INFINITY;
        }
        self.0
            .iter()
            .zip(&other.0)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

/// The current view described once for every candidate leg.
pub(crate) struct View {
    descriptors: Vec<omniservo_vision::features::Descriptor>,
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
        Self { descriptors }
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
