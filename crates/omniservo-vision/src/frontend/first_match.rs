//! The first match between the initial and target images: corners of both described at
//! several scales, matched (ratio test), sharpened by tracking, and kept where they fit one
//! planar two-view motion. From a far start (16 m) a few of the 300 corners match. The
//! match is then searched again with three times the corners: the scene's farther corners
//! are the ones the two views share.

use super::{Feature, FrontendParams, Mask};
use crate::features::{describe, match_features, planar_motion, refine_matches, Descriptor};
use crate::track::{shi_tomasi, CornerParams, Pyramid};
use nalgebra::Point2;
use omniservo::{Camera, CameraModel};

/// How many times the corners a widened search asks for.
const WIDER: usize = 3;

/// The matched features, and the descriptors of both images' corners (what new features are
/// matched against later).
pub(super) struct FirstMatch {
    pub features: Vec<Feature>,
    pub target: Vec<Descriptor>,
    pub initial: Vec<Descriptor>,
}

impl FirstMatch {
    /// The first match `search` finds with `params`; searched again with [`WIDER`] times
    /// the corners when it finds fewer than `params.widen_below` features, and the one with
    /// more features kept.
    pub(super) fn widened(
        search: impl Fn(&FrontendParams) -> Self,
        params: &FrontendParams,
    ) -> Self {
        let first = search(params);
        if first.features.len() >= params.widen_below {
            return first;
        }
        let wider = FrontendParams {
            corners: CornerParams {
                max_corners: params.corners.max_corners.saturating_mul(WIDER),
                ..params.corners
            },
            ..params.clone()
        };
        let second = search(&wider);
        if second.features.len() > first.features.len() {
            second
        } else {
            first
        }
    }

    /// The first match of the pyramids `target` and `initial` with `params`' corners.
    pub(super) fn new(
        target: &Pyramid,
        initial: &Pyramid,
        camera: &Camera,
        valid: &Mask,
        params: &FrontendParams,
    ) -> Self {
        let centre = camera.principal_point();
        let describe_all = |p: &Pyramid| {
            let corners = shi_tomasi(&p.levels[0], &params.corners, |x, y| valid.get(x, y));
            describe(p, centre, &corners, &params.descriptor)
        };
        let (dt, di) = (describe_all(target), describe_all(initial));
        let mut matches = match_features(&di, &dt, &params.matching);
        let (lk, radius) = (&params.lk, params.match_radius);
        refine_matches(initial, target, centre, &mut matches, lk, radius);
        let rays = |p: &Point2<f64>| camera.unproject(p).map(|r| r.into_inner());
        let pairs: Vec<_> = matches
            .iter()
            .filter_map(|m| Some((m, rays(&m.pa)?, rays(&m.pb)?)))
            .collect();
        let (ra, rb): (Vec<_>, Vec<_>) = pairs.iter().map(|(_, a, b)| (*a, *b)).unzip();
        let keep = planar_motion(&ra, &rb, params.epipolar_threshold)
            .map_or_else(|| vec![false; pairs.len()], |g| g.inliers);
        let features = pairs
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|((m, _, _), _)| Feature {
                initial: m.pa,
                target: m.pb,
                refined: false,
            })
            .collect();
        Self {
            features,
            target: dt,
            initial: di,
        }
    }
}
