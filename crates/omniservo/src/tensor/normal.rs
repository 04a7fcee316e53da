//! The estimators' warm path: the normal equations AᵀA of the system (2) accumulated straight
//! from the rows, rotated into the eigenbasis of the previous estimate's system, and
//! diagonalized there by a sweep or two of cyclic Jacobi (fixed size, no allocation). Squaring
//! A squares its condition number, so below [`TRUSTED_GAP`] one-sided Jacobi answers instead
//! (`one_sided.rs`), and the SVD path, which stays the reference, decides every degenerate
//! case.

use super::estimate::{Conditioning, Estimate};
use super::Tensor1D;

/// second/largest singular value above which the normal equations are trusted: their
/// eigenvalues then carry ≥ 8 of the SVD's digits (relative error ε / gap²).
pub(super) const TRUSTED_GAP: f64 = 1e-4;

/// Relative change of each eigenvalue that the off-diagonal elements left may still make:
/// singular values to 5e-11, far inside what the SVD reference is tested against (1e-8).
/// From a warm basis one sweep reaches it (the elements left are of order δ², δ ≈ 1e-3).
const RELATIVE: f64 = 1e-10;

/// Error of the smallest eigenvalue's vector up to which first-order perturbation stands in
/// for the rotations of its row: the tensor to 1e-11, against 1e-9 promised.
const FIRST_ORDER: f64 = 1e-11;

/// Jacobi sweeps at most; from a warm basis 2–3 suffice, from scratch 5–7.
const MAX_SWEEPS: usize = 10;

/// A square matrix as rows.
pub(super) type Square<const N: usize> = [[f64; N]; N];

/// The identity.
pub(super) fn identity<const N: usize>() -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| f64::from(u8::from(i == j))))
}

/// The smallest right singular vector of the matrix whose rows `rows` yields, its
/// conditioning, and the eigenbasis (eigenvectors as rows) of AᵀA, from the previous
/// eigenbasis `basis` (rows too). `None` where the normal equations cannot be trusted.
pub(super) fn smallest_right_singular<const N: usize>(
    rows: &[[f64; N]],
    basis: &Square<N>,
) -> Option<([f64; N], Conditioning, Square<N>)> {
    // E M Eᵀ: nearly diagonal when E is the last system's eigenbasis.
    let rotated = congruence(&gram(rows), basis);
    let (values, basis, x) = jacobi_eigen_from(rotated, *basis)?;
    let (second, largest) = second_and_largest(&values);
    if !(largest > 0.0 && second >= TRUSTED_GAP * TRUSTED_GAP * largest) {
        return None;
    }
    // ‖A x‖ from the rows: no cancellation, unlike xᵀ AᵀA x.
    let smallest = rows.iter().map(|r| dot(r, &x).powi(2)).sum::<f64>().sqrt();
    let conditioning = Conditioning {
        largest: largest.sqrt(),
        second: second.sqrt(),
        smallest,
    };
    (x.iter().all(|v| v.is_finite()) && smallest.is_finite()).then_some((x, conditioning, basis))
}

/// The second-smallest and the largest of `values` (N ≥ 2), by one pass instead of a sort.
fn second_and_largest<const N: usize>(values: &[f64; N]) -> (f64, f64) {
    let (mut lo, mut second, mut hi) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &v in values {
        if v < lo {
            (lo, second) = (v, lo);
        } else if v < second {
            second = v;
        }
        hi = hi.max(v);
    }
    (second, hi)
}

/// What the next warm estimate starts from: the last system's eigenbasis (rows), and whether
/// its normal equations were well enough conditioned to try them again (a gap at least twice
/// [`TRUSTED_GAP`]: the gap moves little from one period to the next, so one below it
/// goes straight to one-sided Jacobi instead of failing the normal equations first).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Warm<const N: usize> {
    basis: Square<N>,
    normal: bool,
}

/// An estimate from `rows` warm-started from `warm` (updated): the tensor of the normal
/// equations' null vector (`tensor` maps its coordinates to the eight elements), else of
/// one-sided Jacobi's ([`super::one_sided`]), else what `svd` answers with its eigenbasis.
pub(super) fn solve_warm<const N: usize>(
    rows: &[[f64; N]],
    warm: &mut Option<Warm<N>>,
    tensor: impl Fn(&[f64; N]) -> Tensor1D,
    svd: impl FnOnce() -> (Estimate, Square<N>),
) -> Estimate {
    let fast = warm.as_ref().and_then(|w| {
        w.normal
            .then(|| smallest_right_singular(rows, &w.basis))
            .flatten()
            .or_else(|| super::one_sided::smallest_right_singular(rows, &w.basis))
    });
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
    let normal = estimate.conditioning.gap() >= 2.0 * TRUSTED_GAP;
    *warm = Some(Warm { basis, normal });
    estimate
}

/// `f` of the rows `row` makes of `items`, kept on the stack for the loop's usual sizes (no
/// allocation per estimate, no storage initialized twice).
pub(super) fn with_rows<T, const N: usize, R>(
    items: &[T],
    row: impl Fn(&T) -> [f64; N],
    f: impl FnOnce(&[[f64; N]]) -> R,
) -> R {
    let mut rows = smallvec::SmallVec::<[[f64; N]; 64]>::new();
    rows.extend(items.iter().map(row));
    f(&rows)
}

/// AᵀA of the rows: the upper triangle accumulated (it stays in registers), then mirrored.
/// Compiled for AVX2 too, chosen at run time: the pairs of a row are summed four lanes at a
/// time, each sum in the same order, so every CPU gets the same bits.
#[cfg_attr(
    not(omniservo_scalar),
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))
)]
fn gram<const N: usize>(rows: &[[f64; N]]) -> Square<N> {
    let mut m = [[0.0; N]; N];
    for r in rows {
        for i in 0..N {
            for j in i..N {
                m[i][j] += r[i] * r[j];
            }
        }
    }
    mirror_upper(&m)
}

/// The symmetric matrix of `m`'s upper triangle.
fn mirror_upper<const N: usize>(m: &Square<N>) -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| m[i.min(j)][i.max(j)]))
}

pub(super) fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// E M Eᵀ for symmetric M and E's rows `e`: M Eᵀ first, each element summed in the order of
/// the plain product, a row of the result at a time (four lanes under AVX2, chosen at run
/// time; the same bits on every CPU).
#[cfg_attr(
    not(omniservo_scalar),
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))
)]
fn congruence<const N: usize>(m: &Square<N>, e: &Square<N>) -> Square<N> {
    let mut et = [[0.0; N]; N];
    for (j, row) in e.iter().enumerate() {
        for (l, x) in row.iter().enumerate() {
            et[l][j] = *x;
        }
    }
    let mut me = [[0.0; N]; N];
    for (out, mk) in me.iter_mut().zip(m) {
        for (x, etl) in mk.iter().zip(&et) {
            for (o, y) in out.iter_mut().zip(etl) {
                *o += x * y;
            }
        }
    }
    let mut r = [[0.0; N]; N];
    for (out, ei) in r.iter_mut().zip(e) {
        for (x, mek) in ei.iter().zip(&me) {
            for (o, y) in out.iter_mut().zip(mek) {
                *o += x * y;
            }
        }
    }
    r
}

fn transpose<const N: usize>(a: &Square<N>) -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

#[cfg(test)]
fn product<const N: usize>(a: &Square<N>, b: &Square<N>) -> Square<N> {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..N).map(|k| a[i][k] * b[k][j]).sum()))
}

/// Eigenvalues, eigenvectors (rows) and the smallest eigenvalue's vector of a symmetric
/// matrix by Jacobi rotations, in rounds of disjoint pairs (round-robin order: the rotations
/// of a round do not wait on each other): eigenvalues to [`RELATIVE`] (or ε‖M‖), the
/// smallest one's vector to 1e-12; quadratically convergent from a nearly diagonal start,
/// which is what a warm basis gives. Hand-written: nalgebra's fixed-size solver (tridiagonal form,
/// then QR) cannot start from a known basis. `None` if it does not converge.
#[cfg(test)]
pub(super) fn jacobi_eigen<const N: usize>(
    a: Square<N>,
) -> Option<([f64; N], Square<N>, [f64; N])> {
    jacobi_eigen_from(a, identity())
}

/// The vector of the smallest eigenvalue (diagonal `p0`) once the others have settled, from
/// V's rows `v`. Where its row's elements are small against their diagonal gaps (ratio r ≤
/// 1e-6, a warm start's case), first-order perturbation gives it to r² ≤ 1e-12 without a
/// rotation; else the rotations of its own row, until they move it by < 1e-15 (at most three
/// rounds): once that row is zero, it is an eigenvector exactly.
fn smallest_vector<const N: usize>(
    a: &mut Square<N>,
    v: &mut Square<N>,
    p0: usize,
    tiny: f64,
) -> [f64; N] {
    let ratio = |a: &Square<N>, q: usize| {
        if q == p0 {
            0.0
        } else {
            a[p0][q] / (a[p0][p0] - a[q][q])
        }
    };
    // The first-order vector's error: r² from its own row, r κ from the other rows'
    // elements left (κ: their sum over the gap to the smallest eigenvalue).
    let ratios: [f64; N] = std::array::from_fn(|q| ratio(a, q));
    let r = ratios.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    let kappa = (0..N)
        .filter(|&q| q != p0)
        .map(|q| {
            let coupling: f64 = (0..N)
                .filter(|&k| k != q && k != p0)
                .map(|k| a[q][k].abs())
                .sum();
            coupling / (a[q][q] - a[p0][p0]).abs()
        })
        .fold(0.0, f64::max);
    if r * (r + kappa) <= FIRST_ORDER {
        let mut x = v[p0];
        for (c, vq) in ratios.iter().zip(v.iter()) {
            for (xk, vqk) in x.iter_mut().zip(vq) {
                *xk += c * vqk;
            }
        }
        let norm = dot(&x, &x).sqrt();
        return x.map(|xk| xk / norm);
    }
    for _ in 0..3 {
        if (0..N).all(|q| ratio(a, q).abs() <= 1e-15) {
            break;
        }
        for q in 0..N {
            if ratio(a, q).abs() > 1e-15 {
                rotate(a, v, (p0.min(q), p0.max(q)), tiny);
            }
        }
    }
    v[p0]
}

/// [`jacobi_eigen`] of E M Eᵀ given `v0` = E: the eigenvalues, the eigenvectors of M itself
/// (rows; the rotations accumulated straight into E's rows), and the smallest eigenvalue's
/// vector to ~1e-12 (see [`smallest_vector`]). Sweeps stop once every eigenvalue but the
/// smallest is within ε‖M‖ or [`RELATIVE`].
fn jacobi_eigen_from<const N: usize>(
    mut a: Square<N>,
    v0: Square<N>,
) -> Option<([f64; N], Square<N>, [f64; N])> {
    // Rows of `v` are the eigenvectors while rotating.
    let mut v = v0;
    let scale: f64 = (0..N).map(|k| a[k][k].abs()).sum();
    if !scale.is_finite() {
        return None;
    }
    let tiny = f64::EPSILON * scale;
    for _ in 0..MAX_SWEEPS {
        if !a.iter().flatten().all(|x| x.is_finite()) {
            return None;
        }
        let p0 = (0..N).min_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))?;
        if eigenvalues_settled(&a, tiny, p0) {
            let smallest = smallest_vector(&mut a, &mut v, p0, tiny);
            return Some((std::array::from_fn(|k| a[k][k]), v, smallest));
        }
        sweep(&mut a, &mut v, tiny);
    }
    None
}

/// One cyclic sweep: every pair once, round by round.
#[cfg_attr(
    not(omniservo_scalar),
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))
)]
fn sweep<const N: usize>(a: &mut Square<N>, v: &mut Square<N>, tiny: f64) {
    for round in 0..N + N % 2 - 1 {
        rotate_round(a, v, round, tiny);
    }
}

/// Whether every off-diagonal element moves the eigenvalues by less than ε‖M‖ (`tiny`) or
/// by less than [`RELATIVE`] of each (a_pq² against the diagonal gap, its second-order
/// effect). The smallest eigenvalue, which nothing reads, is left out: its vector is polished
/// afterwards.
fn eigenvalues_settled<const N: usize>(a: &Square<N>, tiny: f64, smallest: usize) -> bool {
    (0..N).all(|p| {
        (p + 1..N).all(|q| {
            let e = a[p][q].abs();
            let (app, aqq) = (a[p][p].abs(), a[q][q].abs());
            let size = match (p == smallest, q == smallest) {
                (true, _) => aqq,
                (_, true) => app,
                _ => app.min(aqq),
            };
            e <= tiny || e * e <= tiny.max(RELATIVE * size) * (a[p][p] - a[q][q]).abs()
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

/// One Jacobi rotation: the plane (p < q), its cosine and sine, and the diagonal's shift t·a_pq.
#[derive(Clone, Copy)]
struct Plane {
    p: usize,
    q: usize,
    c: f64,
    s: f64,
    shift: f64,
}

impl Plane {
    /// No rotation (it leaves every element as it is, to the bit).
    const NONE: Self = Self {
        p: 0,
        q: 0,
        c: 1.0,
        s: 0.0,
        shift: 0.0,
    };

    /// The rotation in the (p, q) plane that zeroes a[p][q]; `NONE` in that plane for an
    /// element far below `tiny` or a rotation below 1e-17 (the element is zeroed only).
    fn zeroing<const N: usize>(a: &Square<N>, (p, q): (usize, usize), tiny: f64) -> Self {
        let apq = a[p][q];
        let gap = a[q][q] - a[p][p];
        // The tangent: t ≈ apq / gap when the element is small against the diagonal gap (a
        // warm start's case; series exact to double precision), else the stable formula.
        let t = if 1e4 * apq.abs() < gap.abs() {
            let r = apq / gap;
            r * (1.0 - r * r)
        } else {
            let theta = gap / (2.0 * apq);
            theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
        };
        if t.abs() < 1e-17 || apq.abs() <= tiny * 1e-3 {
            return Self { p, q, ..Self::NONE };
        }
        // c = 1/√(1 + t²), by its series for small t.
        let t2 = t * t;
        let c = if t2 < 1e-8 {
            1.0 - t2 * (0.5 - 0.375 * t2)
        } else {
            1.0 / (t2 + 1.0).sqrt()
        };
        Self {
            p,
            q,
            c,
            s: t * c,
            shift: t * apq,
        }
    }

    /// Rows p and q of `m` turned: row p ← c·p − s·q, row q ← s·p + c·q.
    fn turn_rows<const N: usize>(&self, m: &mut Square<N>) {
        turn_rows(m, (self.p, self.q), (self.c, self.s));
    }

    /// The 2×2 block of the rotated matrix exactly: the diagonal shifted, the element zero.
    fn settle<const N: usize>(&self, a: &mut Square<N>, (app, aqq): (f64, f64)) {
        let (p, q) = (self.p, self.q);
        a[p][p] = app - self.shift;
        a[q][q] = aqq + self.shift;
        a[p][q] = 0.0;
        a[q][p] = 0.0;
    }
}

/// Rows p and q of `m` turned by cosine c and sine s: row p ← c·p − s·q, row q ← s·p + c·q.
#[inline(always)]
pub(super) fn turn_rows<const N: usize>(
    m: &mut Square<N>,
    (p, q): (usize, usize),
    (c, s): (f64, f64),
) {
    let (rp, rq) = (m[p], m[q]);
    for k in 0..N {
        m[p][k] = c * rp[k] - s * rq[k];
        m[q][k] = s * rp[k] + c * rq[k];
    }
}

/// One Jacobi rotation in the (p, q) plane that zeroes a[p][q] (full symmetric storage), and
/// its accumulation into the eigenvectors (rows of `v`).
fn rotate<const N: usize>(a: &mut Square<N>, v: &mut Square<N>, pair: (usize, usize), tiny: f64) {
    let plane = Plane::zeroing(a, pair, tiny);
    let diagonal = (a[plane.p][plane.p], a[plane.q][plane.q]);
    plane.turn_rows(a);
    // Columns p and q are rows p and q by symmetry, but for the 2×2 block itself.
    let (rp, rq) = (a[plane.p], a[plane.q]);
    for (row, (ep, eq)) in a.iter_mut().zip(rp.into_iter().zip(rq)) {
        (row[plane.p], row[plane.q]) = (ep, eq);
    }
    plane.settle(a, diagonal);
    plane.turn_rows(v);
}

/// The rotations of one round-robin round (disjoint pairs) at once: each plane from the
/// matrix before the round, then Jᵀ A J as row turns, a transpose, row turns again (all of
/// a row's work in one pass, instead of a row and a column per rotation), the blocks settled
/// exactly and the upper triangle mirrored. The same rotations as [`rotate`] one by one.
#[inline(always)]
fn rotate_round<const N: usize>(a: &mut Square<N>, v: &mut Square<N>, round: usize, tiny: f64) {
    const { assert!(N <= 8, "a round holds at most four planes") };
    let mut planes = [Plane::NONE; 4];
    let mut diagonals = [(0.0, 0.0); 4];
    let mut n = 0;
    for (p, q) in round_robin::<N>(round) {
        planes[n] = Plane::zeroing(a, (p.min(q), p.max(q)), tiny);
        diagonals[n] = (a[planes[n].p][planes[n].p], a[planes[n].q][planes[n].q]);
        n += 1;
    }
    let planes = &planes[..n];
    for plane in planes {
        plane.turn_rows(a);
    }
    *a = transpose(a);
    for plane in planes {
        plane.turn_rows(a);
        plane.turn_rows(v);
    }
    for (plane, &diagonal) in planes.iter().zip(&diagonals) {
        plane.settle(a, diagonal);
    }
    *a = mirror_upper(a);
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

    /// Whether two eigenvalue lists agree to what the solver promises: each to 1e-9 of
    /// itself (five pairs at [`RELATIVE`] each, with margin), or 1e-12 of the largest.
    fn eigenvalues_agree(got: &[f64], want: &[f64]) -> bool {
        let (mut a, mut b) = (got.to_vec(), want.to_vec());
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        let largest = b[b.len() - 1];
        a.iter()
            .zip(&b)
            .all(|(x, y)| (x - y).abs() <= 1e-9 * y.abs() + 1e-12 * largest)
    }

    /// ‖M x − λ x‖ for a unit x.
    fn eigen_residual(m: &Square<6>, x: &[f64; 6], lambda: f64) -> f64 {
        let mx: [f64; 6] = std::array::from_fn(|i| dot(&m[i], x));
        mx.iter()
            .zip(x)
            .map(|(a, b)| (a - lambda * b).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn jacobi_finds_known_eigenpairs() {
        let values = [4.0, 1e-3, 2.5, 7.0, 0.5, 3.0];
        let m = known(values);
        let (got, vectors, smallest) = jacobi_eigen(m).unwrap();
        assert!(eigenvalues_agree(&got, &values), "{got:?} vs {values:?}");
        // The smallest eigenvalue's vector exactly; the others to √RELATIVE.
        assert!(eigen_residual(&m, &smallest, 1e-3) < 1e-12 * 7.0);
        for k in 0..6 {
            assert!(eigen_residual(&m, &vectors[k], got[k]) < 1e-4 * 7.0, "{k}");
        }
        let gram = product(&transpose(&vectors), &vectors);
        for (i, row) in gram.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert!((x - f64::from(u8::from(i == j))).abs() < 1e-13);
            }
        }
    }

    /// A round's rotations at once are its rotations one by one: the same matrix and
    /// eigenvectors to rounding, from a generic start and from a nearly diagonal one.
    #[test]
    fn a_round_at_once_is_its_rotations_in_turn() {
        for start in [known([4.0, 1e-3, 2.5, 7.0, 0.5, 3.0]), {
            let mut m = known([4.0, 1e-3, 2.5, 7.0, 0.5, 3.0]);
            let (_, v, _) = jacobi_eigen(m).unwrap();
            m = congruence(&m, &v);
            m[0][3] += 1e-4;
            m[3][0] += 1e-4;
            m
        }] {
            for round in 0..5 {
                let (mut a, mut v) = (start, identity::<6>());
                rotate_round(&mut a, &mut v, round, 1e-16);
                let (mut b, mut w) = (start, identity::<6>());
                for (p, q) in round_robin::<6>(round) {
                    rotate(&mut b, &mut w, (p.min(q), p.max(q)), 1e-16);
                }
                for i in 0..6 {
                    for j in 0..6 {
                        assert!(
                            (a[i][j] - b[i][j]).abs() < 1e-13,
                            "round {round} a[{i}][{j}]"
                        );
                        assert!(
                            (v[i][j] - w[i][j]).abs() < 1e-14,
                            "round {round} v[{i}][{j}]"
                        );
                    }
                }
                let (p, q) = round_robin::<6>(round).next().unwrap();
                assert_eq!(a[p.min(q)][p.max(q)], 0.0, "round {round}");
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
            let (got, v, x) = jacobi_eigen(m).unwrap();
            assert!(
                eigenvalues_agree(&got, &want),
                "case {case}: {got:?} vs {want:?}"
            );
            let error = eigen_residual(&m, &x, want[0]) / (want[1] - want[0]);
            assert!(error < 1e-10, "case {case}: {error}");
            // From that basis, for the rows slightly moved.
            let moved: Vec<[f64; 6]> = rows.iter().map(|r| r.map(|x| x + 1e-3 * next())).collect();
            let m2 = gram(&moved);
            let want2 =
                nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| m2[i][j]).symmetric_eigenvalues();
            let mut want2: Vec<f64> = want2.iter().copied().collect();
            want2.sort_by(f64::total_cmp);
            let rotated = congruence(&m2, &v);
            let (warm, _, x) = jacobi_eigen_from(rotated, v).unwrap();
            assert!(
                eigenvalues_agree(&warm, &want2),
                "case {case} warm: {warm:?} vs {want2:?}"
            );
            // The vector's error: its residual over the gap to the next eigenvalue.
            let error = eigen_residual(&m2, &x, want2[0]) / (want2[1] - want2[0]);
            assert!(error < 1e-10, "case {case}: {error}");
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
