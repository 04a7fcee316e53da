//! # omniservo — visual servoing from omnidirectional bearings
//!
//! The method of Becerra, López-Nicolás & Sagüés, "Omnidirectional visual control of mobile
//! robots based on the 1D trifocal tensor" (RAS 2010), as a pure library: no files, no
//! threads, no clock. A robot depends on this crate alone.
//!
//! The 1D trifocal tensor from the bearings of eight features seen from three poses, checked
//! against the tensor of eq. (3), then the outputs ξ1, ξ2 of eq. (8) that the law drives to
//! zero:
//!
//! ```
//! use nalgebra::Point2;
//! use omniservo::{Bearing, BearingTriplet, Estimator, Pose2, Tensor1D};
//!
//! let initial = Pose2::from_degrees(5.0, -5.0, 45.0); // camera 1, where the robot started
//! let current = Pose2::from_degrees(3.0, -3.5, 30.0); // camera 2, where it is now
//! let target = Pose2::ORIGIN; // camera 3, where the target image was taken
//! let walls = [(-12.0, 3.0), (-12.0, -9.0), (12.0, -2.0), (12.0, -15.0),
//!              (4.0, 8.0), (-6.0, 8.0), (2.0, -22.0), (-9.0, -22.0)];
//! let triplets: Vec<BearingTriplet> = walls
//!     .iter()
//!     .map(|&(x, y)| {
//!         let p = Point2::new(x, y);
//!         BearingTriplet::new(
//!             Bearing::of_point(&initial, &p),
//!             Bearing::of_point(&current, &p),
//!             Bearing::of_point(&target, &p),
//!         )
//!     })
//!     .collect();
//!
//! let estimate = Estimator::Calibrated.estimate(&triplets)?;
//! let truth = Tensor1D::from_poses(&initial, &current);
//! assert!(estimate.tensor.projective_distance(&truth) < 1e-9);
//! let [xi1, xi2] = estimate.tensor.normalized()?.outputs();
//! assert!(xi1.abs() > 0.01 && xi2.abs() > 0.01); // not at the target yet
//! # Ok::<(), omniservo::TensorError>(())
//! ```
//!
//! The modules follow the data, each depending only on those before it:
//!
//! `geometry` → `camera` → `bearing` → `tensor` → `observation` (what a frame gives a law)
//! → `robot` (the unicycle) → `localize` (where the robot is, from its frames and its
//! commands) → `control` (the laws, the fail-safe, the servo) → `run` (the robot side of the
//! loop as one object, from a frame to the command for the wheels); `param` is the check
//! every parameter struct shares.
//!
//! Conventions (fixed once, here): the target camera C3 is the world origin; a robot pose is
//! `(x, y, φ)` with x to the right, y forward, φ counter-clockwise seen from above; a bearing
//! is measured from the robot's forward axis, positive toward its right (clockwise).

pub mod bearing;
pub mod camera;
pub mod control;
pub mod geometry;
pub mod localize;
pub mod observation;
pub mod param;
pub mod robot;
pub mod route;
pub mod run;
pub mod tensor;

pub use bearing::{Bearing, BearingTriplet};
pub use camera::{
    Camera, CameraModel, CameraPreset, DoubleSphereCamera, EucmCamera, KannalaBrandtCamera,
    ScaramuzzaCamera, UnifiedCamera,
};
pub use control::{
    ControlError, ControlOutput, Controller, LawParams, Mode, Saturation, StopRule, TwoStepLaw,
};
pub use geometry::{Pose2, Velocity};
pub use robot::Unicycle;
pub use tensor::{
    Conditioning, Estimate, Estimator, RobustParams, Tensor1D, TensorError, WarmStart,
};
