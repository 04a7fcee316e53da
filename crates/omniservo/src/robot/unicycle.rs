use crate::geometry::{Pose2, Velocity};

/// The unicycle kinematics (1): ẋ = −sin φ · v, ẏ = cos φ · v, φ̇ = ω.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unicycle;

impl Unicycle {
    /// The state derivative (ẋ, ẏ, φ̇) of eq. (1).
    pub fn rate(pose: &Pose2, u: Velocity) -> [f64; 3] {
        [-pose.phi.sin() * u.v, pose.phi.cos() * u.v, u.omega]
    }

    /// Exact zero-order-hold step of (1): the command is held for `dt` seconds and the arc is
    /// integrated in closed form (a straight segment when ω = 0), so any control period is exact.
    pub fn step(pose: &Pose2, u: Velocity, dt: f64) -> Pose2 {
        let half = 0.5 * u.omega * dt;
        let chord = u.v * dt * sinc(half);
        let mid = pose.phi + half;
        Pose2::new(
            pose.x - chord * mid.sin(),
            pose.y + chord * mid.cos(),
            pose.phi + u.omega * dt,
        )
    }
}

/// sin(a)/a, with its Taylor series near 0 where the quotient loses precision.
fn sinc(a: f64) -> f64 {
    if a.abs() < 1e-4 {
        1.0 - a * a / 6.0
    } else {
        a.sin() / a
    }
}
