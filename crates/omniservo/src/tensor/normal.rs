//! The estimators' warm path: the normal equations AᵀA of the system (2) accumulated straight
//! from the rows, rotated into the eigenbasis of the previous estimate's system, and
//! diagonalized there by a sweep or two of cyclic Jacobi (fixed size, no allocation). Squaring
//! A squares its condition number, so below [`TRUSTED_GAP`] the caller answers with the SVD
//! path instead, which stays the reference and decides every degenerate case.

use super::estimate::{Conditioning, Estimate};
use super::Tensor1D;

/// second/largest singular value above which the normal equations are trusted: their
/// eigenvalues then carry ≥ 8 of the SVD's digits (relative error ε / gap²).
pub(super) const TRUSTED_GAP: f64 = 1e-4;

/// Jacobi sweeps at most; from a warm basis 2–3 suffice, from scratch 5–7.
const MAX_SWEEPS: usize = 10;

/// A square matrix as rows.
pub(super) type Square<const N: usize> = [[f64; N]; N];

/// The identity.
pub(super) fn identity<const N: usize>() -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| f64::from(u8::from(i == j))))
}

/// The smallest right singular vector of the matrix whose rows `rows` yields, its
/// conditioning, and the eigenbasis (columns of the returned matrix) of AᵀA, from the
/// previous eigenbasis `basis`. `None` where the normal equations cannot be trusted.
pub(super) fn smallest_right_singular<const N: usize>(
    rows: &[[f64; N]],
    basis: &Square<N>,
) -> Option<([f64; N], Conditioning, Square<N>)> {
    let gram = gram(rows);
    // M' = Vᵀ M V: nearly diagonal when V is the last system's eigenbasis.
    let rotated = product(&transpose(basis), &product(&gram, basis));
    let (values, w) = jacobi_eigen(rotated)?;
    let basis = product(basis, &w);
    let mut order: [usize; N] = std::array::from_fn(|k| k);
    order.sort_unstable_by(|&i, &j| values[i].total_cmp(&values[j]));
    let (largest, second) = (values[order[N - 1]], values[order[1]]);
    if !(largest > 0.0 && second >= TRUSTED_GAP * TRUSTED_GAP * largest) {
        return None;
    }
    let x: [f64; N] = std::array::from_fn(|k| basis[k][order[0]]);
    // ‖A x‖ from the rows: no cancellation, unlike xᵀ AᵀA x.
    let smallest = rows.iter().map(|r| dot(r, &x).powi(2)).sum::<f64>().sqrt();
    let conditioning = Conditioning {
        largest: largest.sqrt(),
        second: second.sqrt(),
        smallest,
    };
    (x.iter().all(|v| v.is_finite()) && smallest.is_finite()).then_some((x, conditioning, basis))
}

/// An estimate from `rows` warm-started from `warm` (updated): the tensor of the normal
/// equations' null vector (`tensor` maps its coordinates to the eight elements), else what
/// `svd` answers with its eigenbasis.
pub(super) fn solve_warm<const N: usize>(
    rows: &[[f64; N]],
    warm: &mut Option<Square<N>>,
    tensor: impl Fn(&[f64; N]) -> Tensor1D,
    svd: impl FnOnce() -> (Estimate, Square<N>),
) -> Estimate {
    let fast = warm
        .as_ref()
        .and_then(|basis| smallest_right_singular(rows, basis));
    let (estimate, basis) = match fast {
        Some((x, conditioning, basis)) => (
            Estimate {
                tensor: tensor(&x),
                conditioning,
            },
            basis,
        ),
        None => svd(),
    };
    *warm = Some(basis);
    estimate
}

/// AᵀA of the rows (whole rows at a time, which vectorizes better than a triangle).
fn gram<const N: usize>(rows: &[[f64; N]]) -> Square<N> {
    let mut m = [[0.0; N]; N];
    for r in rows {
        for (mi, ri) in m.iter_mut().zip(r) {
            for (mij, rj) in mi.iter_mut().zip(r) {
                *mij += ri * rj;
            }
        }
    }
    m
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn transpose<const N: usize>(a: &Square<N>) -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

fn product<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..N).map(|k| a[i][k] * b[k][j]).sum()))
}

/// Eigenvalues and eigenvectors (columns) of a symmetric matrix by Jacobi rotations, in
/// rounds of disjoint pairs (round-robin order: the rotations of a round do not wait on each
/// other): accurate to ε‖M‖, and quadratically convergent from a nearly diagonal start, which
/// is what a warm basis gives. Hand-written: nalgebra's fixed-size solver (tridiagonal form,
/// then QR) cannot start from a known basis. `None` if it does not converge.
pub(super) fn jacobi_eigen<const N: usize>(mut a: Square<N>) -> Option<([f64; N], Square<N>)> {
    // Rows of `v` are the eigenvectors while rotating.
    let mut v = identity::<N>();
    let scale: f64 = (0..N).map(|k| a[k][k].abs()).sum();
    if !scale.is_finite() {
        return None;
    }
    let tiny = f64::EPSILON * scale;
    let rounds = N + N % 2 - 1;
    for _ in 0..MAX_SWEEPS {
        if !a.iter().flatten().all(|x| x.is_finite()) {
            return None;
        }
        if eigenvalues_settled(&a, tiny) {
            // What is left moves the eigenvalues by < ε‖M‖; the smallest one's vector is
            // polished by the rotations of its own row alone.
            let p0 = (0..N).min_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))?;
            // Until its vector moves by < 1e-15 (element over the diagonal gap), at most 3.
            let coupled = |a: &Square<N>| {
                (0..N).any(|q| q != p0 && a[p0][q].abs() > 1e-15 * (a[q][q] - a[p0][p0]).abs())
            };
            for _ in 0..3 {
                if !coupled(&a) {
                    break;
                }
                for q in (0..N).filter(|&q| q != p0) {
                    rotate(&mut a, &mut v, (p0.min(q), p0.max(q)), tiny);
                }
            }
            return Some((std::array::from_fn(|k| a[k][k]), transpose(&v)));
        }
        for round in 0..rounds {
            for (p, q) in round_robin::<N>(round) {
                rotate(&mut a, &mut v, (p.min(q), p.max(q)), tiny);
            }
        }
    }
    None
}

/// Whether every off-diagonal element moves the eigenvalues by less than ε‖M‖ (`tiny`):
/// a_pq² ≤ tiny · |a_pp − a_qq| (its second-order effect), or a_pq ≤ tiny.
fn eigenvalues_settled<const N: usize>(a: &Square<N>, tiny: f64) -> bool {
    (0..N).all(|p| {
        (p + 1..N).all(|q| {
            let e = a[p][q].abs();
            e <= tiny || e * e <= tiny * (a[p][p] - a[q][q]).abs()
        })
    })
}

/// The disjoint pairs of round `round` of a round-robin over N indices (circle method; with N
/// odd, the pairs with a virtual index N are left out). Each pair once per N − 1 rounds (N
/// rounds when N is odd).
fn round_robin<const N: usize>(round: usize) -> impl Iterator<Item = (usize, usize)> {
    let m = N + N % 2;
    // Position k of the circle holds index 0 at k = 0, else 1 + (k − 1 + round) mod (m − 1).
    let at = move |k: usize| {
        if k == 0 {
            0
        } else {
            1 + (k - 1 + round) % (m - 1)
        }
    };
    (0..m / 2)
        .map(move |k| (at(k), at(m - 1 - k)))
        .filter(|&(p, q)| p < N && q < N)
}

/// One Jacobi rotation in the (p, q) plane that zeroes a[p][q] (full symmetric storage), and
/// its accumulation into the eigenvectors (rows of `v`). An element far below `tiny` is
/// zeroed without rotating.
fn rotate<const N: usize>(a: &mut Square<N>, v: &mut Square<N>, (p, q): (usize, usize), tiny: f64) {
    let apq = a[p][q];
    let gap = a[q][q] - a[p][p];
    // The rotation's tangent: t ≈ apq / gap when the element is small against the diagonal
    // gap (a warm start's case; series exact to double precision), else the stable formula.
    let t = if 1e4 * apq.abs() < gap.abs() {
        let r = apq / gap;
        r * (1.0 - r * r)
    } else {
        let theta = gap / (2.0 * apq);
        theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
    };
    if t.abs() < 1e-17 || apq.abs() <= tiny * 1e-3 {
        a[p][q] = 0.0;
        a[q][p] = 0.0;
        return;
    }
    // c = 1/√(1 + t²), by its series for small t.
    let t2 = t * t;
    let c = if t2 < 1e-8 {
        1.0 - t2 * (0.5 - 0.375 * t2)
    } else {
        1.0 / (t2 + 1.0).sqrt()
    };
    let s = t * c;
    let (app, aqq) = (a[p][p], a[q][q]);
    let (rp, rq) = (a[p], a[q]);
    for k in 0..N {
        a[p][k] = c * rp[k] - s * rq[k];
        a[q][k] = s * rp[k] + c * rq[k];
    }
    // Columns p and q are rows p and q by symmetry, but for the 2×2 block itself.
    let (rp, rq) = (a[p], a[q]);
    for (row, (ep, eq)) in a.iter_mut().zip(rp.into_iter().zip(rq)) {
        (row[p], row[q]) = (ep, eq);
    }
    a[p][p] = app - t * apq;
    a[q][q] = aqq + t * apq;
    a[p][q] = 0.0;
    a[q][p] = 0.0;
    let (vp, vq) = (v[p], v[q]);
    for k in 0..N {
        v[p][k] = c * vp[k] - s * vq[k];
        v[q][k] = s * vp[k] + c * vq[k];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Q diag(λ) Qᵀ for a product of plane rotations Q: a symmetric matrix with known
    /// eigenvalues.
    fn known(values: [f64; 6]) -> Square<6> {
        let mut q = identity::<6>();
        for (k, a) in [0.3, -1.1, 0.7, 2.0, -0.4].iter().enumerate() {
            let mut r = identity::<6>();
            let (s, c) = f64::sin_cos(*a);
            (r[k][k], r[k + 1][k + 1], r[k][k + 1], r[k + 1][k]) = (c, c, -s, s);
            q = product(&q, &r);
        }
        let d: Square<6> =
            std::array::from_fn(|i| std::array::from_fn(|j| if i == j { values[i] } else { 0.0 }));
        product(&q, &product(&d, &transpose(&q)))
    }

    #[test]
    fn jacobi_finds_known_eigenpairs() {
        let values = [4.0, 1e-3, 2.5, 7.0, 0.5, 3.0];
        let m = known(values);
        let (got, vectors) = jacobi_eigen(m).unwrap();
        let (mut a, mut b) = (got, values);
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-13, "{a:?} vs {b:?}");
        }
        let mv = product(&m, &vectors);
        for k in 0..6 {
            for i in 0..6 {
                assert!((mv[i][k] - vectors[i][k] * got[k]).abs() < 1e-13);
            }
        }
        let gram = product(&transpose(&vectors), &vectors);
        for (i, row) in gram.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert!((x - f64::from(u8::from(i == j))).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn round_robin_meets_every_pair_once() {
        fn check<const N: usize>() {
            let rounds = N + N % 2 - 1;
            let mut seen = std::collections::BTreeSet::new();
            for r in 0..rounds {
                let pairs: Vec<_> = round_robin::<N>(r).collect();
                let mut used: Vec<usize> = pairs.iter().flat_map(|&(p, q)| [p, q]).collect();
                used.sort_unstable();
                used.dedup();
                assert_eq!(used.len(), 2 * pairs.len(), "{N}: round {r} not disjoint");
                seen.extend(pairs.into_iter().map(|(p, q)| (p.min(q), p.max(q))));
            }
            assert_eq!(seen.len(), N * (N - 1) / 2, "{N}");
        }
        check::<6>();
        check::<8>();
        check::<5>();
    }

    /// Gram matrices of pseudo-random rows, from the identity and from a nearby eigenbasis:
    /// nalgebra's eigenvalues.
    #[test]
    fn jacobi_matches_nalgebra_on_gram_matrices() {
        let mut seed = 1u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..200 {
            let rows: Vec<[f64; 6]> = (0..10 + case % 40)
                .map(|_| std::array::from_fn(|_| next()))
                .collect();
            let m = gram(&rows);
            let want =
                nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| m[i][j]).symmetric_eigenvalues();
            let mut want: Vec<f64> = want.iter().copied().collect();
            want.sort_by(f64::total_cmp);
            let (mut got, v) = jacobi_eigen(m).unwrap();
            got.sort_by(f64::total_cmp);
            for (a, b) in got.iter().zip(&want) {
                assert!(
                    (a - b).abs() < 1e-12 * want[5],
                    "case {case}: {got:?} vs {want:?}"
                );
            }
            // From that basis, for the rows slightly moved.
            let moved: Vec<[f64; 6]> = rows.iter().map(|r| r.map(|x| x + 1e-3 * next())).collect();
            let m2 = gram(&moved);
            let (mut warm, _) = jacobi_eigen(product(&transpose(&v), &product(&m2, &v))).unwrap();
            warm.sort_by(f64::total_cmp);
            let want2 =
                nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| m2[i][j]).symmetric_eigenvalues();
            let mut want2: Vec<f64> = want2.iter().copied().collect();
            want2.sort_by(f64::total_cmp);
            for (a, b) in warm.iter().zip(&want2) {
                assert!(
                    (a - b).abs() < 1e-12 * want2[5],
                    "case {case} warm: {warm:?} vs {want2:?}"
                );
            }
        }
    }

    #[test]
    fn non_finite_input_is_refused() {
        let mut m = known([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        (m[0][3], m[3][0]) = (f64::NAN, f64::NAN);
        assert!(jacobi_eigen(m).is_none());
        (m[0][3], m[3][0]) = (0.0, 0.0);
        m[2][2] = f64::INFINITY;
        assert!(jacobi_eigen(m).is_none());
    }
}
