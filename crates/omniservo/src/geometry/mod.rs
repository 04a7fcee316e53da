//! Planar poses and unicycle velocities: the vocabulary every later stage speaks.

mod pose;
mod velocity;

pub use pose::Pose2;
pub use velocity::Velocity;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r - two_pi
    } else {
        r
    }
}
