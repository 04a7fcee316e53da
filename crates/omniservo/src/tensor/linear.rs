use super::estimate::Estimate;
use super::normal::{self, Square};
use super::nullspace::with_basis;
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

/// Linear estimate (§2.2): the unit null vector of the stacked constraints (2), by SVD.
pub(super) fn solve(triplets: &[BearingTriplet]) -> Estimate {
    solve_svd(triplets).0
}

/// [`solve`], and the eigenbasis of the system's normal equations for a warm start.
fn solve_svd(triplets: &[BearingTriplet]) -> (Estimate, Square<8>) {
    let (x, conditioning, v_t) = with_basis(design_matrix(triplets));
    let mut t = [0.0; 8];
    t.copy_from_slice(x.as_slice());
    let basis = std::array::from_fn(|i| std::array::from_fn(|j| v_t[(i, j)]));
    let estimate = Estimate {
        tensor: Tensor1D(t),
        conditioning,
    };
    (estimate, basis)
}

/// [`solve`] from the eigenbasis of the last system (`warm`), updated: the normal equations
/// where they can be trusted, else one-sided Jacobi, else the SVD.
pub(super) fn solve_warm(
    triplets: &[BearingTriplet],
    warm: &mut Option<normal::Warm<8>>,
) -> Estimate {
    normal::with_rows(triplets, BearingTriplet::kron_row, |rows| {
        normal::solve_warm(rows, warm, |x| Tensor1D(*x), || solve_svd(triplets))
    })
}
