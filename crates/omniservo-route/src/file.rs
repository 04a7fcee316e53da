use nalgebra::Point2;
use omniservo::Pose2;
use omniservo_calib::CameraConfig;
use serde::{Deserialize, Serialize};

/// The route directory's version this build writes and reads.
pub const ROUTE_VERSION: u32 = 1;

/// `route.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteFile {
    pub version: u32,
    /// The camera the key images were taken with.
    pub camera: CameraConfig,
    /// Where it was taught: a world file's name (the simulator) or a source's.
    #[serde(default)]
    pub source: String,
    /// The taught drive's camera period and cruise speed.
    pub period_s: f64,
    pub speed: f64,
    /// The taught path's length, metres, and its turns (heading changes past 30°).
    pub length_m: f64,
    pub turns: usize,
    /// The rule that chose the key images, as a person reads it.
    pub key_rule: String,
    pub key_images: Vec<KeyImage>,
    pub legs: Vec<Leg>,
}

/// One key image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeyImage {
    pub index: usize,
    /// Its file in the route directory.
    pub image: String,
    /// Where the taught odometry put the robot, the route's frame.
    pub pose: Pose2,
    /// Its distance along the taught path, metres.
    pub distance_m: f64,
    /// When it was taken, seconds from the start of the drive.
    pub t: f64,
}

/// One leg between two neighbouring key images.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Leg {
    pub from: usize,
    pub to: usize,
    /// The odometry's distance between the two key images, metres: the scale.
    pub scale_m: f64,
    /// Its features' file, and how many it holds.
    pub features_file: String,
    pub features: usize,
}

/// A feature tracked from the leg's first key image to its second: its pixel in each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegFeature {
    pub from: Point2<f64>,
    pub to: Point2<f64>,
}
