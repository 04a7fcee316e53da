//! Both estimators recover (3) without noise; bad input is a typed error; proptest invariants.

mod common;

use common::*;
use omniservo::{Bearing, BearingTriplet, Estimator, Pose2, Tensor1D, TensorError};
use proptest::prelude::*;

fn recovery_error(est: Estimator, n: usize, seed: u64) -> f64 {
    let mut rng = rng(seed);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    let truth = Tensor1D::from_poses(&c1, &c2);
    let tr = triplets(&c1, &c2, &random_points(&mut rng, n));
    let e = est.estimate(&tr).expect("noise-free estimate");
    e.tensor.projective_distance(&truth)
}

#[test]
fn linear_recovers_the_tensor_at_7_and_50_points() {
    for seed in 0..50 {
        for n in [7, 50] {
            let err = recovery_error(Estimator::Linear, n, seed);
            assert!(err < 1e-9, "seed {seed}, {n} points: {err:e}");
        }
    }
}

#[test]
fn calibrated_recovers_the_tensor_at_5_and_50_points() {
    for seed in 0..50 {
        for n in [5, 50] {
            let err = recovery_error(Estimator::Calibrated, n, seed);
            assert!(err < 1e-9, "seed {seed}, {n} points: {err:e}");
        }
    }
}

#[test]
fn calibrated_estimate_satisfies_the_constraints_exactly() {
    let mut rng = rng(20);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    let mut tr = triplets(&c1, &c2, &random_points(&mut rng, 20));
    for (k, t) in tr.iter_mut().enumerate() {
        t.current = Bearing::new(t.current.radians() + 1e-3 * ((k % 3) as f64 - 1.0));
    }
    let e = Estimator::Calibrated.estimate(&tr).unwrap();
    let [a, b] = e.tensor.calibration_residuals();
    assert!(a.abs() < 1e-14 && b.abs() < 1e-14);
}

#[test]
fn conditioning_is_good_for_a_baseline_and_collapses_as_centres_meet() {
    let mut rng = rng(21);
    let c1 = Pose2::from_degrees(5.0, -10.0, 35.0);
    let pts = random_points(&mut rng, 30);
    let far = Estimator::Linear
        .estimate(&triplets(&c1, &Pose2::from_degrees(2.0, -5.0, 10.0), &pts))
        .unwrap();
    let near = Estimator::Linear
        .estimate(&triplets(&c1, &Pose2::from_degrees(0.0, -0.001, 0.0), &pts))
        .unwrap();
    assert!(far.conditioning.null_ratio() < 1e-6);
    assert!(near.conditioning.gap() < far.conditioning.gap() * 1e-2);
}

#[test]
fn coincident_centres_are_degenerate() {
    let mut rng = rng(22);
    let c = random_pose(&mut rng);
    let pts = random_points(&mut rng, 30);
    for est in Estimator::ALL {
        let r = est.estimate(&triplets(&c, &c, &pts));
        assert!(
            matches!(r, Err(TensorError::Degenerate { .. })),
            "{est:?}: {r:?}"
        );
        let r = est.estimate(&triplets(&c, &Pose2::ORIGIN, &pts));
        assert!(
            matches!(r, Err(TensorError::Degenerate { .. })),
            "{est:?}: {r:?}"
        );
    }
}

#[test]
fn too_few_triplets_is_an_error() {
    let mut rng = rng(23);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    for est in Estimator::ALL {
        let tr = triplets(&c1, &c2, &random_points(&mut rng, est.min_triplets() - 1));
        let r = est.estimate(&tr);
        assert!(
            matches!(r, Err(TensorError::TooFewTriplets { got, .. }) if got == tr.len()),
            "{r:?}"
        );
        assert!(est.estimate(&[]).is_err());
    }
}

#[test]
fn nan_bearing_is_an_error_naming_the_triplet() {
    let mut rng = rng(24);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    let mut tr = triplets(&c1, &c2, &random_points(&mut rng, 20));
    tr[4].target = Bearing::new(f64::NAN);
    for est in Estimator::ALL {
        assert_eq!(
            est.estimate(&tr),
            Err(TensorError::NonFiniteBearing { index: 4 })
        );
    }
}

fn any_bearing() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -10.0f64..10.0,
        1 => any::<f64>(),
        1 => Just(0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    /// Any input gives a unit, finite tensor or a typed error — never a panic or garbage.
    #[test]
    fn estimators_never_return_garbage(raw in prop::collection::vec((any_bearing(), any_bearing(), any_bearing()), 0..40)) {
        let tr: Vec<BearingTriplet> = raw.iter().map(|&(a, b, c)| BearingTriplet::new(Bearing::new(a), Bearing::new(b), Bearing::new(c))).collect();
        for est in Estimator::ALL {
            match est.estimate(&tr) {
                Ok(e) => {
                    prop_assert!(e.tensor.is_finite());
                    prop_assert!((e.tensor.norm() - 1.0).abs() < 1e-9);
                    prop_assert!(tr.len() >= est.min_triplets());
                    prop_assert!(tr.iter().all(|t| t.is_finite()));
                }
                Err(TensorError::NonFiniteBearing { index }) => prop_assert!(!tr[index].is_finite()),
                Err(_) => {}
            }
        }
    }

    /// The estimate is invariant to θ → θ + π in any view (the same projective point).
    #[test]
    fn estimate_is_invariant_to_antipodal_bearings(seed in 0u64..1000, flip in 0usize..30) {
        let mut rng = rng(seed);
        let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
        let mut tr = triplets(&c1, &c2, &random_points(&mut rng, 30));
        let a = Estimator::Linear.estimate(&tr).unwrap();
        tr[flip].current = Bearing::new(tr[flip].current.radians() + std::f64::consts::PI);
        let b = Estimator::Linear.estimate(&tr).unwrap();
        prop_assert!(a.tensor.projective_distance(&b.tensor) < 1e-9);
    }
}
