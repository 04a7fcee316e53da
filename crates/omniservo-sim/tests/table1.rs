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
            let mse = r.tracking_mse.expect("step 1 controlled");
            assert!(mse <= m, "{label}: MSE {mse:e}");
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
    c.robot.estimator = omniservo::Estimator::Linear;
    check_table(&c, 1.0, 0.15, Some(1e-5));
}

#[test]
fn other_cameras_reach_the_target() {
    for camera in [
        omniservo::CameraPreset::Para,
        omniservo::CameraPreset::Fisheye,
    ] {
        let mut c = Config::default();
        c.robot.camera.preset = camera;
        c.set_phi1_mode(Phi1Mode::Zero);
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

/// Total variation of the commands over the control part of a run, (m/s, rad/s).
fn total_variation(r: &omniservo_sim::RunResult) -> (f64, f64) {
    let control: Vec<_> = r.samples.iter().filter(|s| s.t >= 0.0).collect();
    control.windows(2).fold((0.0, 0.0), |(v, w), p| {
        (
            v + (p[1].command.v - p[0].command.v).abs(),
            w + (p[1].command.omega - p[0].command.omega).abs(),
        )
    })
}

/// The paper's sign terms chatter the commands at every period; sat(s/ε) does not, at the cost
/// of a steady-state error of the order of ε (measured: ≤ 1.8 cm with ε = 0.001, 0.9 cm without).
#[test]
fn a_boundary_layer_ends_the_chattering_and_keeps_table1_within_2_cm() {
    let mut smooth = Config::default();
    smooth.robot.paper.boundary_layer = Some(1e-3);
    for (start, phi1) in [
        ((5.0, -5.0, 45.0), Phi1Mode::Known),
        ((1.0, -14.0, -6.0), Phi1Mode::Zero),
    ] {
        let pose = omniservo::Pose2::from_degrees(start.0, start.1, start.2);
        let mut paper = Config::default();
        paper.set_phi1_mode(phi1);
        smooth.set_phi1_mode(phi1);
        let (chattering, smoothed) = (
            omniservo_sim::run(&paper, pose),
            omniservo_sim::run(&smooth, pose),
        );
        assert_eq!(
            smoothed.outcome,
            Outcome::Reached,
            "{start:?}: {:?}",
            smoothed.failure
        );
        assert!(
            smoothed.position_error() < 0.02,
            "{start:?}: {:?}",
            smoothed.final_pose
        );
        let (tv_paper, tv_smooth) = (total_variation(&chattering), total_variation(&smoothed));
        assert!(
            tv_paper.0 > 1000.0,
            "{start:?}: the paper's law chatters: {tv_paper:?}"
        );
        assert!(
            tv_smooth.0 < 1.0 && tv_smooth.1 < 2.0,
            "{start:?}: {tv_smooth:?}"
        );
    }
}

/// φ1 from the first tensor's decomposition (the paper's way on its robot) equals the true
/// initial heading, and the runs end as with φ1 known, within 1 cm and 0.15°. Where the drive
/// runs along the line to the target (collinear centres: a double root, no geometry from the
/// tensor), from the scene triangulated from the drive.
#[test]
fn phi1_estimated_from_the_images_is_the_true_heading() {
    let mut c = Config::default();
    c.set_phi1_mode(Phi1Mode::Estimated);
    for start in [
        (5.0, -5.0, 45.0),
        (-5.0, -12.0, -30.0),
        (0.0, -8.0, 0.0),
        (1.0, -14.0, -6.0),
    ] {
        let pose = omniservo::Pose2::from_degrees(start.0, start.1, start.2);
        let r = omniservo_sim::run(&c, pose);
        let phi1 = r.phi1_estimated.expect("an estimate").to_degrees();
        assert!(
            (phi1 - start.2).abs() < 0.01,
            "{start:?}: φ1 estimated {phi1}°"
        );
        assert_eq!(r.outcome, Outcome::Reached, "{start:?}: {:?}", r.failure);
        assert!(r.position_error() < 0.01, "{start:?}: {:?}", r.final_pose);
        assert!(
            r.heading_error_deg() < 0.15,
            "{start:?}: {:?}",
            r.final_pose
        );
    }
}
