/// A unicycle command (v, ω) of the kinematics (1): forward speed in m/s, turn rate in rad/s
/// (positive counter-clockwise).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Velocity {
    pub v: f64,
    pub omega: f64,
}

impl Velocity {
    pub const ZERO: Velocity = Velocity { v: 0.0, omega: 0.0 };

    pub const fn new(v: f64, omega: f64) -> Self {
        Self { v, omega }
    }

    /// Clamps each component to its symmetric limit; `None` leaves a component free.
    pub fn saturated(self, v_max: Option<f64>, omega_max: Option<f64>) -> Self {
        let clamp = |x: f64, lim: Option<f64>| match lim {
            Some(l) => x.clamp(-l, l),
            None => x,
        };
        Self::new(clamp(self.v, v_max), clamp(self.omega, omega_max))
    }

    pub fn is_finite(&self) -> bool {
        self.v.is_finite() && self.omega.is_finite()
    }
}
