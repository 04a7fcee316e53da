//! One tensor estimate from 30 bearing triplets, both estimators (issue: "benchmark of one
//! tensor estimate from 30 bearings").

use divan::black_box;
use nalgebra::Point2;
use omniservo::{Bearing, BearingTriplet, Estimator, Pose2};

fn main() {
    divan::main();
}

fn triplets(n: usize) -> Vec<BearingTriplet> {
    let c1 = Pose2::from_degrees(5.0, -10.0, 35.0);
    let c2 = Pose2::from_degrees(3.0, -6.0, 20.0);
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
