use super::estimate::Estimate;
use super::linear::design_matrix;
use super::nullspace::smallest_right_singular;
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
    let basis = constraint_basis();
    let d = design_matrix(triplets);
    let reduced = nalgebra::DMatrix::from_fn(d.nrows(), 6, |r, c| (d.row(r) * basis.column(c))[0]);
    let (s, conditioning) = smallest_right_singular(reduced);
    let x = basis * s;
    let mut t = [0.0; 8];
    t.copy_from_slice(x.as_slice());
    Estimate {
        tensor: Tensor1D(t),
        conditioning,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
