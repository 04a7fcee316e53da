use super::normal::Warm;
use super::{calibrated, linear, Tensor1D, TensorError};
use crate::bearing::BearingTriplet;

/// How well the trifocal system pins down its solution. A well-posed estimate has
/// `smallest` ≪ `second`; a configuration going degenerate (two camera centres meeting) shows
/// `second` falling toward `smallest`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Conditioning {
    /// Singular values of the (reduced) system, largest, second-smallest and smallest.
    pub largest: f64,
    pub second: f64,
    pub smallest: f64,
}

impl Conditioning {
    /// smallest / second-smallest singular value: near 0 is well posed, near 1 degenerate.
    pub fn null_ratio(&self) -> f64 {
        if self.second > 0.0 {
            self.smallest / self.second
        } else {
            1.0
        }
    }

    /// second-smallest / largest singular value: how far the system is from a 2-D null space.
    pub fn gap(&self) -> f64 {
        if self.largest > 0.0 {
            self.second / self.largest
        } else {
            0.0
        }
    }
}

/// An estimated tensor (unit norm, arbitrary sign) and the conditioning of its system.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Estimate {
    pub tensor: Tensor1D,
    pub conditioning: Conditioning,
}

/// The estimators of §2.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Estimator {
    /// Least squares on (2) alone: eight unknowns up to scale, ≥ 7 triplets.
    Linear,
    /// (2) with both calibration constraints enforced exactly: ≥ 5 triplets.
    #[default]
    Calibrated,
    /// Robust: MSAC over calibrated 5-point samples, refit on the inliers (`robust::msac`
    /// with default parameters): ≥ 6 triplets.
    Msac,
}

/// second/largest singular value below which the null space counts as two-dimensional.
pub(crate) const DEGENERATE_GAP: f64 = 1e-10;

impl std::fmt::Display for Estimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Estimator {
    pub const ALL: [Estimator; 3] = [Self::Linear, Self::Calibrated, Self::Msac];

    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Calibrated => "calibrated",
            Self::Msac => "msac",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }

    /// The fewest triplets that determine the tensor.
    pub fn min_triplets(self) -> usize {
        match self {
            Self::Linear => 7,
            Self::Calibrated => 5,
            Self::Msac => 6,
        }
    }

    /// Estimates the tensor from bearing triplets (rows of eq. (2)), by the SVD of the
    /// stacked system: the reference.
    pub fn estimate(self, triplets: &[BearingTriplet]) -> Result<Estimate, TensorError> {
        check_input(self, triplets)?;
        accept(match self {
            Self::Linear => linear::solve(triplets),
            Self::Calibrated => calibrated::solve(triplets),
            Self::Msac => super::robust::msac(triplets, &Default::default())?.estimate,
        })
    }

    /// [`Estimator::estimate`] from the last estimate's system (`warm`, updated): a closed
    /// loop's consecutive systems differ little, so their normal equations, rotated into
    /// the last eigenbasis, are diagonalized in a sweep or two. The same tensor (to 1e-9,
    /// up to sign) and conditioning. Where the normal equations cannot be trusted
    /// (second/largest singular value below 1e-4) one-sided Jacobi on the system's
    /// triangular factor answers, from the same basis; the SVD answers the first call, after
    /// a failure, and below 1e-9, so every degenerate case is decided as by
    /// [`Estimator::estimate`]. MSAC ignores `warm`.
    pub fn estimate_warm(
        self,
        triplets: &[BearingTriplet],
        warm: &mut WarmStart,
    ) -> Result<Estimate, TensorError> {
        check_input(self, triplets)?;
        let estimate = accept(match self {
            Self::Linear => linear::solve_warm(triplets, &mut warm.linear),
            Self::Calibrated => calibrated::solve_warm(triplets, &mut warm.calibrated),
            Self::Msac => super::robust::msac(triplets, &Default::default())?.estimate,
        });
        if estimate.is_err() {
            *warm = WarmStart::default();
        }
        estimate
    }
}

/// What [`Estimator::estimate_warm`] starts from: the eigenbasis of the last system's normal
/// equations, per estimator. Empty at first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WarmStart {
    linear: Option<Warm<8>>,
    calibrated: Option<Warm<6>>,
}

/// An estimate, or the error its degenerate system is.
fn accept(estimate: Estimate) -> Result<Estimate, TensorError> {
    if estimate.conditioning.gap() < DEGENERATE_GAP || !estimate.tensor.is_finite() {
        return Err(TensorError::Degenerate {
            ratio: estimate.conditioning.gap(),
        });
    }
    Ok(estimate)
}

fn check_input(estimator: Estimator, triplets: &[BearingTriplet]) -> Result<(), TensorError> {
    if !all_finite(triplets) {
        let index = triplets.iter().position(|t| !t.is_finite()).unwrap_or(0);
        return Err(TensorError::NonFiniteBearing { index });
    }
    if triplets.len() < estimator.min_triplets() {
        return Err(TensorError::TooFewTriplets {
            estimator: estimator.name(),
            needed: estimator.min_triplets(),
            got: triplets.len(),
        });
    }
    Ok(())
}

/// Whether every bearing of `triplets` is finite, in one pass without branches (x·0 is ±0
/// for a finite x, NaN for an infinite or NaN one): the check precedes every estimate.
fn all_finite(triplets: &[BearingTriplet]) -> bool {
    let mut zeros = 0.0;
    for t in triplets {
        let (u, v, w) = (t.initial.retina(), t.current.retina(), t.target.retina());
        zeros += (u.x * 0.0 + u.y * 0.0) + (v.x * 0.0 + v.y * 0.0) + (w.x * 0.0 + w.y * 0.0);
    }
    zeros == 0.0
}
