//! Planar poses and unicycle velocities: the vocabulary every later stage speaks.

mod angle;
pub(crate) mod lanes;
mod pose;
mod velocity;

pub use angle::{angle_atan2, wrap_angle};
pub use pose::Pose2;
pub use velocity::Velocity;
