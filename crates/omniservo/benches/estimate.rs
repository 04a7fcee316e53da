//! One tensor estimate from 30 bearing triplets, both estimators (issue: "benchmark of one
//! tensor estimate from 30 bearings").

use divan::black_box;
use nalgebra::Point2;
use omniservo::{Bearing, BearingTriplet, Estimator, Pose2};

fn main() {
    divan::main();
}

fn triplets(n: usize) -> Vec<BearingTriplet> {
    triplets_from(n, Pose2::from_degrees(3.0, -6.0, 20.0))
}

/// `n` triplets with the current view from `c2`.
fn triplets_from(n: usize, c2: Pose2) -> Vec<BearingTriplet> {
    let c1 = Pose2::from_degrees(5.0, -10.0, 35.0);
    (0..n)
        .map(|k| {
            let a = k as f64 * 2.399_963;
            // Radii vary so the points are not on one conic (a critical configuration).
            let r = 6.0 + (k % 7) as f64 * 2.0;
            let p = Point2::new(r * a.cos(), r * a.sin() - 7.0);
            BearingTriplet::new(
                Bearing::of_point(&c1, &p),
                Bearing::of_point(&c2, &p),
                Bearing::of_point(&Pose2::ORIGIN, &p),
            )
        })
        .collect()
}

#[divan::bench(args = [Estimator::Linear, Estimator::Calibrated])]
fn estimate_30(bencher: divan::Bencher, estimator: Estimator) {
    let t = triplets(30);
    bencher.bench(|| estimator.estimate(black_box(&t)).unwrap());
}

/// One period of a closed loop: the estimate warm-started from the previous period's system
/// (the robot 1 cm and 0.1° back along its path, 1 mm per period at 10 cm/s and 10 ms).
#[divan::bench(args = [Estimator::Linear, Estimator::Calibrated])]
fn estimate_30_warm(bencher: divan::Bencher, estimator: Estimator) {
    let t = triplets(30);
    let mut warm = omniservo::WarmStart::default();
    let before = triplets_from(30, Pose2::from_degrees(2.99, -6.0, 19.9));
    estimator.estimate_warm(&before, &mut warm).unwrap();
    bencher
        .with_inputs(|| warm.clone())
        .bench_local_refs(|w| estimator.estimate_warm(black_box(&t), w).unwrap());
}

#[divan::bench(args = [Estimator::Linear, Estimator::Calibrated])]
fn estimate_and_normalize_30(bencher: divan::Bencher, estimator: Estimator) {
    let t = triplets(30);
    bencher.bench(|| {
        estimator
            .estimate(black_box(&t))
            .unwrap()
            .tensor
            .normalized()
            .unwrap()
    });
}

/// 100 triplets, 1 px-equivalent noise (4 mrad), 30 % outliers: the robust benchmark.
fn noisy_with_outliers() -> Vec<BearingTriplet> {
    let mut t = triplets(100);
    let mut s: u64 = 12345;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for (k, tr) in t.iter_mut().enumerate() {
        // Approximately Gaussian noise (sum of uniforms), then every third-ish triplet wrong.
        for b in [&mut tr.initial, &mut tr.current, &mut tr.target] {
            let g: f64 = (0..12).map(|_| next()).sum::<f64>() - 6.0;
            *b = Bearing::new(b.radians() + 0.004 * g);
        }
        if k % 10 < 3 {
            tr.current = Bearing::new((next() - 0.5) * std::f64::consts::TAU);
        }
    }
    t
}

#[divan::bench]
fn msac_100_with_30_percent_outliers(bencher: divan::Bencher) {
    let t = noisy_with_outliers();
    let p = omniservo::RobustParams::default();
    bencher.bench(|| omniservo::tensor::msac(black_box(&t), &p).unwrap());
}

/// The robust law's per-period resection: 30 known points, 1 mrad of bearing noise, Cauchy
/// loss then the trimmed least-squares pass, from a pose 1 cm and 0.1° off.
#[divan::bench]
fn resect_30_points(bencher: divan::Bencher) {
    use omniservo::bearing::{resect, Loss};
    let truth = Pose2::from_degrees(3.0, -6.0, 20.0);
    let points: Vec<Point2<f64>> = (0..30)
        .map(|k| {
            let a = k as f64 * 2.399_963;
            let r = 6.0 + (k % 7) as f64 * 2.0;
            Point2::new(r * a.cos(), r * a.sin() - 7.0)
        })
        .collect();
    let bearings: Vec<Bearing> = points
        .iter()
        .enumerate()
        .map(|(k, p)| Bearing::of_point(&truth, p).turned(1e-3 * (k as f64 * 0.7).sin()))
        .collect();
    let start = Pose2::new(truth.x + 0.01, truth.y, truth.phi + 0.1f64.to_radians());
    let loss = Loss::Cauchy { scale: 0.01 };
    bencher.bench_local(|| resect(black_box(&points), &bearings, black_box(start), loss));
}

/// The localizer's map adjustment: the initial pose, 16 keyframes and `n` depths, 1 mrad of
/// bearing noise, from keyframes 2 cm and depths 10 % off (a real tracker follows 100–300).
#[divan::bench(args = [30, 100, 300])]
fn bundle_adjust_16_keyframes(bencher: divan::Bencher, n: usize) {
    use omniservo::bearing::{Bundle, View};
    let points: Vec<Point2<f64>> = (0..n)
        .map(|k| {
            let a = k as f64 * 2.399_963;
            let r = 0.6 + (k % 7) as f64 * 0.2;
            Point2::new(r * a.cos(), r * a.sin() - 0.7)
        })
        .collect();
    let initial = Pose2::new(0.6, -0.8, 0.4);
    let noisy = |pose: &Pose2, k: usize| {
        Bearing::of_point(pose, &points[k]).turned(1e-3 * (k as f64 * 0.7 + pose.x).sin())
    };
    let targets: Vec<Bearing> = (0..n).map(|k| noisy(&Pose2::ORIGIN, k)).collect();
    let depths: Vec<f64> = points.iter().map(|p| p.coords.norm() * 1.1).collect();
    let mut bundle = Bundle::new(
        initial,
        (0..n).map(|k| Some(noisy(&initial, k))).collect(),
        &targets,
        depths,
    );
    for i in 0..16 {
        let s = i as f64 / 16.0;
        let pose = Pose2::new(0.6 * (1.0 - s), -0.8 * (1.0 - s), 0.4 * (1.0 - s));
        bundle.views.push(View {
            pose: Pose2::new(pose.x + 0.002, pose.y - 0.002, pose.phi),
            bearings: (0..n).map(|k| Some(noisy(&pose, k))).collect(),
            sensitivities: Vec::new(),
        });
    }
    bencher.bench_local(|| {
        let mut b = bundle.clone();
        assert!(b.adjust(0.01));
        b
    });
}
