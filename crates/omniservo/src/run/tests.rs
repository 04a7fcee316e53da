//! The run against independent truths: the pre-motion's length and drive by the stamps'
//! clock, the watchdog's gaps, stop orders, and a closed loop on exact bearings.

use super::*;
use crate::control::{FailSafeParams, LawParams, Premotion, RobustLawParams, Saturation};
use crate::observation::FrontendError;
use crate::{BearingTriplet, Estimator, Pose2, RobustParams, Unicycle};
use nalgebra::Point2;

/// Scene points on the reference room's walls.
fn scene() -> Vec<Point2<f64>> {
    let mut points = Vec::new();
    for i in 0..10 {
        let s = f64::from(i) / 10.0;
        points.push(Point2::new(-12.0, -22.0 + 30.0 * s));
        points.push(Point2::new(12.0, -20.0 + 28.0 * s));
        points.push(Point2::new(-11.0 + 23.0 * s, 8.0));
    }
    points
}

/// Exact bearings of the scene from `pose`, with the initial view kept from the start;
/// counts what the run asked of it.
struct Exact {
    initial: Pose2,
    pose: Pose2,
    points: Vec<Point2<f64>>,
    found: Vec<(usize, BearingTriplet)>,
    tracked: usize,
    measured: usize,
}

impl Exact {
    fn new(start: Pose2) -> Self {
        Self {
            initial: start,
            pose: start,
            points: scene(),
            found: Vec::new(),
            tracked: 0,
            measured: 0,
        }
    }
}

impl FrameSource for Exact {
    fn track(&mut self) -> Result<(), FrontendError> {
        self.tracked += 1;
        Ok(())
    }

    fn measure(&mut self) -> Measurement<'_> {
        self.measured += 1;
        let (initial, pose) = (self.initial, self.pose);
        self.found = (self.points.iter().enumerate())
            .map(|(i, p)| (i, BearingTriplet::of_point(&initial, &pose, p)))
            .collect();
        Measurement::Triplets(&self.found)
    }
}

fn config(law: LawConfig, limits: Saturation, premotion: Premotion) -> RunConfig {
    RunConfig {
        servo: ServoConfig {
            law,
            estimator: Estimator::Calibrated,
            msac: RobustParams::default(),
            failsafe: FailSafeParams::default(),
            limits,
            premotion,
        },
        period_s: 0.1,
        frame_timeout_s: 0.5,
    }
}

fn paper(start: Pose2) -> LawConfig {
    LawConfig::Paper(LawParams {
        phi1: start.phi,
        ..LawParams::default()
    })
}

const ONE_METRE: Premotion = Premotion {
    distance: 1.0,
    speed: 0.1,
    track: true,
};

/// Drives the run over the unicycle with frames every `dt` (stamps from `stamp0`), until
/// it finishes or `max` periods pass: the periods and where the robot ended.
fn drive(run: &mut Run, start: Pose2, dt: f64, stamp0: f64, max: usize) -> (Vec<Period>, Exact) {
    let mut source = Exact::new(start);
    let mut periods = vec![run.start(stamp0)];
    for k in 1..max {
        let command = periods.last().and_then(|p| p.command).unwrap_or_default();
        source.pose = Unicycle::step(&source.pose, command, dt);
        if run.is_finished() {
            break;
        }
        periods.push(run.frame(stamp0 + k as f64 * dt, &mut source));
    }
    (periods, source)
}

#[test]
fn the_premotion_lasts_its_distance_over_its_speed_by_the_stamps() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    for (dt, stamp0) in [(0.1, 0.0), (0.1, 1.7e9), (0.01, 3.0), (0.25, 0.0)] {
        let mut run = Run::new(&config(paper(start), Saturation::default(), ONE_METRE));
        let (periods, source) = drive(&mut run, start, dt, stamp0, 2000);
        let premotion = periods
            .iter()
            .take_while(|p| p.phase == Phase::Premotion)
            .count();
        assert_eq!(premotion, ONE_METRE.periods(dt), "dt {dt}");
        assert_eq!(premotion, (10.0 / dt).round() as usize, "dt {dt}");
        // The front end followed each frame of the drive but the first (the initial image).
        assert_eq!(source.tracked, premotion - 1);
        let first = &periods[premotion];
        assert_eq!(first.t, Some(0.0));
        assert!(first.step.is_some() && first.frame);
        assert!((run.premotion_driven_m() - 1.0).abs() < 1e-9, "dt {dt}");
    }
}

#[test]
fn a_premotion_without_tracking_asks_the_front_end_nothing_until_control() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let blind = Premotion {
        track: false,
        ..ONE_METRE
    };
    let mut run = Run::new(&config(paper(start), Saturation::default(), blind));
    let (periods, source) = drive(&mut run, start, 0.1, 0.0, 105);
    assert_eq!(source.tracked, 0);
    // Begin and the first step read one frame; every frame after is measured once.
    assert_eq!(source.measured, periods.len() - 100);
}

#[test]
fn the_limits_ramp_the_premotion_and_the_law_is_told_what_it_drove() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let limits = Saturation {
        accel_max: Some(0.5),
        ..Saturation::default()
    };
    let mut run = Run::new(&config(paper(start), limits, ONE_METRE));
    let (periods, source) = drive(&mut run, start, 0.1, 0.0, 101);
    // 0.5 m/s² over the first 0.1 s period: 0.05 m/s, then the speed.
    assert_eq!(periods[0].command.unwrap().v, 0.05);
    assert_eq!(periods[1].command.unwrap().v, 0.1);
    // Where the unicycle went, exactly: 0.05·0.1 + 99·0.1·0.1 metres.
    let driven = source.pose.y - start.y;
    assert!((driven - 0.995).abs() < 1e-12, "{driven}");
    assert!((run.premotion_driven_m() - driven).abs() < 1e-12);
}

#[test]
fn a_gap_in_the_stamps_holds_the_last_command_then_stops() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let mut run = Run::new(&config(paper(start), Saturation::default(), ONE_METRE));
    let (periods, mut source) = drive(&mut run, start, 0.1, 0.0, 120);
    let last = periods.last().unwrap().clone();
    assert!(last.phase.is_control() && last.stamp > 11.8);
    // Nothing due before the timeout; then one period at 0.5 s, and one each 0.1 s after.
    assert!(run.watchdog(last.stamp + 0.49).is_none());
    let gaps: Vec<Period> = std::iter::from_fn(|| run.watchdog(last.stamp + 5.0)).collect();
    let after: Vec<f64> = gaps.iter().map(|p| p.stamp - last.stamp).collect();
    assert!((after[0] - 0.5).abs() < 1e-9, "{after:?}");
    assert!(after.windows(2).all(|w| (w[1] - w[0] - 0.1).abs() < 1e-9));
    assert!(gaps.iter().all(|p| !p.frame));
    // The fail-safe holds the last command for its 1 s, then stops for want of frames.
    let (stop, held) = gaps.split_last().unwrap();
    assert!(held.len() >= 5 && held.len() <= 6, "{after:?}");
    assert!(held.iter().all(|p| p.command == last.command
        && matches!(p.step.as_ref().unwrap().state, SafetyState::Holding { .. })));
    assert!(*after.last().unwrap() > 1.0 && *after.last().unwrap() < 1.1 + 1e-9);
    assert_eq!(stop.command, Some(Velocity::ZERO));
    assert_eq!(run.phase(), Phase::Stopped);
    assert_eq!(run.stopped().unwrap().kind(), "no_frame");
    // And nothing after: no period, no command.
    assert!(run.watchdog(last.stamp + 10.0).is_none());
    assert_eq!(run.frame(last.stamp + 10.0, &mut source).command, None);
}

#[test]
fn a_stop_order_sends_one_zero_then_nothing() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let mut run = Run::new(&config(paper(start), Saturation::default(), ONE_METRE));
    let (periods, mut source) = drive(&mut run, start, 0.1, 0.0, 30);
    assert_eq!(periods.last().unwrap().phase, Phase::Premotion);
    let stop = run
        .stop(3.0, RunStop::Requested("stop requested".into()))
        .unwrap();
    assert_eq!(stop.command, Some(Velocity::ZERO));
    assert_eq!(
        run.stopped(),
        Some(&RunStop::Requested("stop requested".into()))
    );
    assert!(run.stop(3.1, RunStop::Requested("again".into())).is_none());
    assert_eq!(run.frame(3.1, &mut source).command, None);
}

#[test]
fn too_few_features_after_the_premotion_stop_the_run_at_begin() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let mut run = Run::new(&config(paper(start), Saturation::default(), ONE_METRE));
    run.start(0.0);
    let few = [(
        0,
        BearingTriplet::of_point(&start, &start, &Point2::new(1.0, 8.0)),
    )];
    let period = run.frame(10.0, &mut Given(Measurement::Triplets(&few)));
    assert_eq!(period.phase, Phase::Stopped);
    assert_eq!(period.command, Some(Velocity::ZERO));
    assert_eq!(run.stopped().unwrap().kind(), "begin");
}

#[test]
fn both_laws_reach_the_target_on_exact_bearings() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let robust = LawConfig::Robust(RobustLawParams::default());
    for law in [paper(start), robust] {
        let mut run = Run::new(&config(law, Saturation::default(), ONE_METRE));
        let (periods, source) = drive(&mut run, start, 0.1, 0.0, 3000);
        assert_eq!(run.phase(), Phase::Done, "{law:?}");
        assert_eq!(periods.last().unwrap().command, Some(Velocity::ZERO));
        let off = source.pose.distance_to_origin();
        assert!(off < 0.02, "{law:?} ended {off} m off");
    }
}

/// A source whose camera sends images of another size: the front end fails on every frame.
struct Lost;

const WRONG_SIZE: FrontendError = FrontendError::Size {
    which: "current",
    got: (640, 480),
    want: (1024, 768),
};

impl FrameSource for Lost {
    fn track(&mut self) -> Result<(), FrontendError> {
        Err(WRONG_SIZE)
    }

    fn measure(&mut self) -> Measurement<'_> {
        Measurement::Failed(WRONG_SIZE)
    }
}

/// Each period says what the fail-safe did and why, by kind: a lost track in the pre-motion
/// (the drive goes on), a missed pre-motion period (held), a lost track under the law (held,
/// then a stop of kind `images`, not the estimator's).
#[test]
fn every_period_says_what_the_fail_safe_did_and_why() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    let mut run = Run::new(&config(paper(start), Saturation::default(), ONE_METRE));
    assert_eq!(run.start(0.0).safety(), "ok");
    let tracked = run.frame(0.1, &mut Lost);
    assert_eq!(tracked.safety(), "ok");
    assert_eq!(tracked.reason().map(|r| r.1), Some("images"));
    assert_eq!(tracked.command, Some(Velocity::new(0.1, 0.0)));
    let blind = run.missing(0.2);
    assert_eq!((blind.safety(), blind.blind), ("hold", Some(1)));
    assert_eq!(blind.reason().map(|r| r.1), Some("no_frame"));
    // Control on exact bearings, then the track lost: held for the hold, then stopped.
    let (_, mut exact) = drive(&mut run, start, 0.1, 0.0, 1);
    exact.pose = Unicycle::step(&start, Velocity::new(0.1, 0.0), 10.0);
    assert!(run.frame(10.0, &mut exact).phase.is_control());
    let held = run.frame(10.1, &mut Lost);
    assert_eq!(held.safety(), "hold");
    assert_eq!(held.reason().map(|r| r.1), Some("images"));
    let stopped = (2..30)
        .map(|k| run.frame(10.0 + 0.1 * f64::from(k), &mut Lost))
        .find(|p| p.stop.is_some())
        .expect("no stop after the hold");
    assert_eq!(stopped.safety(), "stopped");
    assert_eq!(run.stopped().unwrap().kind(), "images");
    assert!(stopped.reason().unwrap().0.contains("(640, 480)"));
}

/// A configuration whose watchdog would not move the clock on is refused, and a run built
/// from one anyway counts no gap instead of hanging.
#[test]
fn a_watchdog_that_cannot_move_on_is_refused_and_never_hangs() {
    let start = Pose2::from_degrees(0.0, -8.0, 0.0);
    for (period_s, frame_timeout_s) in [(0.1, 0.0), (0.0, 0.5), (0.1, f64::NAN), (-1.0, 0.5)] {
        let c = RunConfig {
            period_s,
            frame_timeout_s,
            ..config(paper(start), Saturation::default(), ONE_METRE)
        };
        assert!(c.validate().is_err(), "{period_s} {frame_timeout_s}");
        let mut run = Run::new(&c);
        run.start(0.0);
        assert!(
            std::iter::from_fn(|| run.watchdog(100.0))
                .take(10_000)
                .count()
                < 10_000
        );
    }
    assert!(config(paper(start), Saturation::default(), ONE_METRE)
        .validate()
        .is_ok());
}
