use super::residual::PreparedTriplet;
use crate::tensor::calibrated::{expand, reduce};
use crate::tensor::estimate::{Estimate, DEGENERATE_GAP};
use crate::tensor::normal::{self, Square};
use crate::tensor::nullspace::smallest_right_singular;
use crate::tensor::Tensor1D;
use nalgebra::{DMatrix, SMatrix, SVector};

fn from_reduced(s: &SVector<f64, 6>) -> Tensor1D {
    Tensor1D(expand(&(*s).into()))
}

/// The calibrated minimal solver: five triplets fix the 6-dimensional constrained tensor up to
/// scale. The null vector of the 5×6 reduced system is its generalized cross product (signed
/// 5×5 minors), exact and allocation-free. `None` for a degenerate sample.
pub(super) fn solve_minimal(data: &[PreparedTriplet], sample: &[usize; 5]) -> Option<Tensor1D> {
    let mut a = SMatrix::<f64, 5, 6>::zeros();
    for (r, &i) in sample.iter().enumerate() {
        for c in 0..6 {
            a[(r, c)] = data[i].reduced[c];
        }
    }
    let scale: f64 = a.row_iter().map(|r| r.norm()).product();
    let mut n = SVector::<f64, 6>::zeros();
    for j in 0..6 {
        let minor: SMatrix<f64, 5, 5> = a.remove_column(j);
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        n[j] = sign * minor.determinant();
    }
    let norm = n.norm();
    // Hadamard: |minor| ≤ Π row norms; a far smaller null vector means a rank-deficient sample.
    if !(norm.is_finite() && norm > 1e-9 * scale) {
        return None;
    }
    Some(from_reduced(&(n / norm)))
}

/// Fast least-squares refit for the local-optimization step: the smallest eigenvector of the
/// 6×6 normal matrix of the inliers' reduced rows, by three steps of inverse iteration from
/// the current model (Cholesky, fixed size, no allocation). The final refit uses the SVD path
/// instead, which does not square the condition number.
pub(super) fn refit_normal(
    data: &[PreparedTriplet],
    inliers: impl Iterator<Item = usize>,
    start: &Tensor1D,
) -> Option<Tensor1D> {
    let mut ata = SMatrix::<f64, 6, 6>::zeros();
    let mut count = 0;
    for i in inliers {
        let r = SVector::<f64, 6>::from(data[i].reduced);
        ata.syger(1.0, &r, &r, 1.0);
        count += 1;
    }
    if count < 5 {
        return None;
    }
    let shift = 1e-12 * ata.trace();
    let chol = (ata + SMatrix::<f64, 6, 6>::identity() * shift).cholesky()?;
    let mut x = SVector::<f64, 6>::from(reduce(&start.0));
    for _ in 0..3 {
        x = chol.solve(&x);
        let n = x.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        x /= n;
    }
    Some(from_reduced(&x))
}

/// Sampson-weighted calibrated least squares on `inliers`: each reduced row is divided by the
/// gradient norm of (2) under `prev`, so the fit minimizes first-order angular error rather
/// than the algebraic one. The normal equations from the eigenbasis `basis` (updated; the
/// polish's rounds refit nearly the same rows), else the SVD where they cannot be trusted.
pub(super) fn refit_weighted(
    data: &[PreparedTriplet],
    inliers: &[usize],
    prev: &Tensor1D,
    basis: &mut Square<6>,
) -> Option<Estimate> {
    if inliers.len() < 5 {
        return None;
    }
    let rows: Vec<[f64; 6]> = inliers
        .iter()
        .map(|&i| {
            let d = &data[i];
            let g = d.gradient_norm(prev);
            let w = if g > 1e-12 { 1.0 / g } else { 0.0 };
            d.reduced.map(|x| x * w)
        })
        .collect();
    let (s, conditioning) = match normal::smallest_right_singular(&rows, basis) {
        Some((s, conditioning, eigenbasis)) => {
            *basis = eigenbasis;
            (SVector::<f64, 6>::from(s), conditioning)
        }
        None => {
            let a = DMatrix::from_fn(rows.len(), 6, |r, c| rows[r][c]);
            let (s, conditioning) = smallest_right_singular(a);
            (
                SVector::<f64, 6>::from_iterator(s.iter().copied()),
                conditioning,
            )
        }
    };
    let tensor = from_reduced(&s);
    (tensor.is_finite() && conditioning.gap() >= DEGENERATE_GAP).then_some(Estimate {
        tensor,
        conditioning,
    })
}
