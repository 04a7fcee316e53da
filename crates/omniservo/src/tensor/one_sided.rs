//! The warm path where the normal equations cannot be trusted (second/largest singular value
//! below [`super::normal::TRUSTED_GAP`]: near the end of a run, as the current camera
//! reaches the target's). The system's triangular factor R (Householder QR of the rows: an
//! orthogonal change, so the singular values and right vectors are the system's), then
//! one-sided Jacobi on R Eᵀ from the last eigenbasis E: it orthogonalizes columns instead of
//! squaring them, so every singular value keeps its relative accuracy. Hand-written for the
//! same reason as the normal path's solver (a known basis to start from, no allocation).

use super::estimate::{Conditioning, DEGENERATE_GAP};
use super::normal::{dot, turn_rows, Square};

/// Columns count as orthogonal once the cosine of their angle is below this. What is left
/// moves the smallest vector by at most this times σ_small/σ_large, and the singular values
/// by its square: the tensor to 1e-12, against 1e-9 promised.
const ORTHOGONAL: f64 = 1e-12;

/// Sweeps at most; from a warm basis 2–3 suffice, from scratch 6–8.
const MAX_SWEEPS: usize = 12;

/// Below this second/largest singular value the SVD path answers: it decides the degenerate
/// cases ([`DEGENERATE_GAP`], ten times smaller, where both agree to ~ε).
const DEFER_GAP: f64 = 10.0 * DEGENERATE_GAP;

/// The smallest right singular vector of the matrix of `rows`, its conditioning, and the
/// right singular basis (rows), from the previous basis `basis` (rows). `None` if the sweeps
/// do not converge or the system is (nearly) degenerate: the SVD path decides it.
pub(super) fn smallest_right_singular<const N: usize>(
    rows: &[[f64; N]],
    basis: &Square<N>,
) -> Option<([f64; N], Conditioning, Square<N>)> {
    let r = triangular_factor(rows);
    // Rows of `b` are the columns of R Eᵀ: b[j][i] = E_j · R_i.
    let mut b: Square<N> = std::array::from_fn(|j| std::array::from_fn(|i| dot(&basis[j], &r[i])));
    let mut v = *basis;
    let converged = (0..MAX_SWEEPS).any(|_| !sweep(&mut b, &mut v));
    if !converged {
        return None;
    }
    let sigma: [f64; N] = std::array::from_fn(|k| dot(&b[k], &b[k]).sqrt());
    let order = by_size(&sigma);
    let (smallest, second, largest) = (sigma[order[0]], sigma[order[1]], sigma[order[N - 1]]);
    if !(largest > 0.0 && largest.is_finite() && second >= DEFER_GAP * largest) {
        return None;
    }
    let x = v[order[0]];
    let norm = dot(&x, &x).sqrt();
    let conditioning = Conditioning {
        largest,
        second,
        smallest,
    };
    Some((x.map(|xk| xk / norm), conditioning, v))
}

/// The upper-triangular R (N × N; zero rows past the system's) of A = QR, A's rows `rows`,
/// by Householder reflections on A's columns (stored contiguously, `m` values each).
fn triangular_factor<const N: usize>(rows: &[[f64; N]]) -> Square<N> {
    let m = rows.len();
    let mut storage = smallvec::SmallVec::<[f64; 64 * 8]>::from_elem(0.0, m * N);
    let a = storage.as_mut_slice();
    for (j, column) in a.chunks_exact_mut(m.max(1)).enumerate() {
        for (x, row) in column.iter_mut().zip(rows) {
            *x = row[j];
        }
    }
    let mut r = [[0.0; N]; N];
    for k in 0..N.min(m) {
        let (done, rest) = a.split_at_mut((k + 1) * m);
        let x = &mut done[k * m + k..];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        // v = x − α e₁, α of the opposite sign to x₁ (no cancellation): vᵀv = 2‖x‖(‖x‖ + |x₁|).
        let alpha = -norm.copysign(x[0]);
        let vv = 2.0 * norm * (norm + x[0].abs());
        x[0] -= alpha;
        r[k][k] = alpha;
        for (j, column) in (k + 1..N).zip(rest.chunks_exact_mut(m)) {
            let y = &mut column[k..];
            if vv > 0.0 {
                let f = 2.0 * x.iter().zip(&*y).map(|(v, y)| v * y).sum::<f64>() / vv;
                y.iter_mut().zip(&*x).for_each(|(y, v)| *y -= f * v);
            }
            r[k][j] = y[0];
        }
    }
    r
}

/// One cyclic sweep of one-sided Jacobi over the columns (rows of `b`), each rotation also
/// applied to the basis `v`; whether any pair was rotated. The squared norms are updated
/// with each rotation (exact in exact arithmetic) instead of recomputed.
fn sweep<const N: usize>(b: &mut Square<N>, v: &mut Square<N>) -> bool {
    let mut norms: [f64; N] = std::array::from_fn(|k| dot(&b[k], &b[k]));
    let mut rotated = false;
    for p in 0..N {
        for q in p + 1..N {
            let (alpha, beta, gamma) = (norms[p], norms[q], dot(&b[p], &b[q]));
            if gamma.abs() <= ORTHOGONAL * (alpha * beta).sqrt() {
                continue;
            }
            // The rotation that makes columns p and q orthogonal (the smaller angle).
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = c * t;
            if s == 0.0 {
                continue;
            }
            turn_rows(b, (p, q), (c, s));
            turn_rows(v, (p, q), (c, s));
            (norms[p], norms[q]) = (alpha - t * gamma, beta + t * gamma);
            rotated = true;
        }
    }
    rotated
}

/// Indices of `values` from the smallest up.
fn by_size<const N: usize>(values: &[f64; N]) -> [usize; N] {
    let mut order: [usize; N] = std::array::from_fn(|k| k);
    order.sort_unstable_by(|&i, &j| values[i].total_cmp(&values[j]));
    order
}

#[cfg(test)]
mod tests {
    use super::super::normal::identity;
    use super::*;
    use nalgebra::DMatrix;

    /// Rows of a random-looking m × 6 matrix with singular values spread over `spread`.
    fn rows(m: usize, spread: f64) -> Vec<[f64; 6]> {
        let mut s: u64 = 7;
        let mut next = move || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        (0..m)
            .map(|_| std::array::from_fn(|j| next() * spread.powf(j as f64 / 5.0)))
            .collect()
    }

    fn matrix(rows: &[[f64; 6]]) -> DMatrix<f64> {
        DMatrix::from_fn(rows.len(), 6, |i, j| rows[i][j])
    }

    #[test]
    fn the_triangular_factor_keeps_the_gram_matrix() {
        for (m, spread) in [(30, 1.0), (7, 1e-6), (5, 1.0)] {
            let a = rows(m, spread);
            let r = triangular_factor(&a);
            let r = DMatrix::from_fn(6, 6, |i, j| r[i][j]);
            assert!(r.lower_triangle() == DMatrix::from_diagonal(&r.diagonal()));
            let (want, got) = (matrix(&a).transpose() * matrix(&a), r.transpose() * &r);
            assert!((want - got).norm() < 1e-14, "{m} rows");
        }
    }

    #[test]
    fn the_singular_values_are_the_svds_from_any_basis() {
        for spread in [1.0, 1e-3, 1e-8] {
            let a = rows(30, spread);
            let mut want: Vec<f64> = matrix(&a)
                .svd(false, false)
                .singular_values
                .as_slice()
                .to_vec();
            want.sort_by(f64::total_cmp);
            let (x, c, v) = smallest_right_singular(&a, &identity()).expect("converges");
            for (got, want) in [
                (c.smallest, want[0]),
                (c.second, want[1]),
                (c.largest, want[5]),
            ] {
                assert!(
                    (got - want).abs() <= 1e-13 * want,
                    "{got} vs {want} ({spread})"
                );
            }
            // ‖A x‖ is the smallest singular value, and the basis stays orthonormal.
            let ax = (matrix(&a) * nalgebra::DVector::from_row_slice(&x)).norm();
            assert!(
                (ax - want[0]).abs() <= 1e-13 * want[0],
                "{ax} vs {}",
                want[0]
            );
            let v = DMatrix::from_fn(6, 6, |i, j| v[i][j]);
            assert!((&v * v.transpose() - DMatrix::identity(6, 6)).norm() < 1e-14);
        }
    }

    #[test]
    fn a_degenerate_system_is_left_to_the_svd() {
        let mut a = rows(30, 1.0);
        for r in &mut a {
            (r[4], r[5]) = (0.0, 0.0);
        }
        assert!(smallest_right_singular(&a, &identity()).is_none());
    }
}
