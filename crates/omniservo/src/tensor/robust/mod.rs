//! Robust estimation: MSAC (Torr & Zisserman 2000) with local optimization (Chum et al.,
//! LO-RANSAC 2003) around the calibrated 5-point solver, scored by an angular residual.
//!
//! Written here rather than on `arrsac`/`sample-consensus`: ARRSAC's preemptive scheme pays
//! off for thousands of points, not for the ~100 triplets of a frame, and its inlier-count
//! scoring has no truncated-quadratic cost or inlier refit; MSAC + LO is a few dozen lines.

mod lanes;
mod memory;
mod minimal;
mod residual;
mod sampler;

pub use memory::InlierMemory;
pub use residual::{angular_residual, PreparedTriplet};

use super::calibrated::reduce;
use super::estimate::Estimate;
use super::{Tensor1D, TensorError};
use crate::bearing::BearingTriplet;
use lanes::Lanes;
use minimal::{refit_normal, refit_weighted, solve_minimal};
pub(crate) use sampler::SplitMix64;

/// Parameters of [`msac`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct RobustParams {
    /// Inlier threshold on the angular residual, radians (≈ 3σ of the bearing noise; 1 px
    /// at a `hyper` horizon is ≈ 4 mrad).
    pub threshold_rad: f64,
    /// Probability of drawing at least one all-inlier sample, for the adaptive stop.
    pub confidence: f64,
    pub max_iterations: usize,
    /// Refit-and-rescore rounds after each new best model (LO step).
    pub local_refits: usize,
    /// Seed of the sample generator: the same input gives the same answer.
    pub seed: u64,
    /// With a hint ([`msac_from`]): how much lower (fraction) a sampled model's cost must be
    /// to replace it.
    pub hint_margin: f64,
}

impl Default for RobustParams {
    fn default() -> Self {
        Self {
            threshold_rad: 0.015,
            confidence: 0.999,
            max_iterations: 500,
            local_refits: 4,
            seed: 0x5eed,
            hint_margin: 0.1,
        }
    }
}

impl RobustParams {
    /// The name of the first invalid field, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        if !(self.threshold_rad.is_finite() && self.threshold_rad > 0.0) {
            return Err("threshold_rad must be > 0");
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err("confidence must be in (0, 1)");
        }
        if !(0.0..1.0).contains(&self.hint_margin) {
            return Err("hint_margin must be in [0, 1)");
        }
        if self.max_iterations == 0 || self.max_iterations > 1_000_000 {
            return Err("max_iterations must be in 1 ..= 1000000");
        }
        Ok(())
    }
}

/// A robust estimate: the tensor refit on its inliers, which triplets those are, and how
/// well they fit.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustEstimate {
    pub estimate: Estimate,
    /// Indices of the inlier triplets, ascending.
    pub inliers: Vec<usize>,
    /// Angular residual of every triplet under the final tensor, radians.
    pub residuals: Vec<f64>,
    /// Samples drawn.
    pub iterations: usize,
}

impl RobustEstimate {
    pub fn inlier_ratio(&self) -> f64 {
        self.inliers.len() as f64 / self.residuals.len().max(1) as f64
    }

    /// Root-mean-square residual of the inliers, radians.
    pub fn inlier_rms(&self) -> f64 {
        let n = self.inliers.len().max(1) as f64;
        (self
            .inliers
            .iter()
            .map(|&i| self.residuals[i].powi(2))
            .sum::<f64>()
            / n)
            .sqrt()
    }
}

/// The triplets prepared for scoring, one by one and four lanes at a time.
struct Prepared {
    triplets: Vec<PreparedTriplet>,
    lanes: Lanes,
}

impl Prepared {
    fn new(triplets: &[BearingTriplet]) -> Self {
        let triplets: Vec<PreparedTriplet> = triplets.iter().map(PreparedTriplet::new).collect();
        let lanes = Lanes::new(&triplets);
        Self { triplets, lanes }
    }
}

/// MSAC cost: Σ min(r², t²) over all triplets, and the inliers (r < t).
fn score(t: &Tensor1D, lanes: &Lanes, thr: f64) -> (f64, usize) {
    score_below(t, lanes, thr, f64::INFINITY)
}

/// [`score`], giving up (cost = ∞) as soon as the partial cost reaches `bound`: most sampled
/// models are bad, and this skips most of their triplets. Models are scored in calibrated
/// coordinates (all MSAC draws and refits are calibrated).
fn score_below(t: &Tensor1D, lanes: &Lanes, thr: f64, bound: f64) -> (f64, usize) {
    lanes.score_below(&reduce(&t.0), thr, bound)
}

fn inliers_of(t: &Tensor1D, lanes: &Lanes, thr: f64) -> Vec<usize> {
    lanes.inliers(&reduce(&t.0), thr)
}

/// [`score`], and which triplets are inliers into `inlier`.
fn classify(t: &Tensor1D, lanes: &Lanes, thr: f64, inlier: &mut Vec<bool>) -> f64 {
    lanes.classify(&reduce(&t.0), thr, inlier)
}

/// LO step: refit on the inliers and rescore while the MSAC cost drops. The cost, the model
/// and its number of inliers.
fn local_optimize(
    data: &Prepared,
    thr: f64,
    mut cost: f64,
    mut model: Tensor1D,
    rounds: usize,
) -> (f64, Tensor1D, usize) {
    let (mut inlier, mut next) = (Vec::with_capacity(data.triplets.len()), Vec::new());
    classify(&model, &data.lanes, thr, &mut inlier);
    for _ in 0..rounds {
        let inl = inlier
            .iter()
            .enumerate()
            .filter(|(_, &b)| b)
            .map(|(i, _)| i);
        let Some(t) = refit_normal(&data.triplets, inl, &model) else {
            break;
        };
        let c = classify(&t, &data.lanes, thr, &mut next);
        if c >= cost {
            break;
        }
        (cost, model) = (c, t);
        std::mem::swap(&mut inlier, &mut next);
    }
    (cost, model, inlier.iter().filter(|&&b| b).count())
}

/// Refit-and-reclassify rounds of the final polish.
const POLISH_ROUNDS: usize = 3;

/// Samples needed to see an all-inlier 5-sample with probability `confidence`.
fn needed_iterations(inlier_ratio: f64, confidence: f64, cap: usize) -> usize {
    let p = inlier_ratio.powi(5);
    if p <= 0.0 {
        return cap;
    }
    if p >= 1.0 {
        return 1;
    }
    let n = (1.0 - confidence).ln() / (1.0 - p).ln();
    (n.ceil() as usize).clamp(1, cap)
}

/// Robust tensor estimate from triplets with outliers: MSAC over calibrated 5-point samples
/// (degenerate samples rejected), LO refits of each new best model, adaptive stop, and a final
/// calibrated refit on the inliers.
pub fn msac(
    triplets: &[BearingTriplet],
    params: &RobustParams,
) -> Result<RobustEstimate, TensorError> {
    msac_from(triplets, params, None)
}

/// [`msac`] warm-started from a hint (e.g. the previous frame's tensor, any scale): the hint
/// is refined first, and a sampled model replaces it only if its cost is lower by the
/// fraction `params.hint_margin`. In a loop this keeps consecutive estimates in one basin,
/// where short baselines would otherwise let a wrong model win a frame now and then. Every
/// model is scored in the calibrated subspace, so a hint outside it (a linear estimate) is
/// scored, and refined, from its projection onto it.
pub fn msac_from(
    triplets: &[BearingTriplet],
    params: &RobustParams,
    hint: Option<&Tensor1D>,
) -> Result<RobustEstimate, TensorError> {
    if let Some(index) = triplets.iter().position(|t| !t.is_finite()) {
        return Err(TensorError::NonFiniteBearing { index });
    }
    let n = triplets.len();
    if n < 6 {
        return Err(TensorError::TooFewTriplets {
            estimator: "msac",
            needed: 6,
            got: n,
        });
    }
    let data = Prepared::new(triplets);
    let thr = params.threshold_rad;
    let mut rng = SplitMix64::new(params.seed ^ n as u64);
    let mut best: Option<(f64, Tensor1D)> = None;
    let mut margin = 1.0;
    let mut needed_for_hint = None;
    if let Some(h) = hint.filter(|h| h.is_finite() && h.norm() > 0.0) {
        let h = h.scaled(1.0 / h.norm());
        let start = score(&h, &data.lanes, thr).0;
        let (cost, model, inl) = local_optimize(&data, thr, start, h, params.local_refits);
        best = Some((cost, model));
        margin = 1.0 - params.hint_margin;
        needed_for_hint = Some(inl);
    }
    let (mut iterations, mut needed) = (0, params.max_iterations);
    if let Some(inl) = needed_for_hint {
        needed = needed_iterations(
            inl as f64 / n as f64,
            params.confidence,
            params.max_iterations,
        );
    }
    while iterations < needed {
        iterations += 1;
        let Some(model) = solve_minimal(&data.triplets, &rng.sample5(n)) else {
            continue;
        };
        let bound = best.as_ref().map_or(f64::INFINITY, |(c, _)| *c * margin);
        let (cost, _) = score_below(&model, &data.lanes, thr, bound);
        if cost >= bound {
            continue;
        }
        let (cost, model, inl) = local_optimize(&data, thr, cost, model, params.local_refits);
        if cost >= bound {
            continue;
        }
        margin = 1.0;
        best = Some((cost, model));
        needed = needed_iterations(
            inl as f64 / n as f64,
            params.confidence,
            params.max_iterations,
        );
    }
    let (_, model) = best.ok_or(TensorError::Degenerate { ratio: 0.0 })?;
    let thr = adaptive_threshold(&model, &data.triplets, thr);
    let (estimate, inliers) = polish(&model, &data, thr)?;
    let residuals: Vec<f64> = (data.triplets.iter())
        .map(|d| d.residual(&estimate.tensor))
        .collect();
    Ok(RobustEstimate {
        estimate,
        inliers,
        residuals,
        iterations,
    })
}

/// The threshold for the final classification: 4σ̂ of the inliers' residuals (σ̂ by the
/// median absolute residual, 1.4826·MAD), never above the search threshold. With clean data
/// this shrinks to the data's own precision, so that no outlier passes for an inlier.
fn adaptive_threshold(model: &Tensor1D, data: &[PreparedTriplet], thr: f64) -> f64 {
    let s = reduce(&model.0);
    let mut r: Vec<f64> = data
        .iter()
        .map(|d| d.residual2_calibrated(&s).sqrt())
        .filter(|&r| r < thr)
        .collect();
    if r.len() < 5 {
        return thr;
    }
    let mid = r.len() / 2;
    let sigma = 1.4826 * *r.select_nth_unstable_by(mid, f64::total_cmp).1;
    // Never above the threshold, even one under the floor.
    (4.0 * sigma).max(1e-9).min(thr)
}

/// Final refit: Sampson-weighted least squares on the inliers, re-classify, repeat until the
/// inlier set settles (at most [`POLISH_ROUNDS`] times). A refit is kept only when it lowers
/// the MSAC cost, so the polish cannot drift toward a model that absorbs outliers.
fn polish(
    model: &Tensor1D,
    data: &Prepared,
    thr: f64,
) -> Result<(Estimate, Vec<usize>), TensorError> {
    let mut inliers = inliers_of(model, &data.lanes, thr);
    let (mut best_cost, mut best) = (score(model, &data.lanes, thr).0, *model);
    let mut conditioning = None;
    let mut current = *model;
    let mut basis = crate::tensor::normal::identity();
    for _ in 0..POLISH_ROUNDS {
        let Some(e) = refit_weighted(&data.triplets, &inliers, &current, &mut basis) else {
            break;
        };
        // The conditioning of the inliers' system is reported even when the refit is not kept.
        conditioning.get_or_insert(e.conditioning);
        let (c, _) = score(&e.tensor, &data.lanes, thr);
        if c >= best_cost {
            break;
        }
        (best_cost, best) = (c, e.tensor);
        conditioning = Some(e.conditioning);
        let next = inliers_of(&e.tensor, &data.lanes, thr);
        current = e.tensor;
        if next == inliers || next.len() < 5 {
            break;
        }
        inliers = next;
    }
    let conditioning = conditioning.ok_or(TensorError::Degenerate { ratio: 0.0 })?;
    let tensor = best.scaled(1.0 / best.norm());
    Ok((
        Estimate {
            tensor,
            conditioning,
        },
        inliers_of(&tensor, &data.lanes, thr),
    ))
}
