//! The unified model against real catadioptric images: OpenCV omnidir calibrations of the
//! OCamCalib sample sets (`../shared/data/real-omni/`), checked on their measured corners.

use nalgebra::{Point2, Rotation3, Vector3};
use omniservo::camera::{Distortion, ImageAxes};
use omniservo::{Bearing, CameraModel, UnifiedCamera};
use serde_json::Value;
use std::path::PathBuf;

fn data_dir(set: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/real-omni")
        .join(set);
    assert!(
        d.exists(),
        "real-omni data not found at {} (shared/ must sit beside the repo)",
        d.display()
    );
    d
}

struct Calibrated {
    camera: UnifiedCamera,
    views: Value,
    rms: f64,
}

fn load(set: &str) -> Calibrated {
    let c: Value = serde_json::from_str(
        &std::fs::read_to_string(data_dir(set).join("calibration.json")).unwrap(),
    )
    .unwrap();
    let f = |k: &str| c[k].as_f64().unwrap();
    let k = &c["k1k2p1p2"];
    let size = &c["image_size"];
    let camera = UnifiedCamera {
        xi: f("xi"),
        gamma_u: f("gamma1"),
        gamma_v: f("gamma2"),
        u0: f("u0"),
        v0: f("v0"),
        width: size[0].as_u64().unwrap() as u32,
        height: size[1].as_u64().unwrap() as u32,
        // A calibration board is seen all around the mirror: open the band wide.
        min_elevation: -89f64.to_radians(),
        max_elevation: 89.9f64.to_radians(),
        axes: ImageAxes::default(),
        distortion: Distortion {
            k1: k[0].as_f64().unwrap(),
            k2: k[1].as_f64().unwrap(),
            p1: k[2].as_f64().unwrap(),
            p2: k[3].as_f64().unwrap(),
        },
    };
    Calibrated {
        camera,
        views: c["extrinsics_board_to_cam"].clone(),
        rms: f("rms_px"),
    }
}

/// (measured pixel, board corner in the camera frame) of every corner of the calibrated views.
fn corners(set: &str, cal: &Calibrated) -> Vec<(Point2<f64>, Vector3<f64>)> {
    let text = std::fs::read_to_string(data_dir(set).join("corners.csv")).unwrap();
    let mut out = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let Some(view) = cal.views.get(f[0]) else {
            continue;
        };
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        let r = &view["rvec"];
        let t = &view["tvec_mm"];
        let v = |a: &Value, i: usize| a[i].as_f64().unwrap();
        let rot = Rotation3::from_scaled_axis(Vector3::new(v(r, 0), v(r, 1), v(r, 2)));
        let board = Vector3::new(num(4), num(5), num(6));
        out.push((
            Point2::new(num(2), num(3)),
            rot * board + Vector3::new(v(t, 0), v(t, 1), v(t, 2)),
        ));
    }
    out
}

fn check(set: &str) {
    let cal = load(set);
    let pts = corners(set, &cal);
    assert!(pts.len() > 300, "{set}: {} corners", pts.len());
    let (mut sq, mut n, mut worst_bearing) = (0.0, 0usize, 0.0f64);
    for (measured, p) in &pts {
        let px = cal
            .camera
            .project(p)
            .expect("a calibration corner projects");
        sq += (px - measured).norm_squared();
        n += 1;
        // The bearing through the projection centre of the measured pixel matches the
        // corner's direction to within the reprojection error.
        let b = Bearing::from_pixel(&cal.camera, measured)
            .unwrap()
            .radians();
        let radius = (measured - cal.camera.principal_point()).norm();
        let err = omniservo::geometry::wrap_angle(b - p.x.atan2(p.y)).abs() * radius;
        worst_bearing = worst_bearing.max(err);
        let back = cal.camera.unproject(&px).unwrap();
        assert!(
            (back.into_inner() - p.normalize()).norm() < 1e-9,
            "{set}: round trip"
        );
    }
    let rms = (sq / n as f64).sqrt();
    eprintln!("{set}: {n} corners, RMS {rms:.4} px (OpenCV {:.4}), worst bearing {worst_bearing:.2} px of arc", cal.rms);
    assert!(
        (rms - cal.rms).abs() < 0.02,
        "{set}: RMS {rms:.4} px vs OpenCV's {:.4}",
        cal.rms
    );
    assert!(
        worst_bearing < 6.0,
        "{set}: worst bearing error {worst_bearing:.2} px of arc"
    );
}

#[test]
fn vmr_hypercatadioptric_reprojects_as_opencv_fitted() {
    check("vmr-catadioptric");
}

#[test]
fn mei_paracatadioptric_reprojects_as_opencv_fitted() {
    check("mei-paracatadioptric");
}
