//! What the simulated camera sees: the scene points projected through the true camera, with
//! pixel noise, and read back into bearings through the camera the robot believes in.

use crate::faults::{Mismatch, Spurious};
use crate::scene::Scene;
use nalgebra::{Point2, Vector2, Vector3};
use omniservo::bearing::{CentreSensitivity, TripletSensitivity};
use omniservo::camera::Projector;
use omniservo::{Bearing, BearingTriplet, Camera, Pose2};
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// What one image shows: per scene point, its (noisy) pixel and bearing, or `None` when the
/// point is outside the field of view or the image.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    pub pixels: Vec<Option<Point2<f64>>>,
    pub bearings: Vec<Option<Bearing>>,
}

impl View {
    pub fn visible(&self) -> usize {
        self.bearings.iter().flatten().count()
    }
}

/// Projection of the scene through the camera at a robot pose, with Gaussian pixel noise drawn
/// afresh per image and per coordinate; bearings come back from the noisy pixels through the
/// camera model the robot believes in (`extraction`, which may be miscalibrated).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementModel {
    pub camera: Camera,
    pub extraction: Camera,
    /// Probability that a feature is missing from a view (0 for the frozen views).
    pub dropout: f64,
    /// Camera centre above the floor, metres.
    pub camera_height: f64,
    /// Standard deviation of the pixel noise, per coordinate.
    pub noise_px: f64,
    /// How much of each feature's noise stays from one view of an [`Eye`] to the next: 0 is
    /// white noise, a = exp(−dt/τ) a tracker's error that drifts with correlation time τ
    /// (a first-order Gauss–Markov process of the same spread, docs/peers.md).
    pub noise_memory: f64,
}

impl MeasurementModel {
    /// A scene point in the robot frame (x right, y forward, z up from the camera centre).
    pub fn to_camera(&self, pose: &Pose2, p: &nalgebra::Point3<f64>) -> Vector3<f64> {
        self.camera_point(pose, pose.axes(), p)
    }

    /// [`Self::to_camera`] with the pose's axes given (computed once per view).
    fn camera_point(
        &self,
        pose: &Pose2,
        (right, forward): (Vector2<f64>, Vector2<f64>),
        p: &nalgebra::Point3<f64>,
    ) -> Vector3<f64> {
        let d = Point2::new(p.x, p.y) - pose.position();
        Vector3::new(d.dot(&right), d.dot(&forward), p.z - self.camera_height)
    }

    /// The view from `pose`.
    pub fn observe<R: Rng>(&self, pose: &Pose2, scene: &Scene, rng: &mut R) -> View {
        let mut view = View {
            pixels: Vec::new(),
            bearings: Vec::new(),
        };
        self.observe_into(&mut self.eye(), pose, scene, rng, &mut view);
        view
    }

    /// The model's cameras ready to observe (see [`Eye`]).
    pub fn eye(&self) -> Eye {
        Eye {
            camera: self.camera.projector(),
            extraction: self.extraction.projector(),
            local: Vec::new(),
            shifted: Vec::new(),
            drift: Vec::new(),
        }
    }

    /// Each pixel's sensitivity to the centre of the camera the robot believes in, for a
    /// view through `eye` (this model's), into `out`.
    pub fn sensitivities(
        &self,
        eye: &mut Eye,
        view: &View,
        out: &mut Vec<Option<CentreSensitivity>>,
    ) {
        CentreSensitivity::of_pixels(&eye.extraction, &view.pixels, out, &mut eye.shifted);
    }

    /// [`Self::observe`] into `view`, through `eye` (this model's, from [`Self::eye`]): the
    /// closed loop observes every period and keeps its buffers.
    pub fn observe_into<R: Rng>(
        &self,
        eye: &mut Eye,
        pose: &Pose2,
        scene: &Scene,
        rng: &mut R,
        view: &mut View,
    ) {
        let noise = Normal::new(0.0, self.noise_px.max(0.0)).ok();
        let axes = pose.axes();
        // Each stage over all points (the camera's in lanes of four): short iterations let
        // the processor overlap several points' square roots and divisions.
        let Eye {
            camera,
            extraction,
            local,
            ..
        } = eye;
        local.clear();
        local.extend(
            scene
                .points
                .iter()
                .map(|p| self.camera_point(pose, axes, p)),
        );
        let View { pixels, bearings } = view;
        camera.project_all(local, pixels);
        // A projected pixel is on the image; a noisy one may have left it.
        if let Some(n) = noise.filter(|_| self.noise_px > 0.0 && self.noise_memory > 0.0) {
            let a = self.noise_memory;
            let fresh = (1.0 - a * a).max(0.0).sqrt();
            let drift = &mut eye.drift;
            if drift.len() != pixels.len() {
                drift.clear();
                drift.extend((0..pixels.len()).map(|_| Vector2::new(n.sample(rng), n.sample(rng))));
            } else {
                for d in drift.iter_mut() {
                    *d = *d * a + Vector2::new(n.sample(rng), n.sample(rng)) * fresh;
                }
            }
            for (pixel, d) in pixels.iter_mut().zip(drift.iter()) {
                *pixel = pixel.and_then(|px| {
                    let px = px + d;
                    self.camera.in_image(&px).then_some(px)
                });
            }
        } else if let Some(n) = noise.filter(|_| self.noise_px > 0.0) {
            for pixel in pixels.iter_mut() {
                *pixel = pixel.and_then(|px| {
                    let px = Point2::new(px.x + n.sample(rng), px.y + n.sample(rng));
                    self.camera.in_image(&px).then_some(px)
                });
            }
        }
        if self.dropout > 0.0 {
            for pixel in pixels.iter_mut().filter(|p| p.is_some()) {
                if rng.random::<f64>() < self.dropout {
                    *pixel = None;
                }
            }
        }
        Bearing::from_pixels(extraction, pixels, bearings);
    }
}

/// A [`MeasurementModel`]'s cameras ready to map points (building a projector takes two
/// sines: a twentieth of a period when done per view) and its buffer of the points in the
/// robot frame. Valid while the model's cameras stay as they were.
#[derive(Debug, Clone)]
pub struct Eye {
    camera: Projector,
    extraction: Projector,
    local: Vec<Vector3<f64>>,
    shifted: Vec<Option<Point2<f64>>>,
    /// Each feature's noise in the last view, when it drifts (see
    /// [`MeasurementModel::noise_memory`]).
    drift: Vec<Vector2<f64>>,
}

/// The sensitivities to the centre of each correspondence of `found` (ids index the views'
/// per-feature sensitivities; a spurious one, past them, has none), into `out`.
pub fn triplet_sensitivities(
    views: [&[Option<CentreSensitivity>]; 3],
    found: &[(usize, BearingTriplet)],
    out: &mut Vec<TripletSensitivity>,
) {
    let of = |v: &[Option<CentreSensitivity>], id: usize| {
        v.get(id).copied().flatten().unwrap_or_default()
    };
    out.clear();
    out.extend(found.iter().map(|&(id, _)| TripletSensitivity {
        initial: of(views[0], id),
        current: of(views[1], id),
        target: of(views[2], id),
    }));
}

/// The correspondences of the three views: the points seen in all of them, in scene order.
pub fn triplets(initial: &View, current: &View, target: &View) -> Vec<BearingTriplet> {
    triplets_with(initial, current, target, &[])
}

/// [`triplets`] where some features are mismatched (`mismatches[i]` for feature i).
pub fn triplets_with(
    initial: &View,
    current: &View,
    target: &View,
    mismatches: &[Option<Mismatch>],
) -> Vec<BearingTriplet> {
    identified_triplets(initial, current, target, mismatches)
        .into_iter()
        .map(|(_, t)| t)
        .collect()
}

/// Spurious correspondences seen in this frame (their source feature is tracked), with ids
/// after the real features'.
pub fn spurious_triplets(current: &View, spurious: &[Spurious]) -> Vec<(usize, BearingTriplet)> {
    let base = current.bearings.len();
    spurious
        .iter()
        .enumerate()
        .filter_map(|(k, s)| {
            let v = current.bearings.get(s.source).copied().flatten()?;
            Some((base + k, BearingTriplet::new(s.initial, v, s.target)))
        })
        .collect()
}

/// [`triplets_with`], each with the id of its feature (as a tracker would know it).
pub fn identified_triplets(
    initial: &View,
    current: &View,
    target: &View,
    mismatches: &[Option<Mismatch>],
) -> Vec<(usize, BearingTriplet)> {
    let mut found = Vec::with_capacity(initial.bearings.len());
    identified_triplets_into(initial, current, target, mismatches, &mut found);
    found
}

/// [`identified_triplets`] appended to `found`.
pub(crate) fn identified_triplets_into(
    initial: &View,
    current: &View,
    target: &View,
    mismatches: &[Option<Mismatch>],
    found: &mut Vec<(usize, BearingTriplet)>,
) {
    let views = initial
        .bearings
        .iter()
        .zip(&current.bearings)
        .zip(&target.bearings);
    for (i, ((u, v), w)) in views.enumerate() {
        let (Some(mut u), Some(mut v), Some(mut w)) = (*u, *v, *w) else {
            continue;
        };
        if let Some(m) = mismatches.get(i).copied().flatten() {
            match m.view {
                0 => u = m.angle,
                1 => {
                    v = current
                        .bearings
                        .get(m.other)
                        .copied()
                        .flatten()
                        .unwrap_or(m.angle)
                }
                _ => w = m.angle,
            }
        }
        found.push((i, BearingTriplet::new(u, v, w)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Room;
    use omniservo::CameraPreset;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn model(dropout: f64) -> MeasurementModel {
        let camera: omniservo::Camera = CameraPreset::Hyper.camera().into();
        MeasurementModel {
            camera: camera.clone(),
            extraction: camera,
            dropout,
            camera_height: 1.0,
            noise_px: 0.0,
            noise_memory: 0.0,
        }
    }

    /// Dropout removes each seen feature with its probability, independently per view; the
    /// features left are those seen without it, unchanged.
    #[test]
    fn dropout_removes_that_fraction_of_the_features_seen() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let scene = Scene::on_walls(&Room::default(), 60, &mut rng);
        let pose = Pose2::new(1.0, -6.0, 0.3);
        let full = model(0.0).observe(&pose, &scene, &mut rng);
        let (p, frames) = (0.25, 400);
        let (mut kept, mut seen) = (0, 0);
        for _ in 0..frames {
            let v = model(p).observe(&pose, &scene, &mut rng);
            for (b, all) in v.bearings.iter().zip(&full.bearings) {
                match (b, all) {
                    (Some(b), Some(a)) => {
                        assert_eq!(b, a);
                        kept += 1;
                    }
                    (Some(_), None) => panic!("a feature out of view was seen"),
                    _ => {}
                }
            }
            seen += full.visible();
            assert_eq!(v.pixels.iter().flatten().count(), v.visible());
        }
        let rate = 1.0 - f64::from(kept) / seen as f64;
        // Binomial over ~17 000 features: σ ≈ 0.0033.
        assert!((rate - p).abs() < 0.015, "dropout rate {rate}");
    }

    /// Drifting noise keeps its spread and has the memory asked of it from one view to the
    /// next, per feature (lag-1 autocorrelation a); white noise has none.
    #[test]
    fn drifting_noise_has_its_spread_and_memory() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let scene = Scene::on_walls(&Room::default(), 40, &mut rng);
        let pose = Pose2::new(1.0, -6.0, 0.3);
        let exact = model(0.0).observe(&pose, &scene, &mut rng);
        for memory in [0.0, 0.9] {
            let m = MeasurementModel {
                noise_px: 0.5,
                noise_memory: memory,
                ..model(0.0)
            };
            let (mut eye, mut view) = (m.eye(), m.observe(&pose, &scene, &mut rng));
            let mut last: Vec<Option<f64>> = vec![None; scene.points.len()];
            let (mut sq, mut lag, mut n) = (0.0, 0.0, 0usize);
            for _ in 0..2000 {
                m.observe_into(&mut eye, &pose, &scene, &mut rng, &mut view);
                for (i, (p, e)) in view.pixels.iter().zip(&exact.pixels).enumerate() {
                    let (Some(p), Some(e)) = (p, e) else { continue };
                    let du = p.x - e.x;
                    if let Some(prev) = last[i] {
                        sq += du * du;
                        lag += du * prev;
                        n += 1;
                    }
                    last[i] = Some(du);
                }
            }
            let var = sq / n as f64;
            let rho = lag / sq;
            assert!(
                (var.sqrt() - 0.5).abs() < 0.03,
                "memory {memory}: σ {}",
                var.sqrt()
            );
            assert!((rho - memory).abs() < 0.03, "memory {memory}: lag-1 {rho}");
        }
    }
}
