//! The robust law's localizer against exact geometry: it starts from the tensor of the first
//! frame, finds the pose from the bearings, and shrugs off persistent wrong correspondences.

mod common;

use common::{random_points, rng, triplets};
use nalgebra::Point2;
use omniservo::control::NoTensor;
use omniservo::control::{Localizer, LocalizerParams, Observation};
use omniservo::{Bearing, BearingTriplet, Pose2, Tensor1D, Velocity};
use rand::Rng;

/// Starts after a 1 m straight pre-motion from `initial`.
fn started(points: &[Point2<f64>], initial: &Pose2) -> (Localizer, Pose2) {
    let first = Pose2::new(
        initial.x - initial.phi.sin(),
        initial.y + initial.phi.cos(),
        initial.phi,
    );
    let trip = triplets(initial, &first, points);
    let tensor = Tensor1D::from_poses(initial, &first);
    let frame = Observation {
        tensor: Ok(tensor.normalized().unwrap()),
        raw: Some(tensor),
        triplets: &trip,
        features: &[],
        sensitivities: &[],
    };
    let odometry = Pose2::new(0.0, 1.0, 0.0);
    let l = Localizer::begin(LocalizerParams::default(), &frame, odometry).unwrap();
    (l, first)
}

#[test]
fn the_first_frame_gives_the_metric_pose() {
    let points = random_points(&mut rng(21), 30);
    let initial = Pose2::from_degrees(4.0, -12.0, 20.0);
    let (l, first) = started(&points, &initial);
    let b = l.pose_m();
    assert!(
        (b.x - first.x).abs() < 1e-6 && (b.y - first.y).abs() < 1e-6,
        "{b:?}"
    );
    assert!((b.phi - first.phi).abs() < 1e-6);
    let i = l.initial_m();
    assert!(
        (i.x - initial.x).abs() < 1e-6 && (i.y - initial.y).abs() < 1e-6,
        "{i:?}"
    );
}

#[test]
fn persistent_wrong_correspondences_do_not_move_the_belief() {
    let mut rng = rng(22);
    let points = random_points(&mut rng, 30);
    let initial = Pose2::from_degrees(-3.0, -9.0, -15.0);
    let (mut l, first) = started(&points, &initial);
    // Twelve wrong correspondences for good: a real feature's current bearing with unrelated
    // initial and target bearings, as from a matcher that paired the wrong features.
    let wrong: Vec<(usize, Bearing, Bearing)> = (0..12)
        .map(|_| {
            (
                rng.random_range(0..points.len()),
                Bearing::new(rng.random_range(-3.1..3.1)),
                Bearing::new(rng.random_range(-3.1..3.1)),
            )
        })
        .collect();
    for _ in 0..200 {
        let mut trip = triplets(&initial, &first, &points);
        let seen: Vec<_> = trip.iter().map(|t| t.current).collect();
        trip.extend(
            wrong
                .iter()
                .map(|&(i, u, w)| BearingTriplet::new(u, seen[i], w)),
        );
        let frame = Observation {
            tensor: Err(&NoTensor::NotAsked),
            raw: None,
            triplets: &trip,
            features: &[],
            sensitivities: &[],
        };
        l.update(&frame, Velocity::ZERO, 0.05).unwrap();
    }
    let b = l.pose_m();
    let err = (b.position() - first.position()).norm();
    assert!(err < 1e-3, "belief {b:?} vs {first:?}: {err} m");
}

/// The first geometry must agree with the straight motion that led to it: the same exact
/// frame cannot start the localizer after a motion sideways or a turn.
#[test]
fn a_geometry_against_the_motion_driven_cannot_start_it() {
    let points = random_points(&mut rng(23), 30);
    let initial = Pose2::from_degrees(4.0, -12.0, 20.0);
    let first = Pose2::new(
        initial.x - initial.phi.sin(),
        initial.y + initial.phi.cos(),
        initial.phi,
    );
    let trip = triplets(&initial, &first, &points);
    let tensor = Tensor1D::from_poses(&initial, &first);
    let frame = Observation {
        tensor: Ok(tensor.normalized().unwrap()),
        raw: Some(tensor),
        triplets: &trip,
        features: &[],
        sensitivities: &[],
    };
    let begin = |odometry| Localizer::begin(LocalizerParams::default(), &frame, odometry);
    assert!(begin(Pose2::new(0.0, 1.0, 0.0)).is_ok());
    assert!(begin(Pose2::new(1.0, 0.0, 0.0)).is_err(), "sideways");
    assert!(begin(Pose2::new(0.0, 1.0, 0.6)).is_err(), "turned");
}

#[test]
fn a_frame_without_a_tensor_cannot_start_it() {
    let frame = Observation {
        tensor: Err(&NoTensor::Tensor(omniservo::TensorError::Degenerate {
            ratio: 0.0,
        })),
        raw: None,
        triplets: &[],
        features: &[],
        sensitivities: &[],
    };
    let e = Localizer::begin(
        LocalizerParams::default(),
        &frame,
        Pose2::new(0.0, 1.0, 0.0),
    );
    let e = e.unwrap_err();
    assert!(
        matches!(
            e,
            omniservo::control::LocalizeError::NoInitialTensor(Some(_))
        ),
        "{e}"
    );
    assert!(e.to_string().contains("degenerate"), "{e}");
}

/// A correspondence left out while it was wrong (here: its feature mistracked for two
/// seconds) comes back once it is right again; a wrong one for good stays out.
#[test]
fn a_correspondence_wrong_for_a_while_comes_back() {
    let mut rng = rng(23);
    let points = random_points(&mut rng, 30);
    let initial = Pose2::from_degrees(2.0, -10.0, 10.0);
    let (mut l, first) = started(&points, &initial);
    let clean = triplets(&initial, &first, &points);
    // Right in the initial and target images, the current image's track on another feature.
    let q = Point2::new(-4.0, 3.0);
    let bad = BearingTriplet::new(
        Bearing::of_point(&initial, &q),
        clean[3].current,
        Bearing::of_point(&Pose2::ORIGIN, &q),
    );
    let frame = |glitch: bool| {
        let mut trip = clean.clone();
        if glitch {
            trip[0].current = Bearing::new(trip[0].current.radians() + 0.2);
        }
        trip.push(bad);
        trip
    };
    let step = |l: &mut Localizer, trip: &[BearingTriplet]| {
        let frame = Observation {
            tensor: Err(&NoTensor::NotAsked),
            raw: None,
            triplets: trip,
            features: &[],
            sensitivities: &[],
        };
        l.update(&frame, Velocity::ZERO, 0.05).unwrap();
    };
    for _ in 0..40 {
        step(&mut l, &frame(true));
    }
    let glitched = frame(true)[0];
    assert!(!l.is_trusted(None, &glitched), "left in while mistracked");
    assert!(!l.is_trusted(None, &bad), "a wrong correspondence is used");
    for _ in 0..100 {
        step(&mut l, &frame(false));
    }
    assert!(l.is_trusted(None, &clean[0]), "never came back");
    assert!(
        !l.is_trusted(None, &bad),
        "a wrong correspondence came back"
    );
}

/// A pose from a handful of bearings is not believed: from four (one of them off by 3°, as
/// from a slipped track) the frame is a miss and the prediction stands; five exact ones
/// move the belief toward where the robot is.
#[test]
fn a_frame_of_too_few_bearings_is_a_miss() {
    let points = random_points(&mut rng(23), 30);
    let initial = Pose2::from_degrees(2.0, -10.0, 10.0);
    let (start, first) = started(&points, &initial);
    // Pushed 5 cm sideways, no command: only the frames can tell.
    let pushed = Pose2::new(first.x + 0.05, first.y, first.phi);
    let trip = triplets(&initial, &pushed, &points);
    let frame = |triplets| Observation {
        tensor: Err(&NoTensor::NotAsked),
        raw: None,
        triplets,
        features: &[],
        sensitivities: &[],
    };
    let mut four = trip[..4].to_vec();
    four[0] = BearingTriplet::new(
        four[0].initial,
        four[0].current.turned(0.05),
        four[0].target,
    );
    let mut l = start.clone();
    assert!(l.update(&frame(&four), Velocity::ZERO, 0.05).is_err());
    assert_eq!(l.pose_m(), start.pose_m());
    let mut l = start.clone();
    l.update(&frame(&trip[..5]), Velocity::ZERO, 0.05).unwrap();
    let off = |l: &Localizer| (l.pose_m().position() - pushed.position()).norm();
    assert!(off(&l) < off(&start) - 1e-3, "{} m", off(&l));
}
