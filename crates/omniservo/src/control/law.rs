use super::{
    tensor_of, ControlError, ControlOutput, Controller, CosineReference, Diagnostics, LawParams,
    Mode, Observation, StopRule,
};
use crate::geometry::Velocity;
use crate::tensor::Tensor1D;
use nalgebra::{Matrix2, Vector2};

/// The paper's two-step law: position by sliding-mode tracking of ξ1, ξ2 (eqs. (15), (16),
/// switched by (20) and latched), then orientation by (18), with docs/method.md's corrections.
#[derive(Debug, Clone)]
pub struct TwoStepLaw {
    params: LawParams,
    references: Option<[CosineReference; 2]>,
    switched: bool,
    done: bool,
}

/// |T112| (normalized; −1 at the target) below which (18) is refused.
const MIN_T112: f64 = 1e-6;

/// sign() with sign(0) = 0, as in sliding-mode control.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// sat(x) = x clamped to [−1, 1]: sign with a linear layer of width 1 around 0.
fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

impl TwoStepLaw {
    /// The switching function of (15) and (16): sign(s), or sat(s/ε) inside a boundary
    /// layer of width ε.
    fn switch(&self, s: f64) -> f64 {
        match self.params.boundary_layer {
            None => sign(s),
            Some(eps) => sat(s / eps),
        }
    }

    pub fn new(params: LawParams) -> Self {
        Self {
            params,
            references: None,
            switched: false,
            done: false,
        }
    }

    pub fn params(&self) -> &LawParams {
        &self.params
    }

    /// The decoupling matrix of the error system (9), with the sign of row 2 corrected and
    /// the calibration identities T122 − T111 = −ξ2, T222 − T211 = ξ1 (docs/method.md).
    pub fn decoupling_matrix(&self, outputs: [f64; 2]) -> Matrix2<f64> {
        let (s1, c1) = self.params.phi1.sin_cos();
        let tn = self.params.target_distance;
        Matrix2::new(-c1 / tn, -outputs[1], s1 / tn, outputs[0])
    }

    /// det M with T_N = 1: sin φ1·ξ2 − cos φ1·ξ1, the quantity tested by (20).
    pub fn scale_free_det(&self, outputs: [f64; 2]) -> f64 {
        let (s1, c1) = self.params.phi1.sin_cos();
        s1 * outputs[1] - c1 * outputs[0]
    }

    /// Decoupling-based law (15): u = M⁻¹ (ξ̇ᵈ − kˢᵐ sign(s) − k s) (sign: see `switch`).
    fn decoupling(&self, outputs: [f64; 2], s: [f64; 2], rate: [f64; 2]) -> Velocity {
        let p = &self.params;
        let u = Vector2::new(
            rate[0] - p.k1_sm * self.switch(s[0]) - p.k1 * s[0],
            rate[1] - p.k2_sm * self.switch(s[1]) - p.k2 * s[1],
        );
        // (20) keeps |det| ≥ T_h / T_N here, so the solve cannot fail; guard anyway.
        match self.decoupling_matrix(outputs).lu().solve(&u) {
            Some(x) => Velocity::new(x[0], x[1]),
            None => self.bounded(outputs, s),
        }
    }

    /// Bounded law (16): v = M sign(s1), ω = −N sign(s2 g(T)), g(T) = T222 − T211 = ξ1.
    fn bounded(&self, outputs: [f64; 2], s: [f64; 2]) -> Velocity {
        Velocity::new(
            self.params.m_gain * self.switch(s[0]),
            // sign(s2 g) = sign(s2) sign(g): the layer is on s2 alone (s2 g is of second order
            // near the target, where g = ξ1 → 0, and a layer on it would switch ω off).
            -self.params.n_gain * self.switch(s[1]) * sign(outputs[0]),
        )
    }

    /// Orientation step (18): ω = k_ω T122 / T112, keeping v_b of (16).
    fn orientation(&self, tensor: &Tensor1D, s: [f64; 2]) -> Result<Velocity, ControlError> {
        let t112 = tensor.t112();
        if t112.abs() < MIN_T112 {
            return Err(ControlError::NearZeroT112 { value: t112 });
        }
        Ok(Velocity::new(
            self.params.m_gain * self.switch(s[0]),
            self.params.k_omega * tensor.t122() / t112,
        ))
    }

    fn stop_reached(&self, t: f64, tensor: &Tensor1D) -> bool {
        let tau = self.params.tau;
        match self.params.stop {
            StopRule::Duration { seconds } => t > tau + seconds,
            StopRule::T122Below { threshold, seconds } => {
                t > tau && (tensor.t122().abs() < threshold || t > tau + seconds)
            }
        }
    }

    fn mode_at(&mut self, t: f64, det: f64, tensor: &Tensor1D) -> Mode {
        if self.done || self.stop_reached(t, tensor) {
            self.done = true;
            Mode::Done
        } else if t > self.params.tau {
            Mode::Orientation
        } else {
            // (20), latched: once bounded, stay bounded for the rest of step 1.
            self.switched |= det.abs() < self.params.threshold;
            if self.switched {
                Mode::Bounded
            } else {
                Mode::Decoupling
            }
        }
    }
}

impl Controller for TwoStepLaw {
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        let initial = tensor_of(initial)?;
        if !initial.is_finite() {
            return Err(ControlError::NonFiniteTensor);
        }
        let xi = initial.outputs();
        let tau = self.params.tau;
        self.references = Some(xi.map(|x| CosineReference { initial: x, tau }));
        self.switched = false;
        self.done = false;
        Ok(())
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        let tensor = &tensor_of(frame)?;
        let refs = self.references.ok_or(ControlError::NotStarted)?;
        if !tensor.is_finite() {
            return Err(ControlError::NonFiniteTensor);
        }
        let outputs = tensor.outputs();
        let references = refs.map(|r| r.value(t));
        let rate = refs.map(|r| r.rate(t));
        let s = [outputs[0] - references[0], outputs[1] - references[1]];
        let det = self.scale_free_det(outputs);
        let mode = self.mode_at(t, det, tensor);
        let command = match mode {
            Mode::Decoupling => self.decoupling(outputs, s, rate),
            Mode::Bounded => self.bounded(outputs, s),
            Mode::Orientation => self.orientation(tensor, s)?,
            _ => Velocity::ZERO,
        };
        Ok(ControlOutput {
            command,
            mode,
            diagnostics: Diagnostics::Paper {
                outputs,
                references,
                det,
            },
        })
    }

    fn horizon_s(&self) -> f64 {
        self.params.tau + self.params.stop.max_seconds()
    }
}
