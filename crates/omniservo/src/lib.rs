//! # omniservo — visual servoing from omnidirectional bearings
//!
//! The method of Becerra, López-Nicolás & Sagüés, "Omnidirectional visual control of mobile
//! robots based on the 1D trifocal tensor" (RAS 2010), as a pure library: no files, no
//! threads, no clock. A robot depends on this crate alone.
//!
//! The modules follow the data, each depending only on those before it:
//!
//! `geometry` → `camera` → `bearing` → `tensor` → `control` → `robot`
//!
//! Conventions (fixed once, here): the target camera C3 is the world origin; a robot pose is
//! `(x, y, φ)` with x to the right, y forward, φ counter-clockwise seen from above; a bearing
//! is measured from the robot's forward axis, positive toward its right (clockwise).

pub mod bearing;
pub mod camera;
pub mod control;
pub mod geometry;
pub mod robot;
pub mod tensor;

pub use bearing::{Bearing, BearingTriplet};
pub use camera::{CameraModel, CameraPreset, UnifiedCamera};
pub use control::{
    ControlError, ControlOutput, Controller, LawParams, Mode, Saturation, StopRule, TwoStepLaw,
};
pub use geometry::{Pose2, Velocity};
pub use robot::Unicycle;
pub use tensor::{Conditioning, Estimate, Estimator, RobustParams, Tensor1D, TensorError};
