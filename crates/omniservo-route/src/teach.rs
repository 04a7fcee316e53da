//! Teaching a route from a drive: every frame with its odometry pose; key images chosen as
//! the drive goes (docs/teach-repeat.md, "Key images"), each leg's features tracked from
//! one key image to the next. The same object for the simulator, the node and a replay.

use crate::mask::{check_size, Mask};
use crate::{KeyImage, Leg, LegFeature, Route, RouteFile, ROUTE_VERSION};
use image::GrayImage;
use nalgebra::Point2;
use omniservo::geometry::wrap_angle;
use omniservo::observation::FrontendError;
use omniservo::{Camera, Pose2};
use omniservo_calib::CameraConfig;
use omniservo_vision::track::{shi_tomasi, CornerParams, LkParams, Pyramid, SequenceTracker};

/// The rule that chooses key images, and the tracker's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeachParams {
    /// A key image at least every this many metres driven.
    pub key_distance_m: f64,
    /// ... and whenever the heading has turned this much since the last, radians.
    pub key_turn_rad: f64,
    /// ... and whenever fewer than this share of the last key image's features are still
    /// tracked.
    pub min_shared: f64,
    pub corners: CornerParams,
    pub lk: LkParams,
}

impl Default for TeachParams {
    fn default() -> Self {
        Self {
            key_distance_m: 1.0,
            key_turn_rad: 25f64.to_radians(),
            min_shared: 0.5,
            corners: CornerParams {
                max_corners: 300,
                quality: 0.02,
                min_distance: 10.0,
                half_window: 2,
            },
            lk: LkParams::default(),
        }
    }
}

impl TeachParams {
    /// The rule as `route.json` states it.
    pub fn rule(&self) -> String {
        format!(
            "a key image every {} m, every {:.0}° of turn, and whenever under {:.0} % of the last one's features are still tracked; the first and last frames",
            self.key_distance_m,
            self.key_turn_rad.to_degrees(),
            100.0 * self.min_shared
        )
    }
}

/// Why a drive taught no route.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TeachError {
    #[error(transparent)]
    Frame(#[from] FrontendError),
    #[error("a frame's odometry pose is not finite")]
    Pose,
    #[error("the drive gave {0} key image(s): a route needs two, so drive farther")]
    TooShort(usize),
    #[error(transparent)]
    Path(#[from] omniservo::route::RouteError),
}

/// The last key image and the features tracked from it.
#[derive(Debug, Clone)]
struct Open {
    tracker: SequenceTracker,
    pixels: Vec<Point2<f64>>,
    pose: Pose2,
    s: f64,
}

/// A route being taught; see the module documentation.
#[derive(Debug, Clone)]
pub struct Teacher {
    params: TeachParams,
    camera: Camera,
    camera_config: CameraConfig,
    mask: Mask,
    open: Option<Open>,
    route: Route,
    s: f64,
    last: Option<(f64, Pose2, GrayImage)>,
    /// Whether the last frame given was taken as a key image.
    last_was_key: bool,
}

impl Teacher {
    pub fn new(camera_config: CameraConfig, params: TeachParams) -> Self {
        let camera = camera_config.camera();
        let mask = Mask::new(&camera, params.lk.half_window as f64 + 4.0);
        Self {
            route: Route {
                file: RouteFile {
                    version: ROUTE_VERSION,
                    camera: camera_config.clone(),
                    source: String::new(),
                    period_s: 0.0,
                    speed: 0.0,
                    length_m: 0.0,
                    turns: 0,
                    key_rule: params.rule(),
                    key_images: Vec::new(),
                    legs: Vec::new(),
                },
                key_images: Vec::new(),
                legs: Vec::new(),
                odometry: Vec::new(),
                taught: None,
            },
            params,
            camera,
            camera_config,
            mask,
            open: None,
            s: 0.0,
            last: None,
            last_was_key: false,
        }
    }

    /// Key images taken so far.
    pub fn keys(&self) -> usize {
        self.route.key_images.len()
    }

    /// Features of the last key image still tracked.
    pub fn tracked(&self) -> usize {
        self.open
            .as_ref()
            .map_or(0, |o| o.tracker.current.iter().flatten().count())
    }

    /// A frame of the drive at `t` with the odometry's pose; returns whether it became a
    /// key image.
    pub fn frame(&mut self, t: f64, image: &GrayImage, pose: Pose2) -> Result<bool, TeachError> {
        check_size(&self.camera, image)?;
        if !pose.is_finite() {
            return Err(TeachError::Pose);
        }
        if let Some((_, last, _)) = &self.last {
            self.s += (pose.position() - last.position()).norm();
        }
        self.route.odometry.push((t, pose));
        self.last = Some((t, pose, image.clone()));
        let key = match &mut self.open {
            None => true,
            Some(open) => {
                open.tracker.push(image);
                let alive = open.tracker.current.iter().flatten().count();
                let p = &self.params;
                self.s - open.s >= p.key_distance_m
                    || wrap_angle(pose.phi - open.pose.phi).abs() >= p.key_turn_rad
                    || (alive as f64) < p.min_shared * open.pixels.len() as f64
            }
        };
        if key {
            self.take_key(t, image, pose);
        }
        self.last_was_key = key;
        Ok(key)
    }

    /// Closes the leg from the last key image here, and opens the next one.
    fn take_key(&mut self, t: f64, image: &GrayImage, pose: Pose2) {
        let index = self.route.key_images.len();
        if let Some(open) = self.open.take() {
            let features: Vec<LegFeature> = (open.pixels.iter().zip(&open.tracker.current))
                .filter_map(|(from, to)| {
                    Some(LegFeature {
                        from: *from,
                        to: (*to)?,
                    })
                })
                .collect();
            self.route.file.legs.push(Leg {
                from: index - 1,
                to: index,
                scale_m: (pose.position() - open.pose.position()).norm(),
                features_file: format!("leg_{:03}.csv", index - 1),
                features: features.len(),
            });
            self.route.legs.push(features);
        }
        self.route.file.key_images.push(KeyImage {
            index,
            image: format!("key_{index:03}.png"),
            pose,
            distance_m: self.s,
            t,
        });
        self.route.key_images.push(image.clone());
        let pyramid = Pyramid::new(image, self.params.lk.levels);
        let mask = &self.mask;
        let pixels = shi_tomasi(&pyramid.levels[0], &self.params.corners, |x, y| {
            mask.get(x, y)
        });
        self.open = Some(Open {
            tracker: SequenceTracker::new(image, &pixels, self.params.lk),
            pixels,
            pose,
            s: self.s,
        });
    }

    /// The route: the last frame becomes the last key image.
    pub fn finish(mut self, source: &str, period_s: f64, speed: f64) -> Result<Route, TeachError> {
        if !self.last_was_key {
            if let Some((t, pose, image)) = self.last.take() {
                self.take_key(t, &image, pose);
            }
        }
        let n = self.route.key_images.len();
        if n < 2 {
            return Err(TeachError::TooShort(n));
        }
        let poses: Vec<Pose2> = self.route.odometry.iter().map(|(_, p)| *p).collect();
        let path = omniservo::route::TaughtPath::new(&poses)?;
        let file = &mut self.route.file;
        file.camera = self.camera_config;
        file.source = source.into();
        file.period_s = period_s;
        file.speed = speed;
        file.length_m = path.length();
        file.turns = turns(&poses);
        Ok(self.route)
    }
}

/// Turns of the path: heading changes past 30° between straight stretches (half a metre
/// whose heading changes by under 2°).
pub fn turns(poses: &[Pose2]) -> usize {
    let mut samples = Vec::new();
    let (mut run, mut last) = (0.0, None::<Pose2>);
    for p in poses {
        run += last.map_or(0.0, |l| (p.position() - l.position()).norm());
        last = Some(*p);
        if samples.is_empty() || run >= 0.5 {
            samples.push(p.phi);
            run = 0.0;
        }
    }
    let mut count = 0;
    let mut straight: Option<f64> = None;
    for w in samples.windows(2) {
        if wrap_angle(w[1] - w[0]).abs() >= 2f64.to_radians() {
            continue;
        }
        match straight {
            Some(h) if wrap_angle(w[1] - h).abs() > 30f64.to_radians() => {
                count += 1;
                straight = Some(w[1]);
            }
            None => straight = Some(w[1]),
            _ => {}
        }
    }
    count
}
