//! Properties of the closed loop that the paper states: exponential orientation decay in
//! step 2 (18)–(19), the pre-motion, determinism, and failure reporting.

use omniservo::{Pose2, StopRule};
use omniservo_sim::{run, Config, Outcome, Phase, TensorSource};

#[test]
fn step2_decays_sin_phi_at_k_omega() {
    let mut c = Config::default();
    c.sim.tensor = TensorSource::Oracle;
    let r = run(&c, Pose2::from_degrees(-5.0, -12.0, -30.0));
    let tau = c.robot.paper.tau;
    let at = |t: f64| {
        r.samples
            .iter()
            .find(|s| (s.t - t).abs() < 1e-9)
            .map(|s| s.pose.phi.sin())
            .unwrap()
    };
    let (a, b) = (at(tau + 2.0), at(tau + 12.0));
    let rate = (a / b).ln() / 10.0;
    assert!(
        (rate - c.robot.paper.k_omega).abs() < 0.02 * c.robot.paper.k_omega,
        "decay rate {rate}"
    );
}

#[test]
fn premotion_drives_straight_ahead_by_its_distance() {
    let c = Config::default();
    let start = Pose2::from_degrees(5.0, -5.0, 45.0);
    let r = run(&c, start);
    let first = r
        .samples
        .iter()
        .find(|s| s.phase != Phase::Premotion)
        .unwrap();
    let moved = first.pose.position() - start.position();
    assert!((moved.norm() - c.servo(0.0).premotion.distance).abs() < 1e-12);
    assert!((moved.normalize() - start.forward_axis()).norm() < 1e-9);
    assert_eq!(first.pose.phi, start.phi);
}

#[test]
fn runs_are_deterministic_for_a_seed() {
    let mut c = Config::default();
    c.sim.noise_px = 1.0;
    c.robot.premotion.distance = Some(1.0);
    c.robot.paper.tau = 60.0;
    let start = Pose2::from_degrees(5.0, -10.0, 35.0);
    let (a, b) = (run(&c, start), run(&c, start));
    assert_eq!(a.final_pose, b.final_pose);
    c.sim.seed = 2;
    assert_ne!(run(&c, start).final_pose, a.final_pose);
}

#[test]
fn noisy_run_stays_bounded_and_reports() {
    let mut c = Config::default();
    c.sim.noise_px = 1.0;
    c.robot.premotion.distance = Some(1.0);
    c.robot.paper.tau = 60.0;
    let r = run(&c, Pose2::from_degrees(5.0, -10.0, 35.0));
    assert!(r.final_pose.is_finite());
    assert!(r.position_error() < 1.0, "{:?}", r.final_pose);
}

#[test]
fn target_abeam_is_reported_not_divided_by() {
    // Target 90° to the side: T121 vanishes at the start (docs/method.md).
    let c = Config::default();
    let r = run(&c, Pose2::from_degrees(-8.0, 0.0, 90.0));
    assert_eq!(r.outcome, Outcome::Failed);
    assert!(r.failure.is_some(), "{:?}", r.final_pose);
    assert!(r.final_pose.is_finite());
}

#[test]
fn t122_stop_rule_ends_step2_early() {
    let mut c = Config::default();
    c.sim.tensor = TensorSource::Oracle;
    c.robot.paper.stop = StopRule::T122Below {
        threshold: 1e-3,
        seconds: 20.0,
    };
    let r = run(&c, Pose2::from_degrees(-5.0, -12.0, -30.0));
    let last = r.samples.last().unwrap();
    assert!(last.t < c.robot.paper.tau + 20.0, "stopped at {}", last.t);
    assert!(last.tensor.expect("a tensor").t122().abs() < 1e-3);
}

#[test]
fn saturation_bounds_every_command() {
    let mut c = Config::default();
    c.sim.noise_px = 1.0;
    c.robot.premotion.distance = Some(1.0);
    c.robot.limits.v_max = Some(0.3);
    c.robot.limits.omega_max = Some(0.5);
    let r = run(&c, Pose2::from_degrees(5.0, -10.0, 35.0));
    for s in &r.samples {
        assert!(s.command.v.abs() <= 0.3 && s.command.omega.abs() <= 0.5);
    }
}

#[test]
fn losing_the_image_stream_stops_the_robot_with_the_reason() {
    let mut c = Config::default();
    c.sim.faults.dropped_frames = 0.6;
    c.robot.failsafe.hold_s = 0.03;
    let r = run(&c, Pose2::from_degrees(5.0, -5.0, 45.0));
    assert_eq!(r.outcome, Outcome::Failed);
    let reason = r.failure.clone().unwrap();
    assert_eq!(reason.kind(), "no_frame", "{reason}");
    assert!(reason.to_string().contains("no frame"), "{reason}");
    let last = r.samples.last().unwrap();
    assert_eq!(last.safety, "stopped");
    assert_eq!(last.command, omniservo::Velocity::ZERO);
    assert!(r.samples.iter().any(|s| s.safety == "hold"));
}

#[test]
fn each_fault_alone_still_reaches_from_the_rectilinear_start() {
    type SetFault = fn(&mut Config);
    let faults: [(&str, SetFault); 7] = [
        ("latency", |c: &mut Config| c.sim.faults.latency_s = 0.1),
        ("dropped", |c: &mut Config| {
            c.sim.faults.dropped_frames = 0.2
        }),
        ("dropout", |c: &mut Config| c.sim.faults.dropout = 0.2),
        ("phi1", |c: &mut Config| c.sim.faults.phi1_error_deg = 30.0),
        ("centre", |c: &mut Config| {
            c.sim.faults.centre_error_px = [5.0, 0.0]
        }),
        ("xi", |c: &mut Config| c.sim.faults.xi_error = 0.1),
        ("outliers", |c: &mut Config| {
            c.sim.faults.outliers = 0.3;
            c.robot.estimator = omniservo::Estimator::Msac;
        }),
    ];
    for (name, set) in faults {
        let mut c = Config::default();
        c.sim.dt = 0.1;
        set(&mut c);
        c.validate().unwrap();
        // The rectilinear start reaches the target under each fault alone
        // (scripts/fault-table.sh shows the other starts).
        let r = run(&c, Pose2::from_degrees(0.0, -8.0, 0.0));
        assert_eq!(
            r.outcome,
            Outcome::Reached,
            "{name}: {:?} {:?}",
            r.final_pose,
            r.failure
        );
    }
}

#[test]
fn xi_error_does_not_change_bearings() {
    // θ = atan2(u − u0, v − v0) does not involve ξ: a wrong ξ leaves the loop unchanged.
    let mut c = Config::default();
    c.sim.dt = 0.1;
    let a = run(&c, Pose2::from_degrees(1.0, -14.0, -6.0));
    c.sim.faults.xi_error = 0.1;
    let b = run(&c, Pose2::from_degrees(1.0, -14.0, -6.0));
    assert!((a.final_pose.x - b.final_pose.x).abs() < 1e-9);
}

#[test]
fn accuracy_floor_matches_the_reference_room_figures() {
    // docs/method.md: hyper, 1 px, 30 points: median 1.9 cm, 90th percentile 3.6 cm.
    let mut errors: Vec<f64> = (1..=200)
        .map(|seed| {
            let mut c = Config::default();
            c.sim.noise_px = 1.0;
            c.sim.seed = seed;
            omniservo_sim::accuracy_floor(&c)
                .unwrap()
                .distance_to_origin()
        })
        .collect();
    errors.sort_by(f64::total_cmp);
    let (median, p90) = (errors[100], errors[180]);
    assert!((0.012..0.028).contains(&median), "median {median}");
    assert!((0.025..0.05).contains(&p90), "p90 {p90}");
    // Without noise the floor is the target itself.
    let exact = omniservo_sim::accuracy_floor(&Config::default()).unwrap();
    assert!(exact.distance_to_origin() < 1e-9 && exact.phi.abs() < 1e-9);
}

/// The smallest robust scales the configuration accepts (a Cauchy scale of 1e-5 rad, an MSAC
/// threshold of 1e-10 rad) sit under the trims' floors: the runs end with a result, not a
/// panic (both used to clamp with bounds the wrong way round).
#[test]
fn the_smallest_accepted_robust_scales_run_to_a_result() {
    let start = Pose2::from_degrees(5.0, -5.0, 45.0);
    let mut robust = Config::default();
    robust.robot.law = omniservo_sim::LawKind::Robust;
    robust.robot.robust.localizer.cauchy_rad = 1e-5;
    robust.validate().unwrap();
    assert!(run(&robust, start).final_pose.is_finite());
    let mut msac = Config::default();
    msac.robot.estimator = omniservo::Estimator::Msac;
    msac.robot.msac.threshold_rad = 1e-10;
    msac.validate().unwrap();
    assert!(run(&msac, start).final_pose.is_finite());
}

/// The localizer skips at most every other frame, and none at 10 Hz: there a run is the same
/// to the bit as with every frame resected; at 20 Hz it is not, and it still ends within the
/// tolerances.
#[test]
fn the_localizer_skips_every_other_frame_at_20_hz_and_none_at_10_hz() {
    let start = Pose2::from_degrees(5.0, -5.0, 45.0);
    let at = |dt: f64, period: f64| {
        let mut c = Config::default();
        c.robot.law = omniservo_sim::LawKind::Robust;
        c.sim.dt = dt;
        c.sim.noise_px = 0.5;
        c.robot.robust.localizer.resect_period_s = period;
        c.validate().unwrap();
        run(&c, start)
    };
    let (skipping, every) = (at(0.1, 0.1), at(0.1, 0.0));
    assert_eq!(skipping.final_pose, every.final_pose);
    let (skipping, every) = (at(0.05, 0.1), at(0.05, 0.0));
    assert_ne!(skipping.final_pose, every.final_pose);
    assert_eq!(
        skipping.outcome,
        Outcome::Reached,
        "{:?}",
        skipping.final_pose
    );
}

/// The 1 px noise study's configuration (configs/noise-1px.toml), robust law.
fn noise_study() -> Config {
    let mut c = Config::default();
    c.robot.law = omniservo_sim::LawKind::Robust;
    c.robot.estimator = omniservo::Estimator::Msac;
    c.sim.noise_px = 1.0;
    c.sim.points = 30;
    c.robot.paper.tau = 60.0;
    c.robot.premotion.distance = Some(1.0);
    c
}

/// No silent failure: an arrival the robot cannot believe is not an arrival, and the run
/// stops saying so. Seed 627 of the 30 %-outlier study gives up its approaches believing
/// itself 19 cm off (18.5 cm, truly); before the one run its view, 24 cm off, was not the
/// target image. (Seed 821 does the same, 22 cm off.) Seed 398, which arrived 2.7 m off by
/// belief until the centre fit and the planned re-approach, arrives; so do the runs around
/// it. The view check itself: `tests/failsafe.rs` in the method crate.
#[test]
fn an_arrival_the_robot_cannot_believe_is_a_stop_with_the_reason() {
    let start = Pose2::from_degrees(5.0, -10.0, 35.0);
    let mut c = noise_study();
    c.sim.seed = 627;
    c.sim.faults.outliers = 0.3;
    let r = run(&c, start);
    assert!(r.position_error() > 0.1, "{}", r.position_error());
    let why = r.failure.clone().expect("no reason");
    assert_eq!(why.kind(), "short_of_target", "{why}");
    assert!(why.to_string().contains("short of the target"), "{why}");
    assert_eq!(r.outcome, Outcome::Failed);
    c.sim.faults.outliers = 0.0;
    c.sim.seed = 398;
    let r = run(&c, start);
    assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.failure);
    for seed in 390..398 {
        c.sim.seed = seed;
        let r = run(&c, start);
        assert_eq!(r.outcome, Outcome::Reached, "seed {seed}: {:?}", r.failure);
        assert!(r.position_error() < 0.1, "seed {seed}");
    }
}

/// A belief built on a wrong first geometry that moves with the robot as it should (seed
/// 8059 of the 1 px noise study: a rigid copy of the true path, 1.2 m and 6° off) arrives
/// 2.1 m to the side of the target, turned 4.8°, where the turn hides the shift from the
/// median bearing difference (0.63°) — it ended there reporting a normal end. The spread of
/// the differences (4.3°) doubts the arrival; the law starts afresh from the whole way
/// driven and arrives.
#[test]
fn a_doubted_arrival_starts_afresh_from_the_whole_way_driven() {
    let mut c = noise_study();
    c.sim.seed = 8059;
    let r = run(&c, Pose2::from_degrees(5.0, -10.0, 35.0));
    assert_eq!(r.outcome, Outcome::Reached, "{:?}", r.failure);
    assert!(r.position_error() < 0.05, "{}", r.position_error());
}

/// No leaving the room: a belief built on a wrong first geometry stalls while the robot
/// drives on (seed 6050 of the 1 px noise study, seed 554 of it with 30 % outliers: both
/// drove out of the room, 13 m and 24 m off). The law sees the images stop following the
/// motion, stops, starts its localizer afresh from the whole way driven, and arrives.
#[test]
fn a_belief_that_stalls_while_the_robot_drives_is_started_afresh() {
    let start = Pose2::from_degrees(5.0, -10.0, 35.0);
    for (seed, outliers) in [(6050, 0.0), (554, 0.3)] {
        let mut c = noise_study();
        c.sim.seed = seed;
        c.sim.faults.outliers = outliers;
        let r = run(&c, start);
        assert_eq!(r.outcome, Outcome::Reached, "seed {seed}: {:?}", r.failure);
        assert!(
            r.position_error() < 0.05,
            "seed {seed}: {}",
            r.position_error()
        );
    }
}
