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
    let text = std::fs::read_to_string(shipped("office-path.csv")).unwrap();
    let points: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let (x, y) = l.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect();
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
