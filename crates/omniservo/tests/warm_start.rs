//! The warm path (normal equations diagonalized from the last system's eigenbasis) against the
//! reference SVD path: the same tensor up to sign and the same conditioning on well-posed
//! data, from any start; the same degenerate configurations called degenerate.

mod common;

use common::*;
use omniservo::{Bearing, BearingTriplet, Estimate, Estimator, Pose2, TensorError, WarmStart};
use proptest::prelude::*;
use rand::Rng;

const LEAST_SQUARES: [Estimator; 2] = [Estimator::Linear, Estimator::Calibrated];

/// Triplets of a random configuration, bearings perturbed by up to `noise` radians.
fn configuration(
    seed: u64,
    n: usize,
    noise: f64,
    c2_shift: (f64, f64, f64),
) -> Vec<BearingTriplet> {
    let mut rng = rng(seed);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    let c2 = Pose2::new(c2.x + c2_shift.0, c2.y + c2_shift.1, c2.phi + c2_shift.2);
    let mut tr = triplets(&c1, &c2, &random_points(&mut rng, n));
    for t in &mut tr {
        for b in [&mut t.initial, &mut t.current, &mut t.target] {
            *b = Bearing::new(b.radians() + noise * rng.random_range(-1.0..1.0));
        }
    }
    tr
}

/// The system each estimator solves, built here from the paper's constraints: the rows
/// kron(u, v, w) of (2), and for the calibrated estimator their coordinates in an orthonormal
/// basis of the tensors satisfying both calibration constraints (derived independently of the
/// library's: Gram–Schmidt on the constraints' complements).
fn system(est: Estimator, tr: &[BearingTriplet]) -> nalgebra::DMatrix<f64> {
    let rows = nalgebra::DMatrix::from_fn(tr.len(), 8, |i, j| tr[i].kron_row()[j]);
    if est == Estimator::Linear {
        return rows;
    }
    let c = nalgebra::DMatrix::from_row_slice(
        2,
        8,
        &[
            -1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0,
        ],
    );
    // The null space of the constraints: the right singular vectors of C (padded square, so
    // that all eight come out) with singular value zero.
    let svd = c.resize_vertically(8, 0.0).svd(false, true);
    let v_t = svd.v_t.unwrap();
    let null: Vec<usize> = (0..8).filter(|&k| svd.singular_values[k] < 1e-12).collect();
    assert_eq!(null.len(), 6);
    let basis = nalgebra::DMatrix::from_fn(8, 6, |i, j| v_t[(null[j], i)]);
    rows * basis
}

/// The singular values of `est`'s system, computed without singular vectors: nalgebra's SVD
/// returns a largest singular value off by up to 3e-6 (relative) when asked for V as well
/// (dimforge/nalgebra#983, still seen in 0.35), which the estimators' reference path does.
fn singular_values(est: Estimator, tr: &[BearingTriplet]) -> Vec<f64> {
    let mut s: Vec<f64> = system(est, tr)
        .svd(false, false)
        .singular_values
        .iter()
        .copied()
        .collect();
    s.sort_by(f64::total_cmp);
    s
}

/// The warm estimate agrees with the reference: its tensor with the SVD path's up to sign to
/// 1e-9, the conditioning's largest and second singular values with the system's to 1e-8
/// relative, the smallest to 1e-9 of the largest.
fn agree(
    est: Estimator,
    tr: &[BearingTriplet],
    fast: &Estimate,
    svd: &Estimate,
) -> Result<(), String> {
    let d = fast.tensor.projective_distance(&svd.tensor);
    if d > 1e-9 {
        return Err(format!("tensors differ by {d:e}"));
    }
    let s = singular_values(est, tr);
    let (largest, second) = (s[s.len() - 1], s[1]);
    let c = fast.conditioning;
    let rel = |x: f64, y: f64| (x - y).abs() / y;
    if rel(c.largest, largest) > 1e-8 || rel(c.second, second) > 1e-8 {
        return Err(format!("conditioning {c:?} vs singular values {s:?}"));
    }
    if (c.smallest - s[0]).abs() > 1e-9 * largest {
        return Err(format!("smallest {c:?} vs {s:?}"));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(23), ..ProptestConfig::default() })]

    /// Well-conditioned systems (second/largest singular value ≥ 1e-3), noise-free or with up to
    /// 5 mrad, warm-started from a configuration nearby (the loop's case), from an unrelated
    /// one, or cold: the SVD's answer.
    #[test]
    fn the_warm_path_is_the_svd(seed in 0u64..100_000, n in 8usize..60, noisy in any::<bool>(), start in 0usize..3) {
        let noise = if noisy { 5e-3 } else { 0.0 };
        let tr = configuration(seed, n, noise, (0.0, 0.0, 0.0));
        for est in LEAST_SQUARES {
            let svd = est.estimate(&tr).unwrap();
            prop_assume!(svd.conditioning.gap() >= 1e-3);
            let mut warm = WarmStart::default();
            match start {
                0 => { est.estimate_warm(&configuration(seed, n, noise, (0.01, -0.01, 0.002)), &mut warm).unwrap(); }
                1 => { est.estimate_warm(&configuration(seed + 1, 30, 0.0, (0.0, 0.0, 0.0)), &mut warm).unwrap(); }
                _ => {}
            }
            let fast = est.estimate_warm(&tr, &mut warm).unwrap();
            let verdict = agree(est, &tr, &fast, &svd);
            prop_assert!(verdict.is_ok(), "{:?} start {}: {:?}", est, start, verdict);
            // A second call from the basis the first one left: the same again.
            let again = est.estimate_warm(&tr, &mut warm).unwrap();
            let verdict = agree(est, &tr, &again, &svd);
            prop_assert!(verdict.is_ok(), "{:?} again: {:?}", est, verdict);
        }
    }

    /// Any input, with the warm start carried from case to case: a unit, finite tensor or a
    /// typed error, and an error exactly where the SVD path errs.
    #[test]
    fn the_warm_path_errs_where_the_svd_errs(raw in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0), 0..40)) {
        let tr: Vec<BearingTriplet> = raw.iter().map(|&(a, b, c)| BearingTriplet::new(Bearing::new(a), Bearing::new(b), Bearing::new(c))).collect();
        let mut warm = WarmStart::default();
        est_warm_matches(&tr, &mut warm)?;
    }
}

fn est_warm_matches(tr: &[BearingTriplet], warm: &mut WarmStart) -> Result<(), TestCaseError> {
    for est in LEAST_SQUARES {
        let (fast, svd) = (est.estimate_warm(tr, warm), est.estimate(tr));
        prop_assert_eq!(
            fast.is_ok(),
            svd.is_ok(),
            "{:?}: {:?} vs {:?}",
            est,
            fast,
            svd
        );
        if let Ok(e) = fast {
            prop_assert!(e.tensor.is_finite() && (e.tensor.norm() - 1.0).abs() < 1e-9);
        }
    }
    Ok(())
}

/// Coincident centres (the degenerate configurations the estimator tests know), reached from
/// a warm start of a good system: degenerate, as the SVD says.
#[test]
fn coincident_centres_are_degenerate_from_a_warm_start() {
    let mut r = rng(22);
    let c = random_pose(&mut r);
    let pts = random_points(&mut r, 30);
    for est in LEAST_SQUARES {
        let mut warm = WarmStart::default();
        est.estimate_warm(
            &triplets(&c, &Pose2::from_degrees(1.0, -5.0, 10.0), &pts),
            &mut warm,
        )
        .unwrap();
        for bad in [triplets(&c, &c, &pts), triplets(&c, &Pose2::ORIGIN, &pts)] {
            let r = est.estimate_warm(&bad, &mut warm);
            assert!(
                matches!(r, Err(TensorError::Degenerate { .. })),
                "{est:?}: {r:?}"
            );
            assert!(matches!(
                est.estimate(&bad),
                Err(TensorError::Degenerate { .. })
            ));
        }
    }
}

/// A closed loop's sequence (the current camera walking toward the target in 1 mm steps): each
/// warm estimate is the SVD's.
#[test]
fn a_walk_toward_the_target_stays_on_the_svd() {
    let mut r = rng(5);
    let c1 = Pose2::from_degrees(4.0, -9.0, 25.0);
    let pts = random_points(&mut r, 30);
    for est in LEAST_SQUARES {
        let mut warm = WarmStart::default();
        for k in 0..2000 {
            let s = f64::from(k) / 2000.0;
            let c2 = Pose2::new(
                4.0 * (1.0 - s) + 0.5,
                -9.0 * (1.0 - s) - 0.5,
                0.4 * (1.0 - s),
            );
            let tr = triplets(&c1, &c2, &pts);
            let (fast, svd) = (est.estimate_warm(&tr, &mut warm), est.estimate(&tr));
            match (fast, svd) {
                (Ok(f), Ok(s)) if s.conditioning.gap() >= 1e-3 => {
                    let verdict = agree(est, &tr, &f, &s);
                    assert!(verdict.is_ok(), "{est:?} step {k}: {verdict:?}")
                }
                (f, s) => assert_eq!(f.is_ok(), s.is_ok(), "{est:?} step {k}"),
            }
        }
    }
}

/// The end of a run: the current camera reaching 5 mm of the target's centre, then turning
/// there (step 2 of the law), so that second/largest singular value falls below the normal
/// equations' trusted 1e-4 (one-sided Jacobi answers there): each warm estimate is still the
/// SVD's, to 1e-9, wherever that gap is above 1e-7.
#[test]
fn the_end_of_a_run_below_the_trusted_gap_stays_on_the_svd() {
    let mut r = rng(8);
    let c1 = Pose2::from_degrees(4.0, -9.0, 25.0);
    let pts = random_points(&mut r, 30);
    for est in LEAST_SQUARES {
        let mut warm = WarmStart::default();
        let mut below = 0;
        for k in 0..3000 {
            let s = (f64::from(k) / 1500.0).min(1.0);
            let phi = 0.4 * (1.0 - s) + 0.3 * (f64::from(k - 1500).max(0.0) / 1500.0);
            // To 5 mm of the target's centre, where the paper's law ends its step 1.
            let c2 = Pose2::new(
                2e-4 + 2.0 * (1.0 - s).powi(3),
                -1e-4 - 3.0 * (1.0 - s).powi(3),
                phi,
            );
            let tr = triplets(&c1, &c2, &pts);
            let (fast, svd) = (est.estimate_warm(&tr, &mut warm), est.estimate(&tr));
            match (fast, svd) {
                (Ok(f), Ok(s)) if s.conditioning.gap() >= 1e-7 => {
                    below += usize::from(s.conditioning.gap() < 1e-4);
                    let verdict = agree(est, &tr, &f, &s);
                    assert!(verdict.is_ok(), "{est:?} step {k}: {verdict:?}")
                }
                (f, s) => assert_eq!(f.is_ok(), s.is_ok(), "{est:?} step {k}"),
            }
        }
        assert!(
            below > 500,
            "{est:?}: only {below} steps below the trusted gap"
        );
    }
}
