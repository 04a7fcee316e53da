//! What one frame gives a law: the normalized tensor or, typed, why there is none; the
//! bearing triplets with their feature ids and their sensitivities to the projection centre.

use crate::bearing::{BearingTriplet, TripletSensitivity};
use crate::tensor::{Tensor1D, TensorError};
use thiserror::Error;

/// Why an image front end gave no correspondences (the vision crate's, here so that a run
/// carries it as a value to its stop reason).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum FrontendError {
    /// An image not of the camera's size, pixels.
    #[error("the {which} image is {got:?}, the camera's is {want:?}")]
    Size {
        which: &'static str,
        got: (u32, u32),
        want: (u32, u32),
    },
    /// Too few features matched between the initial and target images to start.
    #[error("only {0} features matched between the initial and target images (need 5)")]
    TooFewMatches(usize),
}

/// Why a frame has no normalized tensor: typed, so that a lost track, a degenerate tensor and
/// a law that did not ask count apart in a sweep and on the status topic.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NoTensor {
    /// No frame came this period.
    #[error("no frame")]
    NoFrame,
    /// The law did not ask for one this frame (a localizing law needs it only to start).
    #[error("not estimated: the law did not ask for it")]
    NotAsked,
    /// The front end gave no correspondences for the frame.
    #[error("the front end gave nothing: {0}")]
    Frontend(FrontendError),
    /// The estimator or the normalization refused.
    #[error(transparent)]
    Tensor(#[from] TensorError),
}

impl NoTensor {
    /// A stable name of the cause: `no_frame`, `not_estimated`, `images`, or the
    /// estimator's [`TensorError::kind`].
    pub fn kind(&self) -> &'static str {
        match self {
            Self::NoFrame => "no_frame",
            Self::NotAsked => "not_estimated",
            Self::Frontend(_) => "images",
            Self::Tensor(e) => e.kind(),
        }
    }
}

/// What one frame gives a controller: the normalized tensor (or why there is none) and the
/// bearing triplets it was estimated from. The paper's law needs only the tensor; ours also
/// uses the bearings, which stay informative where the tensor degenerates (at the target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation<'a> {
    pub tensor: Result<Tensor1D, &'a NoTensor>,
    /// The estimate before normalization, when there is one: a law that needs no T121
    /// (ours) can still use a tensor with the target abeam.
    pub raw: Option<Tensor1D>,
    pub triplets: &'a [BearingTriplet],
    /// Each triplet's feature id (stable over the run: a tracker's), parallel to `triplets`,
    /// or empty. Without ids a correspondence is known by its initial and target bearings,
    /// which then must not change over the run.
    pub features: &'a [usize],
    /// Each triplet's sensitivity to the projection centre, parallel to `triplets`, or
    /// empty: what lets the robust law fit the centre (see [`TripletSensitivity`]).
    pub sensitivities: &'a [TripletSensitivity],
}

impl<'a> Observation<'a> {
    /// The tensor up to scale, normalized or not, for laws that do not need T121.
    pub fn any_tensor(&self) -> Option<Tensor1D> {
        self.tensor.ok().or(self.raw)
    }

    /// A frame known only by its tensor (the oracle, or a caller without bearings).
    pub fn tensor_only(tensor: Tensor1D) -> Self {
        Self {
            tensor: Ok(tensor),
            raw: Some(tensor),
            triplets: &[],
            features: &[],
            sensitivities: &[],
        }
    }

    /// The feature id of triplet `i`, when the frame has ids.
    pub fn feature(&self, i: usize) -> Option<usize> {
        feature_of(self.features, self.triplets.len(), i)
    }
}

/// Triplet `i`'s feature id, when `features` is parallel to `n` triplets (else empty).
pub(crate) fn feature_of(features: &[usize], n: usize, i: usize) -> Option<usize> {
    (features.len() == n)
        .then(|| features.get(i).copied())
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lost track and a degenerate tensor are told apart by kind.
    #[test]
    fn each_missing_tensor_has_its_kind() {
        let degenerate = NoTensor::from(TensorError::Degenerate { ratio: 1e-12 });
        let kinds = [
            NoTensor::NoFrame.kind(),
            NoTensor::NotAsked.kind(),
            NoTensor::Frontend(FrontendError::TooFewMatches(3)).kind(),
            degenerate.kind(),
        ];
        assert_eq!(kinds, ["no_frame", "not_estimated", "images", "degenerate"]);
        assert!(degenerate.to_string().contains("degenerate configuration"));
    }
}
