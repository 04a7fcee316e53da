use super::start::{EXTRA_PREMOTION, MIN_BASELINE};
use super::*;
use crate::geometry::wrap_angle;

/// A frame without a tensor or bearings.
const BLIND: Observation<'static> = Observation {
    tensor: Err(&crate::control::NoTensor::NotAsked),
    raw: None,
    triplets: &[],
    features: &[],
    sensitivities: &[],
};

/// The law begun blind after a 10 cm pre-motion.
fn blind_start() -> RobustLaw {
    let mut law = RobustLaw::new(RobustLawParams {
        premotion_m: 0.1,
        ..RobustLawParams::default()
    });
    law.begin(&BLIND).unwrap();
    law
}

/// Exact bearing triplets of 30 points 5–10 m around, seen from `initial`, `current` and
/// the target (the origin).
fn exact_triplets(initial: &Pose2, current: &Pose2) -> Vec<crate::BearingTriplet> {
    (0..30)
        .map(|k| {
            let (a, r) = (k as f64 * 2.4, 5.0 + (k % 6) as f64);
            let p = nalgebra::Point2::new(r * a.cos(), r * a.sin() - 2.0);
            crate::BearingTriplet::of_point(initial, current, &p)
        })
        .collect()
}

/// Where a 1 m straight pre-motion to `first` began.
fn initial_of(first: &Pose2) -> Pose2 {
    Pose2::new(
        first.x + first.phi.sin(),
        first.y - first.phi.cos(),
        first.phi,
    )
}

/// The law started from the exact frame at `first`, after a 1 m straight pre-motion, and
/// its first command (at t = 0).
fn started_at(first: Pose2) -> (RobustLaw, Velocity) {
    let initial = initial_of(&first);
    let trip = exact_triplets(&initial, &first);
    let tensor = crate::Tensor1D::from_poses(&initial, &first);
    let frame = Observation {
        tensor: Ok(tensor.normalized().unwrap()),
        raw: Some(tensor),
        triplets: &trip,
        features: &[],
        sensitivities: &[],
    };
    let mut law = RobustLaw::new(RobustLawParams {
        premotion_m: 1.0,
        ..RobustLawParams::default()
    });
    law.begin(&frame).unwrap();
    let command = law.update(0.0, &frame).unwrap().command;
    (law, command)
}

/// Far from the target a frame that fits no pose is an error, and the belief moves by
/// the command held over each period once: after three in a row it is the start's
/// moved by the command for three periods, not for the periods' running sum.
#[test]
fn far_off_a_miss_is_an_error_and_the_belief_moves_once_per_period() {
    let first = Pose2::from_degrees(0.5, -3.0, 40.0);
    let (mut law, command) = started_at(first);
    let before = law.localizer().unwrap().pose_m();
    assert!(
        command.omega.abs() > 0.1,
        "{command:?}: a turn to show the heading"
    );
    for k in 1..=3 {
        let e = law.update(0.1 * k as f64, &BLIND).unwrap_err();
        assert!(matches!(e, ControlError::Localize(_)), "{e}");
    }
    let after = law.localizer().unwrap().pose_m();
    let turned = wrap_angle(after.phi - before.phi);
    assert!(
        (turned - 0.3 * command.omega).abs() < 1e-9,
        "turned {turned} rad, the command {} rad over 0.3 s",
        0.3 * command.omega
    );
}

/// Exact frames every `dt` from `first` (the robot moving by the law's commands, from
/// `command`) until the law's final rotation; the time it began.
fn see_until_rotation(law: &mut RobustLaw, first: Pose2, command: Velocity, dt: f64) -> f64 {
    let (mut pose, mut command, mut t) = (first, command, 0.0);
    loop {
        pose = crate::robot::Unicycle::step(&pose, command, dt);
        t += dt;
        let trip = exact_triplets(&initial_of(&first), &pose);
        let frame = Observation {
            triplets: &trip,
            ..BLIND
        };
        let out = law.update(t, &frame).unwrap();
        command = out.command;
        assert!(t < 60.0, "no final rotation");
        if out.mode == Mode::Rotate {
            return t;
        }
    }
}

/// Within centimetres of the target, frames that fit no pose are ridden out on dead
/// reckoning for [`MAX_BLIND_NEAR_S`]: the law goes on commanding, never arrives
/// blind, and then gives up with the localizer's reason. Blind from the first frame 3.6 cm
/// off (the turn and the drive), and blind from the final rotation on (whose dwell, 4 s,
/// would end in an arrival).
#[test]
fn near_the_target_misses_are_ridden_out_for_a_while() {
    let first = Pose2::from_degrees(0.03, -0.02, 0.0);
    for seeing_until_rotation in [false, true] {
        let (mut law, command) = started_at(first);
        let dt = 0.1;
        let blind_from = if seeing_until_rotation {
            see_until_rotation(&mut law, first, command, dt)
        } else {
            0.0
        };
        let failed = (1..400).find_map(|k| {
            let t = blind_from + k as f64 * dt;
            match law.update(t, &BLIND) {
                Ok(out) => {
                    assert_ne!(out.mode, Mode::Done, "arrived blind at {t} s");
                    assert!(out.command.is_finite());
                    None
                }
                Err(e) => Some((t - blind_from, e)),
            }
        });
        let (blind, e) = failed.expect("never gave up");
        assert!(matches!(e, ControlError::Localize(_)), "{e}");
        assert!(
            blind > MAX_BLIND_NEAR_S && blind <= MAX_BLIND_NEAR_S + 2.0 * dt,
            "gave up after {blind} s blind"
        );
    }
}

/// Through the straight start the law asks for no tensor until the last two periods
/// before the baseline is driven, and from then on until the localizer starts.
#[test]
fn the_tensor_is_wanted_only_once_the_baseline_is_near() {
    let mut law = blind_start();
    let dt = 0.05;
    let mut wanted_at = None;
    for k in 0..200 {
        if law.wants_tensor() && wanted_at.is_none() {
            wanted_at = Some(law.start_odometry().distance_to_origin());
        }
        if law.start_odometry().distance_to_origin() >= MIN_BASELINE.1 {
            assert!(law.wants_tensor(), "not wanted after the baseline");
            break;
        }
        law.update(k as f64 * dt, &BLIND).unwrap();
    }
    let at = wanted_at.expect("never wanted");
    let step = MIN_BASELINE.0 * dt;
    assert!(
        at < MIN_BASELINE.1 && at >= MIN_BASELINE.1 - 2.0 * step - 1e-9,
        "{at}"
    );
}

/// A robot that sees nothing drives its straight start and then the arc, and stops
/// with a reason once the arc is as long as allowed: the arc's circle never takes it
/// 1.5 m farther from the start, so its displacement alone never stopped it.
#[test]
fn a_blind_robot_stops_after_the_longest_arc() {
    let mut law = blind_start();
    let dt = 0.05;
    let stopped = (0..4000).find_map(|k| law.update(k as f64 * dt, &BLIND).err().map(|e| (k, e)));
    let (k, e) = stopped.expect("a blind robot never stopped");
    assert!(matches!(e, ControlError::Localize(_)), "{e}");
    // 0.9 m straight at 0.2 m/s, then 1.5 m of arc at 0.1 m/s.
    let t = k as f64 * dt;
    let expected = (MIN_BASELINE.1 - 0.1) / MIN_BASELINE.0 + EXTRA_PREMOTION.2 / EXTRA_PREMOTION.0;
    assert!(
        (t - expected).abs() < 0.5,
        "stopped at {t} s, expected {expected} s"
    );
}

impl RobustLaw {
    /// Where the robot went while starting (the origin once localized).
    fn start_odometry(&self) -> Pose2 {
        match &self.stage {
            Stage::Starting(s) => s.odometry,
            Stage::Localized(_) => Pose2::ORIGIN,
        }
    }
}
