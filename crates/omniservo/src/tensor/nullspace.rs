use super::estimate::Conditioning;
use nalgebra::{DMatrix, DVector};

/// The unit vector minimizing ‖A x‖ and the conditioning of A, via SVD. A is padded with zero
/// rows to be at least square, so the full right singular basis is available.
pub(super) fn smallest_right_singular(a: DMatrix<f64>) -> (DVector<f64>, Conditioning) {
    let (x, conditioning, _) = with_basis(a);
    (x, conditioning)
}

/// [`smallest_right_singular`] and the right singular basis (rows of Vᵀ).
pub(super) fn with_basis(a: DMatrix<f64>) -> (DVector<f64>, Conditioning, DMatrix<f64>) {
    let cols = a.ncols();
    let a = if a.nrows() < cols {
        a.resize_vertically(cols, 0.0)
    } else {
        a
    };
    let svd = a.svd(false, true);
    let v_t = svd.v_t.expect("SVD was asked for V^T");
    let sv = &svd.singular_values;
    let mut order: Vec<usize> = (0..sv.len()).collect();
    order.sort_by(|&i, &j| sv[i].total_cmp(&sv[j]));
    let conditioning = Conditioning {
        smallest: sv[order[0]],
        second: sv[order[1]],
        largest: sv[order[sv.len() - 1]],
    };
    (v_t.row(order[0]).transpose(), conditioning, v_t)
}
