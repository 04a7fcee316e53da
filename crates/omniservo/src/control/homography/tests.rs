use super::*;
use crate::robot::Unicycle;
use crate::tensor::Tensor1D;
use nalgebra::Point2;

/// A room whose far wall (12 points) dominates its three others (4 each), off the axes.
fn room() -> Vec<Point2<f64>> {
    let mut points: Vec<Point2<f64>> = (0..12)
        .map(|k| Point2::new(-11.0 + 2.0 * k as f64 + 0.37, 9.6))
        .collect();
    for k in 0..4 {
        let s = -10.0 + 5.0 * k as f64 + 0.61;
        points.extend([
            Point2::new(s, -14.4),
            Point2::new(11.7, s * 0.9 - 2.0),
            Point2::new(-12.1, s * 0.9 - 2.0),
        ]);
    }
    points
}

/// Points scattered over the floor plan: no three on a line.
fn scattered() -> Vec<Point2<f64>> {
    (0..30)
        .map(|k| {
            let a = k as f64 * 2.399_963;
            let r = 3.0 + 0.3 * k as f64;
            Point2::new(r * a.cos(), r * a.sin() - 2.0)
        })
        .collect()
}

fn frame(triplets: &[BearingTriplet]) -> Observation<'_> {
    let tensor = Tensor1D::from_poses(&Pose2::ORIGIN, &Pose2::new(0.0, 0.1, 0.0));
    Observation {
        tensor: Ok(tensor),
        raw: Some(tensor),
        triplets,
        features: &[],
        sensitivities: &[],
    }
}

/// The law in closed loop on exact bearings of `points` from `start` after a 10 cm
/// pre-motion: where it stops, the modes it went through, or the first error.
fn run(points: &[Point2<f64>], start: Pose2) -> Result<(Pose2, Vec<Mode>), ControlError> {
    let observe = |pose: &Pose2| -> Vec<BearingTriplet> {
        points
            .iter()
            .map(|p| BearingTriplet::of_point(&start, pose, p))
            .collect()
    };
    let mut law = HomographyLaw::new(HomographyParams::default());
    law.set_premotion_m(0.1);
    let mut pose = start.compose(&Pose2::new(0.0, 0.1, 0.0));
    law.begin(&frame(&observe(&pose)))?;
    let mut modes = vec![];
    let dt = 0.05;
    for k in 0..12_000 {
        let out = law.update(k as f64 * dt, &frame(&observe(&pose)))?;
        if modes.last() != Some(&out.mode) {
            modes.push(out.mode);
        }
        if out.mode == Mode::Done {
            break;
        }
        law.applied(out.command);
        pose = Unicycle::step(&pose, out.command, dt);
    }
    Ok((pose, modes))
}

/// Table 1's starts and two more, one behind the target facing away, end within a few
/// millimetres through turn, drive, turn, done: the far wall's homography alone steers.
#[test]
fn the_law_reaches_the_target_on_the_dominant_plane() {
    for (x, y, deg) in [
        (0.0, -8.0, 0.0),
        (5.0, -5.0, 45.0),
        (-3.0, -6.0, -20.0),
        (2.0, 4.0, 160.0),
    ] {
        let (end, modes) = run(&room(), Pose2::from_degrees(x, y, deg)).unwrap();
        assert_eq!(
            modes.last(),
            Some(&Mode::Done),
            "({x}, {y}, {deg}°): {modes:?}"
        );
        assert!(modes.contains(&Mode::Drive) && modes.contains(&Mode::Rotate));
        let err = end.distance_to_origin();
        assert!(err < 0.005, "({x}, {y}, {deg}°) ended {err} m off: {end:?}");
        assert!(wrap_angle(end.phi).abs() < 0.1_f64.to_radians(), "{end:?}");
    }
}

/// Without a dominant plane the law refuses to start, naming the cause: no five
/// points of a scattered scene lie on one line.
#[test]
fn a_scene_without_a_plane_is_refused() {
    let err = run(&scattered(), Pose2::from_degrees(0.0, -8.0, 0.0)).unwrap_err();
    assert!(
        matches!(err, ControlError::NoPlane { found, need: 5 } if found < 5),
        "{err:?}"
    );
    assert_eq!(err.kind(), "no_plane");
}

/// The homography's pose is the camera's, from anywhere the plane is seen (the law's
/// steering rests on it): the plane found at the start, carried to the target's frame.
#[test]
fn each_frame_s_pose_is_the_camera_s() {
    let points = room();
    let start = Pose2::from_degrees(5.0, -5.0, 45.0);
    let after = start.compose(&Pose2::new(0.0, 1.0, 0.0));
    let mut law = HomographyLaw::new(HomographyParams::default());
    law.set_premotion_m(1.0);
    let seen = |pose: &Pose2| -> Vec<BearingTriplet> {
        points
            .iter()
            .map(|p| BearingTriplet::of_point(&start, pose, p))
            .collect()
    };
    law.begin(&frame(&seen(&after))).unwrap();
    let track = law.track.as_ref().unwrap();
    assert_eq!(track.keys.len(), 12);
    let far_wall = nalgebra::Vector2::new(0.0, 1.0 / 9.6);
    assert!(
        (track.plane.g - far_wall).norm() < 1e-9,
        "{:?}",
        track.plane
    );
    for pose in [
        Pose2::new(1.0, -2.0, 0.3),
        Pose2::new(-4.0, 3.0, -2.0),
        Pose2::ORIGIN,
    ] {
        let (got, points) = law.locate(&frame(&seen(&pose))).unwrap();
        assert_eq!(points, 12);
        assert!(
            (got.position() - pose.position()).norm() < 1e-8,
            "{got:?} for {pose:?}"
        );
        assert!(wrap_angle(got.phi - pose.phi).abs() < 1e-9);
    }
}
