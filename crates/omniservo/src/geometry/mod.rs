//! Planar poses and unicycle velocities: the vocabulary every later stage speaks.

mod angle;
mod pose;
mod velocity;

pub use angle::{angle_atan2, wrap_angle};
pub use pose::Pose2;
pub use velocity::Velocity;
