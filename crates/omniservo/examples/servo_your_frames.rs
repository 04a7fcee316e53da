//! The controller fed by your own frames: `cargo run --example servo_your_frames`.
//!
//! What a robot's program does around the method crate: for every camera frame, make the
//! bearing triplets (initial, current, target), estimate and normalize the tensor, hand the
//! observation to the law behind its fail-safe, limit the command, and send it to the base.
//! The "robot" here is a unicycle this program moves itself, and its "camera" gives the
//! bearings of wall points with 2 mrad of noise; put your camera and your base in their place.

use nalgebra::Point2;
use omniservo::control::{
    CommandLimiter, FailSafe, FailSafeParams, NoTensor, Observation, SafetyState,
};
use omniservo::{
    Bearing, BearingTriplet, Estimator, LawParams, Mode, Pose2, Saturation, TwoStepLaw, Unicycle,
    Velocity,
};

/// The robot's camera: the bearings of the room's features from where the robot is.
struct Camera {
    features: Vec<Point2<f64>>,
    frame: u32,
}

impl Camera {
    fn bearings(&mut self, robot: &Pose2) -> Vec<Bearing> {
        self.frame += 1;
        let frame = f64::from(self.frame);
        self.features
            .iter()
            .enumerate()
            // Deterministic ±2 mrad of "noise", different in every frame.
            .map(|(i, p)| {
                Bearing::of_point(robot, p).turned(0.002 * (frame * 7.1 + i as f64).sin())
            })
            .collect()
    }
}

fn triplets(initial: &[Bearing], current: &[Bearing], target: &[Bearing]) -> Vec<BearingTriplet> {
    (0..initial.len())
        .map(|i| BearingTriplet::new(initial[i], current[i], target[i]))
        .collect()
}

fn main() {
    let dt = 0.1; // a 10 Hz camera
    let mut camera = Camera {
        features: (0..30)
            .map(|k| {
                let a = f64::from(k) * 0.21;
                Point2::new(12.0 * a.cos(), -7.0 + 15.0 * a.sin())
            })
            .collect(),
        frame: 0,
    };
    // The target image was taken at the origin; the robot starts 8 m behind, turned 10°.
    let target = camera.bearings(&Pose2::ORIGIN);
    let mut robot = Pose2::from_degrees(1.0, -8.0, 10.0);
    let initial = camera.bearings(&robot);

    // Pre-motion: 1 m straight ahead at 0.25 m/s, so that the current view leaves the
    // initial one (with noisy images a shorter baseline gives a poor first tensor).
    let ahead = Velocity {
        v: 0.25,
        omega: 0.0,
    };
    for _ in 0..40 {
        robot = Unicycle::step(&robot, ahead, dt);
    }

    let law = TwoStepLaw::new(LawParams {
        tau: 60.0,
        phi1: 0.0,
        ..LawParams::default()
    });
    let mut servo = FailSafe::new(law, FailSafeParams::default());
    let mut limiter = CommandLimiter::new(Saturation {
        v_max: Some(0.3),
        omega_max: Some(0.5),
        accel_max: Some(0.5),
        alpha_max: Some(1.0),
    });
    let mut started = false;
    let mut t = 0.0;
    while t < 90.0 {
        let frame = triplets(&initial, &camera.bearings(&robot), &target);
        let estimate = Estimator::Calibrated.estimate(&frame);
        let tensor = estimate
            .and_then(|e| e.tensor.normalized())
            .map_err(NoTensor::from);
        let observation = Observation {
            tensor: tensor.as_ref().copied(),
            raw: None,
            triplets: &frame,
            features: &[],
            sensitivities: &[],
        };
        if !started {
            servo
                .begin(&observation)
                .expect("a first tensor after the pre-motion");
            started = true;
        }
        let (wanted, output, state) = servo.update(t, Ok(&observation));
        let command = limiter.apply(wanted, dt);
        robot = Unicycle::step(&robot, command, dt); // your base driver here
        if let SafetyState::Stopped { reason } = state {
            println!("stopped at t = {t:.1} s: {reason}");
            break;
        }
        if output.is_some_and(|o| o.mode == Mode::Done) {
            break;
        }
        if (t * 10.0).round() as i64 % 100 == 0 {
            let mode = output.map_or("held", |o| o.mode.name());
            println!(
                "t = {t:5.1} s  {mode:<12} v = {:+.3} m/s  ω = {:+.3} rad/s",
                command.v, command.omega
            );
        }
        t += dt;
    }
    println!(
        "ended {:.1} cm from the target, heading {:.2}°",
        100.0 * robot.distance_to_origin(),
        robot.phi.to_degrees()
    );
    assert!(
        robot.distance_to_origin() < 0.05,
        "the robot did not reach the target"
    );
}
