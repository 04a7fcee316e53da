//! Measurement faults of the simulated robot — wrong correspondences, missing features and
//! frames, latency, a miscalibrated camera, a wrong φ1 — each off by default.

use omniservo::{Bearing, Camera};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Measurement faults of the simulated robot (each off by default). Pixel noise, control
/// period and command limits live with the other parameters (`sim.noise_px`, `sim.dt`,
/// `robot.limits`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// Fraction of all correspondences that are wrong, added to the true ones: spurious
    /// triplets that pair a real feature's current track with unrelated bearings in the
    /// initial and target images, for the whole run (see [`Spurious`]).
    pub outliers: f64,
    /// Fraction of the real features whose correspondence is wrong in one of the three views,
    /// for the whole run (see [`Mismatch`]): these replace true correspondences.
    pub mismatches: f64,
    /// Probability that a feature is missing from a current frame.
    pub dropout: f64,
    /// Probability that a whole frame never arrives.
    pub dropped_frames: f64,
    /// Age of the image the controller acts on, seconds (rounded to control periods).
    pub latency_s: f64,
    /// Error of the projection centre the robot uses to extract bearings, pixels (u, v).
    pub centre_error_px: [f64; 2],
    /// Relative error of the mirror parameter ξ the robot uses (0.1 = 10 % too large).
    pub xi_error: f64,
    /// Error of the initial heading φ1 given to the controller, degrees.
    pub phi1_error_deg: f64,
}

impl Default for Faults {
    fn default() -> Self {
        Self {
            outliers: 0.0,
            mismatches: 0.0,
            dropout: 0.0,
            dropped_frames: 0.0,
            latency_s: 0.0,
            centre_error_px: [0.0, 0.0],
            xi_error: 0.0,
            phi1_error_deg: 0.0,
        }
    }
}

impl Faults {
    /// The name of the first invalid field, if any.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let prob = |x: f64| (0.0..=1.0).contains(&x);
        let checks = [
            (
                "outliers",
                self.outliers,
                prob(self.outliers) && self.outliers < 1.0,
            ),
            (
                "dropout",
                self.dropout,
                prob(self.dropout) && self.dropout < 1.0,
            ),
            (
                "dropped_frames",
                self.dropped_frames,
                prob(self.dropped_frames) && self.dropped_frames < 1.0,
            ),
            (
                "latency_s",
                self.latency_s,
                self.latency_s.is_finite() && (0.0..=10.0).contains(&self.latency_s),
            ),
            (
                "centre_error_px",
                self.centre_error_px[0],
                self.centre_error_px.iter().all(|x| x.is_finite()),
            ),
            (
                "xi_error",
                self.xi_error,
                self.xi_error.is_finite() && self.xi_error > -1.0,
            ),
            (
                "phi1_error_deg",
                self.phi1_error_deg,
                self.phi1_error_deg.is_finite(),
            ),
        ];
        match checks.iter().find(|c| !c.2) {
            Some(&(name, value, _)) => Err((name, value)),
            None => Ok(()),
        }
    }

    /// The camera model the robot believes in: the true one with the centre and ξ errors
    /// (a ξ error on a model without ξ is refused by [`crate::Config::validate`], and left
    /// out here).
    pub fn believed_camera(&self, truth: &Camera) -> Camera {
        let [du, dv] = self.centre_error_px;
        let moved = truth.with_centre_offset(nalgebra::Vector2::new(du, dv));
        let xi = moved.xi().filter(|_| self.xi_error != 0.0);
        xi.and_then(|xi| moved.with_xi(xi * (1.0 + self.xi_error)))
            .unwrap_or(moved)
    }

    /// Draws the run's spurious correspondences: as many as make `outliers` of all of them.
    pub fn draw_spurious<R: Rng>(&self, features: usize, rng: &mut R) -> Vec<Spurious> {
        let f = self.outliers;
        let n = if f > 0.0 {
            (f / (1.0 - f) * features as f64).round() as usize
        } else {
            0
        };
        let angle = |rng: &mut R| {
            Bearing::new(rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
        };
        (0..n)
            .map(|_| Spurious {
                source: rng.random_range(0..features.max(1)),
                initial: angle(rng),
                target: angle(rng),
            })
            .collect()
    }

    /// Draws the run's wrong correspondences among the real features: a fraction
    /// `mismatches` of them, each with one view mismatched for the whole run.
    pub fn draw_mismatches<R: Rng>(&self, features: usize, rng: &mut R) -> Vec<Option<Mismatch>> {
        (0..features)
            .map(|_| {
                (self.mismatches > 0.0 && rng.random::<f64>() < self.mismatches).then(|| Mismatch {
                    view: rng.random_range(0..3),
                    other: rng.random_range(0..features.max(1)),
                    angle: Bearing::new(
                        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                    ),
                })
            })
            .collect()
    }
}

/// A wrong correspondence: in view `view` (0 initial, 1 current, 2 target) the feature is
/// matched to something else — in the frozen views a spurious bearing `angle`, in the current
/// view the track of another feature `other` (or `angle` when that one is not seen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mismatch {
    pub view: usize,
    pub other: usize,
    pub angle: Bearing,
}

/// A spurious correspondence: the current-view track of real feature `source` paired with
/// unrelated bearings in the (frozen) initial and target images.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spurious {
    pub source: usize,
    pub initial: Bearing,
    pub target: Bearing,
}
