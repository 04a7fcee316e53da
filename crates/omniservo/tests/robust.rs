//! MSAC: outliers cost nothing against the noise-only fit; the residual is an angle; bad input
//! is a typed error.

mod common;

use common::*;
use omniservo::tensor::{angular_residual, msac, RobustParams};
use omniservo::{Bearing, BearingTriplet, Estimator, Pose2, Tensor1D, TensorError};
use proptest::prelude::*;
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// 1 px at a `hyper` horizon, in radians.
const SIGMA: f64 = 0.004;

struct Trial {
    truth: Tensor1D,
    triplets: Vec<BearingTriplet>,
    inliers: Vec<BearingTriplet>,
}

/// A servoing configuration in the reference room: a start, a pose part-way to the target,
/// features on the walls of x ∈ [−12, 12] m, y ∈ [−22, 8] m.
fn servo_geometry(
    rng: &mut rand_chacha::ChaCha8Rng,
    n: usize,
) -> (Pose2, Pose2, Vec<nalgebra::Point2<f64>>) {
    // The law needs the target ahead (T121 away from 0): keep it within ±60° of the heading.
    let c1 = loop {
        let c = Pose2::from_degrees(
            rng.random_range(-8.0..8.0),
            rng.random_range(-16.0..-4.0),
            rng.random_range(-45.0..45.0),
        );
        let t = c.target_in_frame();
        if t.y > 0.0 && t.x.atan2(t.y).abs() < 60f64.to_radians() {
            break c;
        }
    };
    let lambda = rng.random_range(0.1..0.9);
    let c2 = Pose2::new(
        c1.x * (1.0 - lambda),
        c1.y * (1.0 - lambda),
        c1.phi * (1.0 - lambda) + rng.random_range(-0.1..0.1),
    );
    let walls = (0..n)
        .map(|_| {
            let a: f64 = rng.random_range(0.0..1.0);
            match rng.random_range(0..4) {
                0 => nalgebra::Point2::new(-12.0 + 24.0 * a, -22.0),
                1 => nalgebra::Point2::new(-12.0 + 24.0 * a, 8.0),
                2 => nalgebra::Point2::new(-12.0, -22.0 + 30.0 * a),
                _ => nalgebra::Point2::new(12.0, -22.0 + 30.0 * a),
            }
        })
        .collect();
    (c1, c2, walls)
}

/// Three views with baselines comparable to the scene depth: two independent poses with the
/// target ahead, points 3–25 m around.
fn wide_geometry(
    rng: &mut rand_chacha::ChaCha8Rng,
    n: usize,
) -> (Pose2, Pose2, Vec<nalgebra::Point2<f64>>) {
    let ahead = |rng: &mut rand_chacha::ChaCha8Rng| loop {
        let c = random_pose(rng);
        let t = c.target_in_frame();
        if t.x.atan2(t.y).abs() < 60f64.to_radians() {
            break c;
        }
    };
    let (c1, c2) = (ahead(rng), ahead(rng));
    (c1, c2, random_points(rng, n))
}

type Geometry =
    fn(&mut rand_chacha::ChaCha8Rng, usize) -> (Pose2, Pose2, Vec<nalgebra::Point2<f64>>);

/// Noisy triplets of a geometry, the first `outlier_fraction` of them with one view's bearing
/// replaced by a uniform random angle.
fn trial_in(geometry: Geometry, seed: u64, n: usize, outlier_fraction: f64) -> Trial {
    let mut rng = rng(seed);
    let (c1, c2, points) = geometry(&mut rng, n);
    let noise = Normal::new(0.0, SIGMA).unwrap();
    let mut triplets = triplets(&c1, &c2, &points);
    for t in &mut triplets {
        for b in [&mut t.initial, &mut t.current, &mut t.target] {
            *b = Bearing::new(b.radians() + noise.sample(&mut rng));
        }
    }
    let n_out = (outlier_fraction * n as f64).round() as usize;
    let inliers = triplets[n_out..].to_vec();
    for t in &mut triplets[..n_out] {
        let wrong = Bearing::new(rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
        match rng.random_range(0..3) {
            0 => t.initial = wrong,
            1 => t.current = wrong,
            _ => t.target = wrong,
        }
    }
    Trial {
        truth: Tensor1D::from_poses(&c1, &c2),
        triplets,
        inliers,
    }
}

fn trial(seed: u64, n: usize, outlier_fraction: f64) -> Trial {
    trial_in(wide_geometry, seed, n, outlier_fraction)
}

fn normalized_error(est: &Tensor1D, truth: &Tensor1D) -> f64 {
    let (a, b) = (est.normalized().unwrap(), truth.normalized().unwrap());
    a.0.iter()
        .zip(b.0.iter())
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn band_count(geometry: Geometry) -> (usize, f64) {
    let trials: Vec<Trial> = (0..1000)
        .map(|s| trial_in(geometry, 1000 + s, 100, 0.4))
        .collect();
    // The noise-only fit of a trial: the calibrated estimator on its true inliers alone, what
    // a perfect outlier oracle would give.
    let oracle: Vec<f64> = trials
        .iter()
        .map(|t| {
            normalized_error(
                &Estimator::Calibrated.estimate(&t.inliers).unwrap().tensor,
                &t.truth,
            )
        })
        .collect();
    let mut sorted = oracle.clone();
    sorted.sort_by(f64::total_cmp);
    let p99 = sorted[989];
    let params = RobustParams::default();
    let inside = trials
        .iter()
        .zip(&oracle)
        .filter(|(t, &o)| {
            let e = normalized_error(
                &msac(&t.triplets, &params).unwrap().estimate.tensor,
                &t.truth,
            );
            // The band: the noise-only errors' 99th percentile over the trials, widened to
            // 1.5x the trial's own noise-only error where its geometry is worse than that.
            e <= p99.max(1.5 * o)
        })
        .count();
    (inside, p99)
}

#[test]
fn with_40_percent_outliers_msac_stays_in_the_noise_only_error_band() {
    let (inside, band) = band_count(wide_geometry);
    eprintln!("wide baselines: {inside}/1000 within the noise-only band (p99 {band:.3e})");
    assert!(
        inside >= 990,
        "{inside}/1000 trials within the noise-only band"
    );
}

#[test]
fn on_short_servo_baselines_outliers_cost_more() {
    // Baselines of a few metres against walls 10–20 m away leave a weakly determined
    // direction in the tensor, along which a wrong model can absorb outliers at almost no
    // cost to the inliers (its MSAC cost is sometimes lower than the truth's). Measured, not
    // hidden: this pins today's figure so that a change that worsens it fails.
    let (inside, band) = band_count(servo_geometry);
    eprintln!("servo baselines: {inside}/1000 within the noise-only band (p99 {band:.3e})");
    assert!(
        inside >= 965,
        "{inside}/1000 trials within the noise-only band"
    );
}

#[test]
fn msac_finds_the_outliers() {
    let t = trial(7, 100, 0.3);
    let r = msac(&t.triplets, &RobustParams::default()).unwrap();
    let outliers_kept = r.inliers.iter().filter(|&&i| i < 30).count();
    let inliers_found = r.inliers.iter().filter(|&&i| i >= 30).count();
    assert!(outliers_kept <= 2, "{outliers_kept} outliers accepted");
    assert!(inliers_found >= 65, "{inliers_found}/70 inliers found");
    assert!(r.inlier_rms() < 2.0 * SIGMA);
    assert!(r.iterations < RobustParams::default().max_iterations);
}

#[test]
fn the_residual_is_an_angle() {
    // Perturbing one bearing of an exact triplet by δ gives a residual of order δ.
    let mut rng = rng(3);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    let t = Tensor1D::from_poses(&c1, &c2);
    for tr in triplets(&c1, &c2, &random_points(&mut rng, 50)) {
        assert!(angular_residual(&t, &tr) < 1e-12);
        let mut p = tr;
        p.target = Bearing::new(p.target.radians() + 1e-3);
        let r = angular_residual(&t, &p);
        assert!(r <= 1.0001e-3, "{r}");
        // Scale and sign of the tensor do not change it.
        assert!((angular_residual(&t.scaled(-42.0), &p) - r).abs() < 1e-15);
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let p = RobustParams::default();
    assert!(matches!(
        msac(&[], &p),
        Err(TensorError::TooFewTriplets { .. })
    ));
    let mut t = trial(1, 20, 0.0).triplets;
    t[3].current = Bearing::new(f64::INFINITY);
    assert_eq!(
        msac(&t, &p),
        Err(TensorError::NonFiniteBearing { index: 3 })
    );
    // Coincident centres: no 1-D solution anywhere.
    let mut rng = rng(2);
    let c = random_pose(&mut rng);
    let same = triplets(&c, &c, &random_points(&mut rng, 30));
    assert!(msac(&same, &p).is_err());
    let _ = Pose2::ORIGIN;
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]

    /// Arbitrary bearings: a unit finite tensor whose inliers really are under the threshold,
    /// or an error; never a panic or a hang.
    #[test]
    fn msac_never_returns_garbage(raw in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0), 0..60)) {
        let tr: Vec<BearingTriplet> = raw.iter().map(|&(a, b, c)| BearingTriplet::new(Bearing::new(a), Bearing::new(b), Bearing::new(c))).collect();
        let p = RobustParams { max_iterations: 200, ..RobustParams::default() };
        if let Ok(r) = msac(&tr, &p) {
            prop_assert!(r.estimate.tensor.is_finite());
            prop_assert!((r.estimate.tensor.norm() - 1.0).abs() < 1e-9);
            prop_assert_eq!(r.residuals.len(), tr.len());
            for &i in &r.inliers {
                prop_assert!(r.residuals[i] < p.threshold_rad);
            }
        }
    }
}
