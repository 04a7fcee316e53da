//! The exact zero-order-hold step against a fine RK4 integration of (1).

use omniservo::{Pose2, Unicycle, Velocity};

fn rk4(pose: Pose2, u: Velocity, dt: f64, n: usize) -> Pose2 {
    let h = dt / n as f64;
    let mut s = [pose.x, pose.y, pose.phi];
    let f = |s: [f64; 3]| Unicycle::rate(&Pose2::new(s[0], s[1], s[2]), u);
    for _ in 0..n {
        let add =
            |a: [f64; 3], b: [f64; 3], k: f64| [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]];
        let k1 = f(s);
        let k2 = f(add(s, k1, h / 2.0));
        let k3 = f(add(s, k2, h / 2.0));
        let k4 = f(add(s, k3, h));
        for i in 0..3 {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    Pose2::new(s[0], s[1], s[2])
}

#[test]
fn exact_step_matches_fine_integration() {
    let cases = [
        (
            Pose2::from_degrees(5.0, -5.0, 45.0),
            Velocity::new(0.3, 0.2),
            0.1,
        ),
        (
            Pose2::from_degrees(-1.0, 2.0, -120.0),
            Velocity::new(-0.5, 1.5),
            2.0,
        ),
        (
            Pose2::from_degrees(0.0, 0.0, 10.0),
            Velocity::new(1.0, 1e-7),
            1.0,
        ),
        (
            Pose2::from_degrees(0.0, 0.0, 10.0),
            Velocity::new(1.0, 0.0),
            3.0,
        ),
        (
            Pose2::from_degrees(1.0, 1.0, 0.0),
            Velocity::new(0.0, -0.8),
            0.5,
        ),
    ];
    for (p, u, dt) in cases {
        let exact = Unicycle::step(&p, u, dt);
        let fine = rk4(p, u, dt, 10_000);
        let err =
            (exact.x - fine.x).abs() + (exact.y - fine.y).abs() + (exact.phi - fine.phi).abs();
        assert!(err < 1e-10, "{p:?} {u:?} {dt}: {err:e}");
    }
}

#[test]
fn straight_motion_follows_the_forward_axis() {
    let p = Pose2::from_degrees(0.0, 0.0, 90.0);
    let q = Unicycle::step(&p, Velocity::new(1.0, 0.0), 2.0);
    // Heading 90° (counter-clockwise) points the robot along −x.
    assert!((q.x + 2.0).abs() < 1e-12 && q.y.abs() < 1e-12);
}
