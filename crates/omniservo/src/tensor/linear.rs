use super::estimate::Estimate;
use super::nullspace::smallest_right_singular;
use super::Tensor1D;
use crate::bearing::BearingTriplet;
use nalgebra::DMatrix;

/// The N×8 system of stacked constraints (2), one row kron(u, v, w) per triplet.
pub(super) fn design_matrix(triplets: &[BearingTriplet]) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(triplets.len(), 8);
    for (r, t) in triplets.iter().enumerate() {
        for (c, x) in t.kron_row().into_iter().enumerate() {
            a[(r, c)] = x;
        }
    }
    a
}

/// Linear estimate (§2.2): the unit null vector of the stacked constraints (2).
pub(super) fn solve(triplets: &[BearingTriplet]) -> Estimate {
    let (x, conditioning) = smallest_right_singular(design_matrix(triplets));
    let mut t = [0.0; 8];
    t.copy_from_slice(x.as_slice());
    Estimate {
        tensor: Tensor1D(t),
        conditioning,
    }
}
