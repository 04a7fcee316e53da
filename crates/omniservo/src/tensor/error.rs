use thiserror::Error;

/// Why no tensor could be estimated or normalized.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TensorError {
    #[error(
        "too few bearing triplets: the {estimator} estimator needs at least {needed}, got {got}"
    )]
    TooFewTriplets {
        estimator: &'static str,
        needed: usize,
        got: usize,
    },
    #[error("bearing triplet {index} is not finite")]
    NonFiniteBearing { index: usize },
    #[error(
        "degenerate configuration: the solution space is not one-dimensional \
         (second-smallest/largest singular value {ratio:.3e}); coincident camera centres?"
    )]
    Degenerate { ratio: f64 },
    #[error("tensor has non-finite or all-zero elements")]
    NonFiniteTensor,
    #[error("cannot normalize: {element} is {relative:.3e} of the tensor norm (target abeam?)")]
    NearZeroNormalizer {
        element: &'static str,
        relative: f64,
    },
}

impl TensorError {
    /// A stable name of the cause, for grouping (sweeps, the status topic).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::TooFewTriplets { .. } => "too_few_triplets",
            Self::NonFiniteBearing { .. } => "non_finite_bearing",
            Self::Degenerate { .. } => "degenerate",
            Self::NonFiniteTensor => "non_finite_tensor",
            Self::NearZeroNormalizer { .. } => "near_zero_normalizer",
        }
    }
}
