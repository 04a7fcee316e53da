//! The robot end of the pipeline: the unicycle kinematics (1).

mod unicycle;

pub use unicycle::Unicycle;
