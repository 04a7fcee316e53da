//! Eq. (2) with (3), the calibration constraints, and the special values (4), (5).

mod common;

use common::*;
use omniservo::{Pose2, Tensor1D};

#[test]
fn trifocal_constraint_holds_for_tensor_from_poses() {
    let mut rng = rng(2);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
        let t = Tensor1D::from_poses(&c1, &c2);
        for tr in triplets(&c1, &c2, &random_points(&mut rng, 10)) {
            worst = worst.max(t.residual(&tr).abs() / t.norm());
        }
    }
    assert!(worst < 1e-12, "worst residual of (2) with (3): {worst:e}");
}

#[test]
fn a_wrong_tensor_violates_the_constraint() {
    // Guards the test above: a tensor of other poses must not satisfy (2).
    let mut rng = rng(3);
    let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
    let wrong = Tensor1D::from_poses(&c2, &c1);
    let worst = triplets(&c1, &c2, &random_points(&mut rng, 10))
        .iter()
        .map(|tr| wrong.residual(tr).abs())
        .fold(0.0, f64::max);
    assert!(worst > 1e-3);
}

#[test]
fn calibration_constraints_hold_with_the_corrected_sign() {
    let mut rng = rng(4);
    for _ in 0..200 {
        let t = Tensor1D::from_poses(&random_pose(&mut rng), &random_pose(&mut rng));
        let [a, b] = t.calibration_residuals();
        assert!(a.abs() < 1e-12 * t.norm() && b.abs() < 1e-12 * t.norm());
        // The constraint as printed (+T222) fails wherever T222 ≠ 0.
        let printed = t.t112() + t.t121() + t.t211() + t.t222();
        if t.t222().abs() > 1e-3 {
            assert!(printed.abs() > 1e-9);
        }
    }
}

#[test]
fn special_values_at_the_start_eq4() {
    let mut rng = rng(5);
    for _ in 0..50 {
        let c = random_pose(&mut rng);
        let t = Tensor1D::from_poses(&c, &c);
        let zero = [t.t111(), t.t112(), t.t221(), t.t222()];
        assert!(zero.iter().all(|x| x.abs() < 1e-12), "{t:?}");
        assert!((t.t121() + t.t211()).abs() < 1e-12);
        assert!((t.t122() + t.t212()).abs() < 1e-12);
    }
}

#[test]
fn special_values_at_the_target_eq5() {
    let mut rng = rng(6);
    for _ in 0..50 {
        let c1 = random_pose(&mut rng);
        let t = Tensor1D::from_poses(&c1, &Pose2::ORIGIN);
        let zero = [t.t111(), t.t122(), t.t211(), t.t222()];
        assert!(zero.iter().all(|x| x.abs() < 1e-12), "{t:?}");
        assert!((t.t112() + t.t121()).abs() < 1e-12);
        assert!((t.t212() + t.t221()).abs() < 1e-12);
        // In metric scale T121 = t_y1 = −T112 (docs/method.md).
        assert!((t.t121() - c1.target_in_frame().y).abs() < 1e-12);
        let [xi1, xi2] = t.outputs();
        assert!(xi1.abs() < 1e-12 && xi2.abs() < 1e-12);
    }
}

#[test]
fn normalization_removes_scale_and_sign() {
    let mut rng = rng(7);
    let t = Tensor1D::from_poses(&random_pose(&mut rng), &random_pose(&mut rng));
    let a = t.scaled(-3.7).normalized().unwrap();
    let b = t.scaled(0.01).normalized().unwrap();
    assert!((a.t121() - 1.0).abs() < 1e-15);
    for (x, y) in a.0.iter().zip(b.0.iter()) {
        assert!((x - y).abs() < 1e-12);
    }
}

#[test]
fn normalization_refuses_a_vanishing_t121() {
    // Camera 2 abeam of the target with t_x2 = 0 and φ1 = 0: T121 = t_y1 cos 90° = 0.
    let c1 = Pose2::new(0.0, -5.0, 0.0);
    let c2 = Pose2::new(0.0, -3.0, std::f64::consts::FRAC_PI_2);
    let t = Tensor1D::from_poses(&c1, &c2);
    assert!(t.normalized().is_err());
}
