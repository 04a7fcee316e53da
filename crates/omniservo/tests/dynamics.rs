//! The tensor dynamics (7) and the corrected decoupling matrix (9) against central finite
//! differences of (3) along the exact motion (1).

mod common;

use common::*;
use omniservo::{LawParams, Pose2, Tensor1D, TwoStepLaw, Unicycle, Velocity};

const H: f64 = 1e-5;

/// d/dt of the metric tensor (3) as camera 2 moves with `u`, by central differences.
fn tensor_rate_fd(c1: &Pose2, c2: &Pose2, u: Velocity) -> [f64; 8] {
    let plus = Tensor1D::from_poses(c1, &Unicycle::step(c2, u, H));
    let minus = Tensor1D::from_poses(c1, &Unicycle::step(c2, u, -H));
    let mut d = [0.0; 8];
    for (k, x) in d.iter_mut().enumerate() {
        *x = (plus.0[k] - minus.0[k]) / (2.0 * H);
    }
    d
}

/// Eq. (7) for the metric tensor (T_N = 1).
fn tensor_rate_eq7(phi1: f64, t: &Tensor1D, u: Velocity) -> [f64; 8] {
    let (s1, c1) = phi1.sin_cos();
    let (v, w) = (u.v, u.omega);
    [
        s1 * v + t.t121() * w,
        -c1 * v + t.t122() * w,
        -t.t111() * w,
        -t.t112() * w,
        c1 * v + t.t221() * w,
        s1 * v + t.t222() * w,
        -t.t211() * w,
        -t.t212() * w,
    ]
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt();
    let den: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    num / den.max(1e-300)
}

#[test]
fn eq7_matches_finite_differences() {
    let mut rng = rng(10);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
        let u = Velocity::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let t = Tensor1D::from_poses(&c1, &c2);
        worst = worst.max(rel_err(
            &tensor_rate_eq7(c1.phi, &t, u),
            &tensor_rate_fd(&c1, &c2, u),
        ));
    }
    assert!(worst < 1e-6, "worst relative error of (7): {worst:e}");
}

/// ξ̇ of the normalized outputs (T^m / T_N, T_N constant), by central differences.
fn output_rate_fd(c1: &Pose2, c2: &Pose2, u: Velocity, tn: f64) -> [f64; 2] {
    let xi = |p: &Pose2| Tensor1D::from_poses(c1, p).scaled(1.0 / tn).outputs();
    let (p, m) = (
        xi(&Unicycle::step(c2, u, H)),
        xi(&Unicycle::step(c2, u, -H)),
    );
    [(p[0] - m[0]) / (2.0 * H), (p[1] - m[1]) / (2.0 * H)]
}

#[test]
fn corrected_decoupling_matrix_matches_finite_differences() {
    let mut rng = rng(11);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let (c1, c2) = (random_pose(&mut rng), random_pose(&mut rng));
        let u = Velocity::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let tn = rng.random_range(2.0..20.0);
        let law = TwoStepLaw::new(LawParams {
            phi1: c1.phi,
            target_distance: tn,
            ..LawParams::default()
        });
        let t = Tensor1D::from_poses(&c1, &c2).scaled(1.0 / tn);
        let m = law.decoupling_matrix(t.outputs());
        let predicted = m * nalgebra::Vector2::new(u.v, u.omega);
        worst = worst.max(rel_err(
            predicted.as_slice(),
            &output_rate_fd(&c1, &c2, u, tn),
        ));
    }
    assert!(
        worst < 1e-6,
        "worst relative error of corrected (9): {worst:e}"
    );
}

#[test]
fn printed_row_two_of_eq9_is_wrong() {
    // (9) as printed has −sin φ1 / T_N in row 2; finite differences say +sin φ1 / T_N.
    let c1 = Pose2::from_degrees(5.0, -5.0, 45.0);
    let c2 = Pose2::from_degrees(3.0, -4.0, 30.0);
    let u = Velocity::new(0.5, 0.0);
    let t = Tensor1D::from_poses(&c1, &c2);
    let fd = output_rate_fd(&c1, &c2, u, 1.0);
    let printed = -c1.phi.sin() * u.v + (t.t222() - t.t211()) * u.omega;
    let corrected = c1.phi.sin() * u.v + (t.t222() - t.t211()) * u.omega;
    assert!((corrected - fd[1]).abs() < 1e-8);
    assert!((printed - fd[1]).abs() > 0.1);
}

#[test]
fn bearings_grow_at_omega_when_rotating_in_place() {
    let mut rng = rng(12);
    let pose = random_pose(&mut rng);
    let omega = 0.4;
    let dt = 1e-3;
    let turned = Unicycle::step(&pose, Velocity::new(0.0, omega), dt);
    for p in random_points(&mut rng, 30) {
        let before = omniservo::Bearing::of_point(&pose, &p).radians();
        let after = omniservo::Bearing::of_point(&turned, &p).radians();
        let rate = omniservo::geometry::wrap_angle(after - before) / dt;
        assert!((rate - omega).abs() < 1e-9, "rate {rate}");
    }
}

#[test]
fn bearing_convention_ahead_and_right() {
    let pose = Pose2::from_degrees(0.0, 0.0, 0.0);
    let ahead = nalgebra::Point2::new(0.0, 5.0);
    let right = nalgebra::Point2::new(5.0, 0.0);
    assert!(omniservo::Bearing::of_point(&pose, &ahead).radians().abs() < 1e-15);
    let r = omniservo::Bearing::of_point(&pose, &right).radians();
    assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
}

use rand::Rng;
