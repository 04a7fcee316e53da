//! The 1D trifocal tensor from your own bearings: `cargo run --example tensor_from_bearings`.
//!
//! Each line of your data is one feature seen in the three images — initial, current, target —
//! as a bearing in radians from the robot's forward axis, positive to its right. Here the
//! bearings are made from three poses and a few wall points, with one wrong correspondence,
//! so that the output can be checked against the tensor of eq. (3).

use nalgebra::Point2;
use omniservo::tensor::{msac, RobustParams};
use omniservo::{Bearing, BearingTriplet, Estimator, Pose2, Tensor1D, TensorError};

fn main() -> Result<(), TensorError> {
    let (initial, current) = (
        Pose2::from_degrees(-5.0, -12.0, -30.0),
        Pose2::from_degrees(-3.0, -8.0, -20.0),
    );
    let mut triplets: Vec<BearingTriplet> = (0..12)
        .map(|k| {
            let along = f64::from(k) / 11.0;
            let p = match k % 3 {
                0 => Point2::new(-12.0, -22.0 + 30.0 * along),
                1 => Point2::new(12.0, 8.0 - 30.0 * along),
                _ => Point2::new(-12.0 + 24.0 * along, 8.0),
            };
            BearingTriplet::new(
                Bearing::of_point(&initial, &p),
                Bearing::of_point(&current, &p),
                Bearing::of_point(&Pose2::ORIGIN, &p),
            )
        })
        .collect();
    // A wrong match: the target bearing of another feature.
    triplets[4].target = triplets[7].target;

    let linear = Estimator::Linear.estimate(&triplets)?;
    let robust = msac(&triplets, &RobustParams::default())?;
    let truth = Tensor1D::from_poses(&initial, &current);
    println!(
        "                  T111     T112     T121     T122     T211     T212     T221     T222"
    );
    for (name, t) in [
        ("eq. (3), truth", truth),
        ("linear", linear.tensor),
        ("msac", robust.estimate.tensor),
    ] {
        let n = t.normalized()?;
        let cells: Vec<String> = n.0.iter().map(|x| format!("{x:8.4}")).collect();
        println!("{name:<15} {}", cells.join(" "));
    }
    let [xi1, xi2] = robust.estimate.tensor.normalized()?.outputs();
    println!("ξ1 = {xi1:.4}, ξ2 = {xi2:.4} (eq. 8: both vanish at the target position)");
    println!(
        "distance to the truth: linear {:.1e}, msac {:.1e}",
        linear.tensor.projective_distance(&truth),
        robust.estimate.tensor.projective_distance(&truth)
    );
    for (i, r) in robust.residuals.iter().enumerate() {
        let mark = if robust.inliers.contains(&i) {
            ""
        } else {
            "  ← outlier"
        };
        println!("triplet {i:2}: angular residual {r:.2e} rad{mark}");
    }
    assert_eq!(
        robust.inliers.len(),
        triplets.len() - 1,
        "MSAC keeps all but the wrong one"
    );
    Ok(())
}
