//! Central camera models: pixel ↔ unit ray in the robot frame.
//!
//! The camera looks up, its optical axis on the robot's rotation axis. Rays are expressed in
//! the robot frame (x right, y forward, z up); a model owns any mirroring or rotation between
//! its image axes and the robot axes, so nothing downstream knows about it.

mod batch;
mod preset;
mod unified;

pub use preset::CameraPreset;
pub use unified::{Distortion, ImageAxes, Projector, UnifiedCamera};

use nalgebra::{Point2, Unit, Vector3};

/// A central camera: the two maps between pixels and rays.
pub trait CameraModel {
    /// The pixel (top-left pixel centre at (0, 0)) where a point seen from the camera centre
    /// at `p` (robot frame, metres) lands, or `None` when it is outside the field of view or
    /// the image.
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>>;

    /// The unit ray (robot frame) through a pixel, or `None` outside the valid image region.
    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>>;
}
