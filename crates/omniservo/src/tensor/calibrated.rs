use super::estimate::Estimate;
use super::linear::design_matrix;
use super::normal::{self, Square};
use super::nullspace::with_basis;
use super::Tensor1D;
use crate::bearing::BearingTriplet;
use nalgebra::SMatrix;

/// An orthonormal basis (8×6, columns) of the tensors that satisfy both calibration
/// constraints −T111+T122+T212+T221 = 0 and T112+T121+T211−T222 = 0 (the second corrected).
/// The two constraints act on disjoint elements ({T111,T122,T212,T221} and
/// {T112,T121,T211,T222}), so each block gets three vectors orthogonal to its constraint.
pub(crate) fn constraint_basis() -> SMatrix<f64, 8, 6> {
    let h = 0.5;
    let r = std::f64::consts::FRAC_1_SQRT_2;
    // Block A: elements 0, 3, 5, 6 with constraint (−1, 1, 1, 1).
    // Block B: elements 1, 2, 4, 7 with constraint (1, 1, 1, −1).
    let a = [[r, r, 0.0, 0.0], [0.0, 0.0, r, -r], [h, -h, h, h]];
    let b = [[r, -r, 0.0, 0.0], [0.0, 0.0, r, r], [h, h, -h, h]];
    let mut basis = SMatrix::<f64, 8, 6>::zeros();
    for (col, v) in a.iter().enumerate() {
        for (k, &e) in [0, 3, 5, 6].iter().enumerate() {
            basis[(e, col)] = v[k];
        }
    }
    for (col, v) in b.iter().enumerate() {
        for (k, &e) in [1, 2, 4, 7].iter().enumerate() {
            basis[(e, col + 3)] = v[k];
        }
    }
    basis
}

/// Calibrated estimate (§2.2): least squares on (2) within the subspace of the calibration
/// constraints, so five triplets suffice.
pub(super) fn solve(triplets: &[BearingTriplet]) -> Estimate {
    solve_svd(triplets).0
}

/// [`solve`] by SVD, and the eigenbasis of the reduced system's normal equations.
fn solve_svd(triplets: &[BearingTriplet]) -> (Estimate, Square<6>) {
    let basis = constraint_basis();
    let d = design_matrix(triplets);
    let reduced = nalgebra::DMatrix::from_fn(d.nrows(), 6, |r, c| (d.row(r) * basis.column(c))[0]);
    let (s, conditioning, v_t) = with_basis(reduced);
    let x = basis * s;
    let mut t = [0.0; 8];
    t.copy_from_slice(x.as_slice());
    let eigenbasis = std::array::from_fn(|i| std::array::from_fn(|j| v_t[(i, j)]));
    let estimate = Estimate {
        tensor: Tensor1D(t),
        conditioning,
    };
    (estimate, eigenbasis)
}

/// [`solve`] from the eigenbasis of the last reduced system (`warm`), updated: the normal
/// equations where they can be trusted, else one-sided Jacobi, else the SVD.
pub(super) fn solve_warm(
    triplets: &[BearingTriplet],
    warm: &mut Option<normal::Warm<6>>,
) -> Estimate {
    let row = |t: &BearingTriplet| reduce(&t.kron_row());
    normal::with_rows(triplets, row, |rows| {
        normal::solve_warm(rows, warm, |s| Tensor1D(expand(s)), || solve_svd(triplets))
    })
}

/// The tensor of coordinates `s` in [`constraint_basis`] (the basis times `s`, written out).
pub(crate) fn expand(s: &[f64; 6]) -> [f64; 8] {
    let (h, r) = (0.5, std::f64::consts::FRAC_1_SQRT_2);
    [
        r * s[0] + h * s[2],
        r * s[3] + h * s[5],
        -r * s[3] + h * s[5],
        r * s[0] - h * s[2],
        r * s[4] - h * s[5],
        r * s[1] + h * s[2],
        -r * s[1] + h * s[2],
        r * s[4] + h * s[5],
    ]
}

/// A row of (2) in the coordinates of [`constraint_basis`] (its transpose times the row,
/// written out: each column has two to four nonzero elements).
pub(crate) fn reduce(t: &[f64; 8]) -> [f64; 6] {
    let (h, r) = (0.5, std::f64::consts::FRAC_1_SQRT_2);
    [
        r * (t[0] + t[3]),
        r * (t[5] - t[6]),
        h * (t[0] - t[3] + t[5] + t[6]),
        r * (t[1] - t[2]),
        r * (t[4] + t[7]),
        h * (t[1] + t[2] - t[4] + t[7]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduce_and_expand_are_the_basis_written_out() {
        let row = [0.3, -1.2, 0.7, 2.2, -0.4, 1.1, 0.05, -0.9];
        let want = constraint_basis().transpose() * nalgebra::SVector::<f64, 8>::from(row);
        for (a, b) in reduce(&row).iter().zip(want.iter()) {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
        let s = [0.4, -0.1, 1.3, 0.8, -2.0, 0.25];
        let want = constraint_basis() * nalgebra::SVector::<f64, 6>::from(s);
        for (a, b) in expand(&s).iter().zip(want.iter()) {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
    }

    #[test]
    fn basis_is_orthonormal_and_satisfies_constraints() {
        let b = constraint_basis();
        let gram = b.transpose() * b;
        assert!((gram - SMatrix::<f64, 6, 6>::identity()).norm() < 1e-14);
        for c in 0..6 {
            let mut t = [0.0; 8];
            t.copy_from_slice(b.column(c).as_slice());
            let r = Tensor1D(t).calibration_residuals();
            assert!(r[0].abs() < 1e-15 && r[1].abs() < 1e-15);
        }
    }
}
