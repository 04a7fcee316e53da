use super::*;
use crate::bearing::BearingTriplet;
use crate::robot::Unicycle;
use crate::tensor::Tensor1D;
use nalgebra::Point2;

/// Features on the walls of a 24 × 20 m room around the target, off the axes.
fn room() -> Vec<Point2<f64>> {
    let mut points = Vec::new();
    for k in 0..12 {
        let s = -11.0 + 2.0 * k as f64 + 0.37;
        points.extend([
            Point2::new(s, 9.6),
            Point2::new(s, -14.4),
            Point2::new(11.7, s * 0.9 - 2.0),
            Point2::new(-12.1, s * 0.9 - 2.0),
        ]);
    }
    points
}

fn frame(tensor: Tensor1D, triplets: &[BearingTriplet]) -> Observation<'_> {
    Observation {
        tensor: Ok(tensor),
        raw: Some(tensor),
        triplets,
        features: &[],
        sensitivities: &[],
    }
}

/// The law in closed loop on exact bearings and the exact tensor of eq. (3), from `start`:
/// the pose where it stops and the modes it went through.
fn run(start: Pose2) -> (Pose2, Vec<Mode>) {
    let points = room();
    let observe = |pose: &Pose2| -> (Tensor1D, Vec<BearingTriplet>) {
        let triplets = points
            .iter()
            .map(|p| BearingTriplet::of_point(&start, pose, p))
            .collect();
        (Tensor1D::from_poses(&start, pose), triplets)
    };
    let mut law = EpipolarLaw::new(EpipolarParams::default());
    law.set_premotion_m(0.1);
    let mut pose = start.compose(&Pose2::new(0.0, 0.1, 0.0));
    let (tensor, triplets) = observe(&pose);
    law.begin(&frame(tensor, &triplets)).unwrap();
    let mut modes = vec![];
    let dt = 0.05;
    for k in 0..12_000 {
        let (tensor, triplets) = observe(&pose);
        let out = law
            .update(k as f64 * dt, &frame(tensor, &triplets))
            .unwrap();
        if modes.last() != Some(&out.mode) {
            modes.push(out.mode);
        }
        if out.mode == Mode::Done {
            break;
        }
        law.applied(out.command);
        pose = Unicycle::step(&pose, out.command, dt);
    }
    (pose, modes)
}

/// Table 1's starts, one from the side and one in front of the target (translating
/// backwards) end within the 5 cm, through alignment, translation, done.
#[test]
fn the_law_reaches_the_target_from_table_1_and_beyond() {
    for (x, y, deg) in [
        (0.0, -8.0, 0.0),
        (5.0, -5.0, 45.0),
        (-3.0, -6.0, -20.0),
        (2.0, 4.0, 160.0),
    ] {
        let (end, modes) = run(Pose2::from_degrees(x, y, deg));
        assert_eq!(
            modes.last(),
            Some(&Mode::Done),
            "from ({x}, {y}, {deg}°): {modes:?}"
        );
        assert!(
            end.distance_to_origin() < 0.05 && wrap_angle(end.phi).to_degrees().abs() < 0.2,
            "from ({x}, {y}, {deg}°) to {end:?}"
        );
    }
}

/// The alignment step steers the epipoles to the target's axis: from a start off the axis
/// the target epipole's error shrinks as the robot drives.
#[test]
fn the_alignment_command_drives_the_target_epipole_to_the_axis() {
    let law = EpipolarLaw::new(EpipolarParams::default());
    for (x, y, deg) in [(5.0, -5.0, 45.0), (-4.0, -6.0, 10.0), (3.0, -9.0, -30.0)] {
        let mut pose = Pose2::from_degrees(x, y, deg);
        let error = |p: &Pose2| Side::BEHIND.errors(&Epipoles::of_pose(p));
        let before = error(&pose).0.abs();
        for _ in 0..200 {
            let (a, c) = error(&pose);
            pose = Unicycle::step(&pose, law.align(a, c), 0.05);
        }
        assert!(
            error(&pose).0.abs() < 0.5 * before,
            "from ({x}, {y}, {deg}°): {pose:?}"
        );
    }
}

/// A start beside the target picks the nearer end of its axis.
#[test]
fn the_side_is_the_nearer_end_of_the_axis() {
    let behind = Epipoles::of_pose(&Pose2::new(1.0, -3.0, 0.0));
    let front = Epipoles::of_pose(&Pose2::new(1.0, 3.0, 2.0));
    assert_eq!(Side::nearer(&behind), Side::BEHIND);
    assert_eq!(Side::nearer(&front), Side::FRONT);
}

/// Defaults validate; a gain out of range is named.
#[test]
fn bad_gains_are_named() {
    assert!(EpipolarParams::default().validate().is_ok());
    let bad = EpipolarParams {
        k_axis: 0.5,
        ..EpipolarParams::default()
    };
    assert_eq!(bad.validate().unwrap_err().name, "k_axis");
}
