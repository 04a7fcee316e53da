//! One closed-loop run through the library API: `cargo run --example closed_loop`.
//!
//! The same run as `omniservo simulate --law robust --start 4,-7,150 --noise-px 1`, from
//! code: a start the paper's law cannot reach (the target behind the robot), 1 px of image
//! noise, then the run's samples and its score against the accuracy floor.

use omniservo::Pose2;
use omniservo_sim::{accuracy_floor, run, Config, LawKind};

fn main() {
    let mut config = Config::default(); // the reference room, the `hyper` camera, 30 points
    config.robot.law = LawKind::Robust;
    config.robot.estimator = omniservo::Estimator::Msac;
    config.sim.noise_px = 1.0;
    config.sim.dt = 0.05;
    config.validate().expect("a valid configuration");

    let start = Pose2::from_degrees(4.0, -7.0, 150.0);
    let result = run(&config, start);

    println!("   t (s)        x (m)    y (m)    φ (°)   mode");
    let mut last = f64::NEG_INFINITY;
    for s in &result.samples {
        if s.t - last >= 10.0 {
            last = s.t;
            let mode = s.phase.name();
            println!(
                "{:8.2} {:12.3} {:8.3} {:8.2}   {mode}",
                s.t,
                s.pose.x,
                s.pose.y,
                s.pose.phi.to_degrees()
            );
        }
    }
    let floor = accuracy_floor(&config).map(|p| p.distance_to_origin());
    println!(
        "{}: {:.2} cm and {:.3}° from the target (accuracy floor of this target image: {})",
        result.outcome.name(),
        100.0 * result.position_error(),
        result.heading_error_deg(),
        floor.map_or("—".into(), |f| format!("{:.2} cm", 100.0 * f)),
    );
    if let Some(why) = &result.failure {
        println!("failure: {why}");
    }
    assert!(
        result.position_error() < 0.05,
        "the robot did not reach the target"
    );
}
