//! A repeat through exact bearings of a synthetic route (an L around a corner, key images a
//! metre apart, points on the walls of a room): the robot stays on the taught path to a
//! millimetre and ends on the last key image, forwards and backwards; and a robot whose
//! features vanish stops within the fail-safe's hold.

use nalgebra::Point2;
use omniservo::route::{
    Direction, LegMap, Repeat, RepeatParams, RepeatPhase, RouteGeometry, TaughtPath,
};
use omniservo::{Bearing, Pose2, Unicycle};

/// Along +y from (0, 0) for 4 m, a left quarter turn of radius 1 m, then along −x for 3 m.
fn taught() -> Vec<Pose2> {
    let mut poses = Vec::new();
    let ds = 0.02;
    for k in 0..200 {
        poses.push(Pose2::new(0.0, ds * k as f64, 0.0));
    }
    let n = (std::f64::consts::FRAC_PI_2 / ds).round() as usize;
    for k in 0..n {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
        poses.push(Pose2::new(-1.0 + a.cos(), 4.0 + a.sin(), a));
    }
    for k in 0..=150 {
        poses.push(Pose2::new(
            -1.0 - ds * k as f64,
            5.0,
            std::f64::consts::FRAC_PI_2,
        ));
    }
    poses
}

/// Points on the walls of the room x ∈ [−6, 3], y ∈ [−2, 8], every 0.5 m.
fn walls() -> Vec<Point2<f64>> {
    let mut v = Vec::new();
    for k in 0..=18 {
        let x = -6.0 + 0.5 * k as f64;
        v.extend([Point2::new(x, -2.0), Point2::new(x, 8.0)]);
    }
    for k in 1..20 {
        let y = -2.0 + 0.5 * k as f64;
        v.extend([Point2::new(-6.0, y), Point2::new(3.0, y)]);
    }
    v
}

fn route() -> RouteGeometry {
    let poses = taught();
    let path = TaughtPath::new(&poses).unwrap();
    let keys: Vec<Pose2> = poses
        .iter()
        .step_by(50)
        .copied()
        .chain(poses.last().copied())
        .collect();
    let pts = walls();
    let maps = keys
        .windows(2)
        .map(|w| {
            let pairs: Vec<_> = (pts.iter())
                .map(|p| (Bearing::of_point(&w[0], p), Bearing::of_point(&w[1], p)))
                .collect();
            LegMap::triangulate(&w[0], &w[1], &pairs)
        })
        .collect();
    RouteGeometry::new(keys, path, maps).unwrap()
}

/// Runs a repeat at 10 Hz from `start` (the truth; the belief starts at `believed`); returns
/// the worst cross-track error of the true pose and the final pose.
fn repeat(
    direction: Direction,
    start: Pose2,
    believed: Pose2,
    blind_after: Option<f64>,
) -> (f64, Pose2, Repeat) {
    let route = route();
    let pts = walls();
    let mut rep = Repeat::new(&route, direction, believed, RepeatParams::default()).unwrap();
    let mut pose = start;
    let mut worst: f64 = 0.0;
    let mut s = 0.0;
    for k in 0..2000 {
        let t = 0.1 * k as f64;
        let seen: Vec<(usize, Bearing)> = if blind_after.is_some_and(|b| t > b) {
            Vec::new()
        } else {
            pts.iter()
                .enumerate()
                .map(|(i, p)| (i, Bearing::of_point(&pose, p)))
                .collect()
        };
        let step = rep.frame(t, &seen);
        let truth = rep.path().locate(&pose, s, 1.5);
        s = truth.s;
        if k > 20 {
            worst = worst.max(truth.cross_track.abs());
        }
        if rep.is_finished() {
            break;
        }
        pose = Unicycle::step(&pose, step.command, 0.1);
    }
    (worst, pose, rep)
}

#[test]
fn forwards_the_robot_stays_on_the_path_and_ends_on_the_last_key_image() {
    let start = taught()[0];
    let (worst, end, rep) = repeat(Direction::Forward, start, start, None);
    assert_eq!(rep.phase(), RepeatPhase::Done);
    let goal = *taught().last().unwrap();
    assert!(worst < 0.003, "cross-track {worst}");
    assert!((end.position() - goal.position()).norm() < 0.003, "{end:?}");
    assert!((end.phi - goal.phi).abs() < 1e-3, "{end:?}");
}

#[test]
fn backwards_it_turns_round_and_ends_on_the_first_key_image() {
    let start = *taught().last().unwrap();
    let (worst, end, rep) = repeat(Direction::Reverse, start, start, None);
    assert_eq!(rep.phase(), RepeatPhase::Done);
    assert!(worst < 0.01, "cross-track {worst}");
    assert!(
        end.position().coords.norm() < 0.003 && end.phi.abs() < 1e-3,
        "{end:?}"
    );
}

#[test]
fn a_start_believed_off_is_corrected_by_the_first_frame() {
    let start = Pose2::from_degrees(0.05, 0.1, 3.0);
    let (worst, end, rep) = repeat(Direction::Forward, start, taught()[0], None);
    assert_eq!(rep.phase(), RepeatPhase::Done);
    assert!(worst < 0.05, "{worst}");
    let goal = *taught().last().unwrap();
    assert!((end.position() - goal.position()).norm() < 0.003, "{end:?}");
}

#[test]
fn a_robot_that_sees_nothing_stops_within_the_hold() {
    let start = taught()[0];
    let (_, end, rep) = repeat(Direction::Forward, start, start, Some(2.0));
    assert_eq!(rep.phase(), RepeatPhase::Stopped);
    // Two seconds at 0.5 m/s, then the one-second hold: about 1.5 m, never the route.
    assert!(end.y < 1.7, "{end:?}");
}

/// Joined 12 cm beside the path 0.3 m before the end, the robot arrives beside it, backs up
/// along the path and approaches again: it ends on the last key image, not 12 cm off.
#[test]
fn arriving_beside_the_end_it_backs_up_and_approaches_again() {
    let route = route();
    let pts = walls();
    let goal = *taught().last().unwrap();
    let mut pose = Pose2::new(goal.x + 0.3, goal.y + 0.12, goal.phi);
    let mut rep = Repeat::new(&route, Direction::Forward, pose, RepeatParams::default()).unwrap();
    rep.join(pose, rep.leg_of(&pose));
    let mut phases = Vec::new();
    for k in 0..3000 {
        let seen: Vec<(usize, Bearing)> = (pts.iter().enumerate())
            .map(|(i, p)| (i, Bearing::of_point(&pose, p)))
            .collect();
        let step = rep.frame(0.1 * k as f64, &seen);
        if phases.last() != Some(&step.phase) {
            phases.push(step.phase);
        }
        if rep.is_finished() {
            break;
        }
        pose = Unicycle::step(&pose, step.command, 0.1);
    }
    assert_eq!(rep.phase(), RepeatPhase::Done, "{phases:?}");
    assert!(phases.contains(&RepeatPhase::Reapproaching), "{phases:?}");
    assert!(
        (pose.position() - goal.position()).norm() < 0.01,
        "{pose:?}"
    );
}

/// Aligning on the last key image, a turn that carried the heading across it ends there: the
/// least turn rate (1 mrad a period) cannot step back and forth over the ±0.5 mrad tolerance
/// for ever.
#[test]
fn a_turn_across_the_last_heading_ends_the_alignment() {
    let route = route();
    let pts = walls();
    let goal = *taught().last().unwrap();
    let at = |dphi: f64| Pose2::new(goal.x, goal.y, goal.phi + dphi);
    let mut rep = Repeat::new(
        &route,
        Direction::Forward,
        at(0.0008),
        RepeatParams::default(),
    )
    .unwrap();
    rep.join(at(0.0008), rep.leg_of(&at(0.0008)));
    let see = |pose: &Pose2| -> Vec<(usize, Bearing)> {
        (pts.iter().enumerate())
            .map(|(i, p)| (i, Bearing::of_point(pose, p)))
            .collect()
    };
    let first = rep.frame(0.0, &see(&at(0.0008)));
    assert_eq!(first.phase, RepeatPhase::Aligning, "{first:?}");
    assert!(first.command.omega < 0.0, "{first:?}");
    // The base overshot to the other side, outside the tolerance: done, not back again.
    let second = rep.frame(0.1, &see(&at(-0.0008)));
    assert_eq!(second.phase, RepeatPhase::Done, "{second:?}");
    assert_eq!(second.command, omniservo::Velocity::ZERO);
}
