//! The 1D trifocal tensor: from poses (3), estimated from bearing triplets (2), normalized (6).

mod calibrated;
mod decompose;
mod element;
mod error;
mod estimate;
mod linear;
mod normal;
mod nullspace;
mod one_sided;
pub mod robust;

pub use decompose::{score_cheirality, TensorGeometry};
pub use element::Tensor1D;
pub use error::TensorError;
pub use estimate::{Conditioning, Estimate, Estimator, WarmStart};
pub use robust::{angular_residual, msac, msac_from, InlierMemory, RobustEstimate, RobustParams};
