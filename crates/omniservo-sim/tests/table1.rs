//! The paper's Table 1 in closed loop, tensor estimated from simulated images, no noise.

use omniservo_sim::{paper_study, Config, Outcome, Phi1Mode};

fn check_table(config: &Config, max_cm: f64, max_deg: f64, max_mse: Option<f64>) {
    for (cell, r) in paper_study(config) {
        let label = format!("{:?} φ1 {}", cell.start, cell.phi1.name());
        assert!(r.failure.is_none(), "{label}: {:?}", r.failure);
        let cm = r.position_error() * 100.0;
        assert!(cm <= max_cm, "{label}: ended {cm:.3} cm from the target");
        assert!(
            r.heading_error_deg() <= max_deg,
            "{label}: {:.3}°",
            r.heading_error_deg()
        );
        if let Some(m) = max_mse {
            assert!(r.tracking_mse <= m, "{label}: MSE {:e}", r.tracking_mse);
        }
        assert_eq!(r.outcome, Outcome::Reached, "{label}");
        if cell.start == (-5.0, -12.0, -30.0) {
            let t = r.switch_time.expect("the bounded law engages");
            assert!((80.0..=92.0).contains(&t), "{label}: switch at {t} s");
        }
    }
}

#[test]
fn table1_at_100_hz() {
    check_table(&Config::default(), 1.0, 0.15, Some(1e-5));
}

#[test]
fn table1_at_10_hz() {
    let mut c = Config::default();
    c.sim.dt = 0.1;
    check_table(&c, 1.5, 0.15, None);
}

#[test]
fn table1_with_the_linear_estimator() {
    let mut c = Config::default();
    c.sim.estimator = omniservo::Estimator::Linear;
    check_table(&c, 1.0, 0.15, Some(1e-5));
}

#[test]
fn other_cameras_reach_the_target() {
    for camera in [
        omniservo::CameraPreset::Para,
        omniservo::CameraPreset::Fisheye,
    ] {
        let mut c = Config::default();
        c.sim.camera = camera;
        c.sim.phi1 = Phi1Mode::Zero;
        let r = omniservo_sim::run(&c, omniservo::Pose2::from_degrees(1.0, -14.0, -6.0));
        assert_eq!(
            r.outcome,
            Outcome::Reached,
            "{camera:?}: {:?} {:?}",
            r.final_pose,
            r.failure
        );
    }
}
