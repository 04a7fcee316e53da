//! The route directory: written and read back unchanged; a route of another version, a
//! damaged CSV, a key image of the wrong size, a missing file and legs that do not join
//! are each refused naming the file.

use image::GrayImage;
use nalgebra::Point2;
use omniservo::{CameraPreset, Pose2};
use omniservo_calib::CameraConfig;
use omniservo_route::{KeyImage, Leg, LegFeature, Route, RouteFile, RouteFileError, ROUTE_VERSION};
use std::path::PathBuf;

fn route() -> Route {
    let camera = CameraConfig::preset(CameraPreset::Hyper);
    let (w, h) = camera.camera().size();
    let poses = [Pose2::new(0.0, 0.0, 0.0), Pose2::new(0.0, 1.0, 0.1)];
    let key_images = (0..2u8)
        .map(|k| GrayImage::from_pixel(w, h, image::Luma([40 + k])))
        .collect();
    let feature = |k: f64| LegFeature {
        from: Point2::new(300.0 + k, 200.25),
        to: Point2::new(310.5 + k, 190.0 / 3.0),
    };
    Route {
        file: RouteFile {
            version: ROUTE_VERSION,
            camera,
            source: "reference".into(),
            period_s: 0.1,
            speed: 0.5,
            length_m: 1.0,
            turns: 0,
            key_rule: "test".into(),
            key_images: poses
                .iter()
                .enumerate()
                .map(|(k, p)| KeyImage {
                    index: k,
                    image: format!("key_{k:03}.png"),
                    pose: *p,
                    distance_m: k as f64,
                    t: 2.0 * k as f64,
                })
                .collect(),
            legs: vec![Leg {
                from: 0,
                to: 1,
                scale_m: 1.0,
                features_file: "leg_000.csv".into(),
                features: 3,
            }],
        },
        key_images,
        legs: vec![(0..3).map(|k| feature(f64::from(k) * 0.1)).collect()],
        odometry: (0..=10)
            .map(|k| {
                (
                    0.2 * k as f64,
                    Pose2::new(0.0, 0.1 * k as f64, 0.01 * k as f64),
                )
            })
            .collect(),
        taught: None,
    }
}

fn saved(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "omniservo-route-files-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    route().save(&dir).unwrap();
    dir
}

fn message(dir: &std::path::Path) -> String {
    Route::load(dir).unwrap_err().to_string()
}

#[test]
fn a_route_reads_back_as_written() {
    let dir = saved("round");
    assert_eq!(Route::load(&dir).unwrap(), route());
}

#[test]
fn another_version_is_refused_naming_it() {
    let dir = saved("version");
    let json = dir.join("route.json");
    let text = std::fs::read_to_string(&json).unwrap();
    // An older layout: other fields, and version 0.
    let old = text
        .replacen("\"version\": 1", "\"version\": 0", 1)
        .replacen("\"legs\"", "\"segments\"", 1);
    std::fs::write(&json, old).unwrap();
    let err = Route::load(&dir).unwrap_err();
    assert!(
        matches!(err, RouteFileError::Version { found: 0, .. }),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("version 0: this build reads routes of version 1"),
        "{err}"
    );
}

#[test]
fn damaged_files_are_named() {
    let dir = saved("csv");
    std::fs::write(
        dir.join("leg_000.csv"),
        "id,u_from,v_from,u_to,v_to\n0,1,2,3,nan\n",
    )
    .unwrap();
    let m = message(&dir);
    assert!(m.contains("leg_000.csv") && m.contains("line 2"), "{m}");
    let dir = saved("header");
    std::fs::write(dir.join("odometry.csv"), "t,x,y\n0,0,0\n").unwrap();
    assert!(message(&dir).contains("odometry.csv"));
    let dir = saved("size");
    GrayImage::new(64, 48)
        .save(dir.join("key_001.png"))
        .unwrap();
    let m = message(&dir);
    assert!(m.contains("key_001.png") && m.contains("(64, 48)"), "{m}");
    let dir = saved("missing");
    std::fs::remove_file(dir.join("key_000.png")).unwrap();
    assert!(message(&dir).contains("key_000.png"));
    let dir = saved("legs");
    let json = dir.join("route.json");
    let text = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, text.replacen("\"to\": 1", "\"to\": 0", 1)).unwrap();
    assert!(message(&dir).contains("legs must join"));
    let m = message(&std::env::temp_dir().join("omniservo-no-such-route"));
    assert!(m.contains("route.json"), "{m}");
}
