use super::Saturation;
use crate::geometry::Velocity;

/// Applies a robot's command limits: |v|, |ω| bounds and, given the control period,
/// acceleration bounds relative to the previous command sent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CommandLimiter {
    limits: Saturation,
    last: Velocity,
}

impl CommandLimiter {
    pub fn new(limits: Saturation) -> Self {
        Self {
            limits,
            last: Velocity::ZERO,
        }
    }

    /// The command actually sent for `wanted`, `dt` seconds after the previous one.
    pub fn apply(&mut self, wanted: Velocity, dt: f64) -> Velocity {
        let l = &self.limits;
        let step = |want: f64, last: f64, rate: Option<f64>| match rate {
            Some(a) => want.clamp(last - a * dt, last + a * dt),
            None => want,
        };
        let ramped = Velocity::new(
            step(wanted.v, self.last.v, l.accel_max),
            step(wanted.omega, self.last.omega, l.alpha_max),
        );
        self.last = ramped.saturated(l.v_max, l.omega_max);
        self.last
    }
}
