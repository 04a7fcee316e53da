use crate::bearing::{BearingTriplet, TripletSensitivity};
use crate::tensor::Tensor1D;

/// What one frame gives a controller: the normalized tensor (or why there is none) and the
/// bearing triplets it was estimated from. The paper's law needs only the tensor; ours also
/// uses the bearings, which stay informative where the tensor degenerates (at the target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation<'a> {
    pub tensor: Result<Tensor1D, &'a str>,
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
pub(super) fn feature_of(features: &[usize], n: usize, i: usize) -> Option<usize> {
    (features.len() == n)
        .then(|| features.get(i).copied())
        .flatten()
}
