/// The desired output trajectory (17): ξᵈ(t) = ξ(0)/2 · (1 + cos(π t / τ)) for t ≤ τ, then 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CosineReference {
    pub initial: f64,
    pub tau: f64,
}

impl CosineReference {
    /// ξᵈ(t), eq. (17).
    pub fn value(&self, t: f64) -> f64 {
        if t <= self.tau {
            0.5 * self.initial * (1.0 + (std::f64::consts::PI * t / self.tau).cos())
        } else {
            0.0
        }
    }

    /// dξᵈ/dt, the known disturbance of (9).
    pub fn rate(&self, t: f64) -> f64 {
        if t <= self.tau {
            let w = std::f64::consts::PI / self.tau;
            -0.5 * self.initial * w * (w * t).sin()
        } else {
            0.0
        }
    }
}
