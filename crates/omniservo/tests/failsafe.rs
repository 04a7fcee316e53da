//! The fail-safe holds the last good command for a bounded time, then stops for good; the
//! limiter bounds speed and acceleration.

use omniservo::control::NoTensor;
use omniservo::control::{
    CommandLimiter, FailSafe, FailSafeParams, Miss, Observation, SafetyState, StopReason,
};
use omniservo::observation::FrontendError;
use omniservo::{LawParams, Pose2, Saturation, Tensor1D, TwoStepLaw, Velocity};

fn law() -> FailSafe<TwoStepLaw> {
    let c1 = Pose2::from_degrees(5.0, -5.0, 45.0);
    let mut f = FailSafe::new(
        TwoStepLaw::new(LawParams {
            phi1: c1.phi,
            ..LawParams::default()
        }),
        FailSafeParams {
            hold_s: 0.5,
            ..Default::default()
        },
    );
    let t0 = Tensor1D::from_poses(&c1, &Pose2::from_degrees(4.9, -4.9, 45.0))
        .normalized()
        .unwrap();
    f.begin(&Observation::tensor_only(t0)).unwrap();
    f
}

fn tensor_at(x: f64) -> Tensor1D {
    let c1 = Pose2::from_degrees(5.0, -5.0, 45.0);
    Tensor1D::from_poses(&c1, &Pose2::from_degrees(x, -x, 45.0))
        .normalized()
        .unwrap()
}

#[test]
fn holds_then_stops_and_stays_stopped() {
    let mut f = law();
    let (good, out, state) = f.update(0.0, Ok(&Observation::tensor_only(tensor_at(4.8))));
    assert!(out.is_some() && state == SafetyState::Nominal && good != Velocity::ZERO);
    for k in 1..=50 {
        let t = k as f64 * 0.01;
        let (cmd, out, state) = f.update(t, Err(Miss::NoFrame));
        assert!(out.is_none());
        assert_eq!(cmd, good, "held command at {t}");
        assert!(matches!(state, SafetyState::Holding { misses, .. } if misses == k));
    }
    let (cmd, _, state) = f.update(
        0.51,
        Err(Miss::Estimate(NoTensor::Frontend(
            FrontendError::TooFewMatches(3),
        ))),
    );
    assert_eq!(cmd, Velocity::ZERO);
    let SafetyState::Stopped { reason } = state else {
        panic!("{state:?}")
    };
    assert_eq!(
        reason,
        StopReason::Misses {
            miss: Miss::Estimate(NoTensor::Frontend(FrontendError::TooFewMatches(3))),
            misses: 51
        }
    );
    assert_eq!(reason.kind(), "images");
    assert!(reason.to_string().contains("51 consecutive"), "{reason}");
    // A good tensor later does not restart the robot.
    let (cmd, out, state) = f.update(0.6, Ok(&Observation::tensor_only(tensor_at(4.7))));
    assert_eq!((cmd, out.is_none()), (Velocity::ZERO, true));
    assert_eq!(state.label(), "stopped");
}

#[test]
fn a_miss_before_any_good_command_stops_at_once() {
    let mut f = law();
    let (cmd, _, state) = f.update(0.0, Err(Miss::NoFrame));
    assert_eq!(cmd, Velocity::ZERO);
    assert_eq!(state.label(), "stopped");
}

#[test]
fn a_good_frame_resets_the_hold() {
    let mut f = law();
    f.update(0.0, Ok(&Observation::tensor_only(tensor_at(4.8))));
    for k in 1..40 {
        f.update(k as f64 * 0.01, Err(Miss::NoFrame));
    }
    f.update(0.4, Ok(&Observation::tensor_only(tensor_at(4.79))));
    for k in 41..80 {
        let (_, _, s) = f.update(k as f64 * 0.01, Err(Miss::NoFrame));
        assert_eq!(s.label(), "hold");
    }
}

#[test]
fn non_finite_tensor_is_a_miss_not_a_command() {
    let mut f = law();
    f.update(0.0, Ok(&Observation::tensor_only(tensor_at(4.8))));
    let (_, out, state) = f.update(0.01, Ok(&Observation::tensor_only(Tensor1D([f64::NAN; 8]))));
    assert!(out.is_none());
    assert_eq!(state.label(), "hold");
}

#[test]
fn limiter_bounds_speed_and_acceleration() {
    let mut l = CommandLimiter::new(Saturation {
        v_max: Some(0.3),
        omega_max: Some(0.5),
        accel_max: Some(1.0),
        alpha_max: Some(2.0),
    });
    let dt = 0.1;
    let mut last = Velocity::ZERO;
    for k in 0..50 {
        let want = if k % 7 < 3 {
            Velocity::new(5.0, -3.0)
        } else {
            Velocity::new(-5.0, 3.0)
        };
        let out = l.apply(want, dt);
        assert!(out.v.abs() <= 0.3 + 1e-12 && out.omega.abs() <= 0.5 + 1e-12);
        assert!((out.v - last.v).abs() <= 1.0 * dt + 1e-12, "{k}");
        assert!((out.omega - last.omega).abs() <= 2.0 * dt + 1e-12, "{k}");
        last = out;
    }
    let mut free = CommandLimiter::new(Saturation::default());
    assert_eq!(
        free.apply(Velocity::new(7.0, -2.0), dt),
        Velocity::new(7.0, -2.0)
    );
}

/// A law that drives at 0.2 m/s until its command turns to NaN at `bad_from` seconds.
struct GoesBad {
    bad_from: f64,
}

impl omniservo::control::Controller for GoesBad {
    fn begin(&mut self, _: &Observation<'_>) -> Result<(), omniservo::control::ControlError> {
        Ok(())
    }

    fn update(
        &mut self,
        t: f64,
        _: &Observation<'_>,
    ) -> Result<omniservo::control::ControlOutput, omniservo::control::ControlError> {
        let v = if t < self.bad_from { 0.2 } else { f64::NAN };
        Ok(omniservo::control::ControlOutput {
            command: Velocity::new(v, 0.0),
            mode: omniservo::control::Mode::Drive,
            diagnostics: omniservo::control::Diagnostics::Robust {
                belief: None,
                outputs: None,
                centre_offset_px: None,
            },
        })
    }

    fn horizon_s(&self) -> f64 {
        10.0
    }
}

#[test]
fn a_non_finite_command_never_reaches_the_motors() {
    let mut f = FailSafe::new(
        GoesBad { bad_from: 0.1 },
        FailSafeParams {
            hold_s: 0.05,
            ..Default::default()
        },
    );
    let frame = Observation::tensor_only(tensor_at(4.8));
    f.begin(&frame).unwrap();
    let mut states = Vec::new();
    for k in 0..30 {
        let (cmd, _, state) = f.update(k as f64 * 0.01, Ok(&frame));
        assert!(cmd.is_finite(), "{cmd:?} at period {k}");
        states.push(state.label());
    }
    // Driving, the last good command held for hold_s, then stopped with the reason.
    assert_eq!(states[9], "ok");
    assert_eq!(states[10], "hold");
    let (_, _, state) = f.update(0.3, Ok(&frame));
    let SafetyState::Stopped { reason } = state else {
        panic!("{state:?}")
    };
    assert_eq!(reason.kind(), "non_finite_command", "{reason}");
    assert!(reason.to_string().contains("not finite"), "{reason}");
}

/// A law that believes it has arrived (at `belief`, or has no belief at all).
struct Arrives {
    localizes: bool,
    belief: Pose2,
}

impl omniservo::control::Controller for Arrives {
    fn begin(&mut self, _: &Observation<'_>) -> Result<(), omniservo::control::ControlError> {
        Ok(())
    }

    fn update(
        &mut self,
        _: f64,
        _: &Observation<'_>,
    ) -> Result<omniservo::control::ControlOutput, omniservo::control::ControlError> {
        Ok(omniservo::control::ControlOutput {
            command: Velocity::ZERO,
            mode: omniservo::control::Mode::Done,
            diagnostics: omniservo::control::Diagnostics::Robust {
                belief: self.localizes.then_some(self.belief),
                outputs: None,
                centre_offset_px: None,
            },
        })
    }

    fn horizon_s(&self) -> f64 {
        10.0
    }
}

/// Features 6–12 m around the target, seen from the initial pose, from `at` and from the
/// target.
fn views(at: Pose2) -> Vec<omniservo::BearingTriplet> {
    (0..30)
        .map(|k| {
            let a = k as f64 * 2.399;
            let r = 6.0 + (k % 7) as f64;
            let p = nalgebra::Point2::new(r * a.cos(), r * a.sin());
            let b = |c: &Pose2| omniservo::Bearing::of_point(c, &p);
            omniservo::BearingTriplet::new(
                b(&Pose2::from_degrees(4.0, -8.0, 30.0)),
                b(&at),
                b(&Pose2::ORIGIN),
            )
        })
        .collect()
}

fn arrive(localizes: bool, at: Pose2) -> SafetyState {
    arrive_believing(localizes, at, Pose2::ORIGIN)
}

fn arrive_believing(localizes: bool, at: Pose2, belief: Pose2) -> SafetyState {
    let law = Arrives { localizes, belief };
    let mut f = FailSafe::new(law, FailSafeParams::default());
    let t = views(at);
    let frame = Observation {
        tensor: Err(&NoTensor::NotAsked),
        raw: None,
        triplets: &t,
        features: &[],
        sensitivities: &[],
    };
    f.begin(&frame).unwrap();
    f.update(1.0, Ok(&frame)).2
}

#[test]
fn an_arrival_is_believed_only_where_the_view_is_the_target_image() {
    // At the target, and 1 cm and 0.05° from it (the accuracy floor under 1 px): believed.
    assert_eq!(arrive(true, Pose2::ORIGIN), SafetyState::Nominal);
    let near = Pose2::from_degrees(0.01, 0.005, 0.05);
    assert_eq!(arrive(true, near), SafetyState::Nominal);
    // 2.7 m away (seed 398 of the noise study): a stop that says why.
    let SafetyState::Stopped { reason } = arrive(true, Pose2::from_degrees(-2.0, 1.8, 30.0)) else {
        panic!("believed")
    };
    let StopReason::FalseArrival(wrong) = &reason else {
        panic!("{reason:?}")
    };
    assert_eq!(wrong.correspondences, 30);
    assert!(wrong.mismatch_deg > wrong.limit_deg, "{wrong:?}");
    assert!(
        reason
            .to_string()
            .contains("the view is not the target image"),
        "{reason}"
    );
    // The paper's law has no belief: its stop rule is the paper's.
    assert_eq!(
        arrive(false, Pose2::from_degrees(-2.0, 1.8, 30.0)),
        SafetyState::Nominal
    );
}

/// A law that finishes believing itself 19 cm from the target (seed 627 of the 30 %-outlier
/// study, its approaches given up) has not arrived, whatever the view: a stop that says so.
#[test]
fn an_arrival_is_believed_only_within_the_belief_limit() {
    let at = Pose2::from_degrees(0.15, 0.11, 0.02);
    let SafetyState::Stopped { reason } = arrive_believing(true, at, at) else {
        panic!("believed")
    };
    assert_eq!(reason.kind(), "short_of_target");
    assert!(reason.to_string().contains("18.60 cm"), "{reason}");
    // 4.9 cm believed, within the 5 cm limit: believed (the view decides).
    let near = Pose2::from_degrees(0.04, 0.0283, 0.0);
    assert_eq!(arrive_believing(true, near, near), SafetyState::Nominal);
}
