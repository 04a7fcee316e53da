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
/// scale. The null vector of the 5×6 reduced system, by Householder QR of its transpose
/// (fixed size, no allocation): the last column of Q. `None` for a degenerate sample.
pub(super) fn solve_minimal(data: &[PreparedTriplet], sample: &[usize; 5]) -> Option<Tensor1D> {
    let rows = sample.map(|i| data[i].reduced);
    let scale: f64 = rows.iter().map(norm).product();
    let (n, volume) = null_vector(rows);
    // Π|R_kk| is the norm of the generalized cross product (the signed 5×5 minors), which
    // Hadamard bounds by Π‖row‖: far smaller means a rank-deficient sample.
    if !(volume.is_finite() && volume > 1e-9 * scale) {
        return None;
    }
    Some(from_reduced(&SVector::from(n)))
}

fn norm(v: &[f64; 6]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The unit null vector of the 5×6 matrix with rows `a`, and Π|R_kk| of the QR factorization
/// of its transpose (the 5-volume its rows span). Hand-written: nalgebra's QR of a fixed 6×5
/// matrix does not expose the reflectors' product with a vector without forming Q.
fn null_vector(mut a: [[f64; 6]; 5]) -> ([f64; 6], f64) {
    // Column k of Aᵀ is row k of A; reflector k acts on entries k..6.
    let mut volume = 1.0;
    let mut reflectors = [([0.0; 6], 0.0); 5];
    for k in 0..5 {
        let x = &a[k];
        let alpha = -x[k].signum() * x[k..].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut v = [0.0; 6];
        v[k..].copy_from_slice(&x[k..]);
        v[k] -= alpha;
        let vv: f64 = v[k..].iter().map(|x| x * x).sum();
        volume *= alpha.abs();
        if vv == 0.0 {
            continue;
        }
        let beta = 2.0 / vv;
        reflectors[k] = (v, beta);
        for col in a.iter_mut().skip(k + 1) {
            let d: f64 = (k..6).map(|i| v[i] * col[i]).sum();
            for i in k..6 {
                col[i] -= beta * d * v[i];
            }
        }
    }
    // Q e6 = H0 H1 … H4 e6.
    let mut n = [0.0; 6];
    n[5] = 1.0;
    for (k, (v, beta)) in reflectors.iter().enumerate().rev() {
        let d: f64 = (k..6).map(|i| v[i] * n[i]).sum();
        for i in k..6 {
            n[i] -= beta * d * v[i];
        }
    }
    (n, volume)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(seed: u64) -> [[f64; 6]; 5] {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        std::array::from_fn(|_| std::array::from_fn(|_| next()))
    }

    /// The QR null vector is the generalized cross product (signed 5×5 minors) normalized, and
    /// its volume that product's norm, √det(A Aᵀ).
    #[test]
    fn null_vector_is_the_normalized_cross_product() {
        for seed in 0..200 {
            let a = rows(seed);
            let (n, volume) = null_vector(a);
            let m = SMatrix::<f64, 5, 6>::from_fn(|i, j| a[i][j]);
            let cross = SVector::<f64, 6>::from_fn(|j, _| {
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                sign * m.remove_column(j).determinant()
            });
            let n = SVector::<f64, 6>::from(n);
            assert!((n.norm() - 1.0).abs() < 1e-14);
            assert!((m * n).norm() < 1e-14, "seed {seed}");
            assert!(
                (volume - cross.norm()).abs() < 1e-12 * cross.norm(),
                "seed {seed}"
            );
            assert!((n.dot(&cross).abs() - cross.norm()).abs() < 1e-12 * cross.norm());
        }
    }

    #[test]
    fn a_rank_deficient_sample_has_no_volume() {
        let mut a = rows(7);
        a[4] = std::array::from_fn(|j| 0.3 * a[0][j] - 1.7 * a[2][j]);
        let (_, volume) = null_vector(a);
        let scale: f64 = a.iter().map(norm).product();
        assert!(volume < 1e-12 * scale, "{volume} vs {scale}");
    }
}
