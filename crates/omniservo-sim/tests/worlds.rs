//! The shipped world files: the reference room's is the default room, pixel for pixel; the
//! office is as big as it says, and its taught path runs clear of every wall and box.

use omniservo::{CameraPreset, Pose2};
use omniservo_sim::World;
use omniservo_vision::{RenderedScene, Renderer, Room3};
use std::path::{Path, PathBuf};

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../worlds")
        .join(name)
}

/// The shipped office path's waypoints.
fn office_path() -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(shipped("office-path.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let (x, y) = l.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// Distance from (x, y) to the polyline through `points`.
fn to_polyline(points: &[(f64, f64)], x: f64, y: f64) -> f64 {
    let segment = |a: (f64, f64), b: (f64, f64)| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let s = (((x - a.0) * dx + (y - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (x - a.0 - s * dx).hypot(y - a.1 - s * dy)
    };
    (points.windows(2).map(|w| segment(w[0], w[1]))).fold(f64::INFINITY, f64::min)
}

#[test]
fn the_reference_world_file_renders_the_default_room() {
    let world = World::load(&shipped("reference.toml")).unwrap();
    assert_eq!(world.room, Room3::default());
    let render = |room: Room3| {
        Renderer::new(RenderedScene {
            room,
            camera: CameraPreset::Hyper.camera().into(),
            camera_height: 1.0,
        })
        .render(&Pose2::from_degrees(1.0, -7.0, 20.0))
    };
    assert_eq!(render(world.room), render(Room3::default()));
}

#[test]
fn the_office_is_big_and_its_path_is_clear() {
    let world = World::load(&shipped("office.toml")).unwrap();
    let r = &world.room;
    assert!(r.x.1 - r.x.0 >= 40.0 && r.y.1 - r.y.0 >= 30.0);
    let points = office_path();
    let mut length = 0.0;
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        length += d;
        for k in 0..=(d / 0.05) as usize {
            let s = k as f64 * 0.05 / d;
            let (x, y) = (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
            assert!(
                r.is_free(x, y, 0.6),
                "({x:.2}, {y:.2}) is within 0.6 m of a wall"
            );
        }
    }
    assert!(length >= 200.0, "{length} m");
}

#[test]
fn a_bad_world_file_is_named() {
    let path = Path::new("w.toml");
    let err = World::from_toml("version = 1\nheight = 3.0\n", path).unwrap_err();
    assert!(
        err.to_string().starts_with("world file 'w.toml': "),
        "{err}"
    );
    let text = "version = 2\nheight = 3.0\n[bounds]\nx = [0.0, 5.0]\ny = [0.0, 5.0]\n";
    let err = World::from_toml(text, path).unwrap_err().to_string();
    assert!(err.contains("version 2"), "{err}");
    let err = World::load(Path::new("/nonexistent/w.toml")).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/w.toml"));
}

#[test]
fn starts_near_the_office_path_are_within_a_metre_clear_and_fixed_by_the_seed() {
    use omniservo::route::TaughtPath;
    use omniservo_sim::repeat_starts::{near_starts, NearStartError, NearStarts};
    let world = World::load(&shipped("office.toml")).unwrap();
    let points = office_path();
    // The polyline sampled every 5 cm, headed along each segment.
    let mut poses = Vec::new();
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let n = (dx.hypot(dy) / 0.05) as usize;
        poses.extend((0..n).map(|k| {
            let s = k as f64 / n as f64;
            Pose2::new(a.0 + s * dx, a.1 + s * dy, dy.atan2(dx))
        }));
    }
    let path = TaughtPath::new(&poses).unwrap();
    let how = NearStarts::default();
    let starts = near_starts(&path, &world, 50, how, 7).unwrap();
    assert_eq!(starts.len(), 50);
    for s in &starts {
        let p = s.pose;
        assert!(to_polyline(&points, p.x, p.y) <= 1.0 + 0.05, "{p:?}");
        assert!(world.room.is_free(p.x, p.y, 0.3), "{p:?}");
        assert!((0.0..=path.length() - 5.0).contains(&s.along_m));
    }
    let headings: Vec<f64> = starts.iter().map(|s| s.pose.phi.to_degrees()).collect();
    assert!(headings.iter().any(|h| *h < -120.0) && headings.iter().any(|h| *h > 120.0));
    let along = |s: &[omniservo_sim::repeat_starts::NearStart]| {
        s.iter().map(|s| s.along_m).fold(0.0, f64::max)
    };
    assert!(
        along(&starts) > path.length() / 2.0,
        "spread along the route"
    );
    assert_eq!(near_starts(&path, &world, 50, how, 7).unwrap(), starts);
    assert_ne!(near_starts(&path, &world, 50, how, 8).unwrap(), starts);
    let short = TaughtPath::new(&poses[..40]).unwrap();
    assert!(matches!(
        near_starts(&short, &world, 5, how, 7),
        Err(NearStartError::TooShort { .. })
    ));
}
