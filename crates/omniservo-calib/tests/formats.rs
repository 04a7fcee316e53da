//! The readers through the library's API, on the files the tools themselves wrote
//! (`../shared/data/calibrations/`, beside the repository): each format found from its
//! content, each model's numbers where the file put them, the same camera from a path and
//! from the text, and one typed error naming the file and the key for what is not a camera.

use nalgebra::Point2;
use omniservo::{Camera, CameraModel};
use omniservo_calib::{from_str, load, load_named, Format};
use std::path::PathBuf;

/// A file of `../shared/data/calibrations/`: there in CI (a failure if not), skipped elsewhere.
fn shared(file: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/calibrations")
        .join(file);
    assert!(
        path.exists() || std::env::var_os("CI").is_none(),
        "CI must have {}",
        path.display()
    );
    path
}

fn tmp(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("omniservo-calib-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn every_tools_file_reads_as_its_format_and_model() {
    let cases = [
        (
            "opencv-omnidir/vmr_omnidir.yml",
            Format::OpenCvYaml,
            (1024, 768),
        ),
        (
            "opencv-omnidir/vmr_omnidir.xml",
            Format::OpenCvXml,
            (1024, 768),
        ),
        (
            "kalibr/kalibr-wiki-omni-radtan-camchain.yaml",
            Format::Kalibr,
            (752, 480),
        ),
        ("basalt/t265_kb4_calib.json", Format::Basalt, (848, 800)),
        ("basalt/euroc_ds_calib.json", Format::Basalt, (752, 480)),
        ("ocamcalib/calib_results.txt", Format::OcamCalib, (748, 480)),
    ];
    for (file, format, size) in cases {
        let path = shared(file);
        if !path.exists() {
            eprintln!("skipped: {} is not beside the repository", path.display());
            return;
        }
        let c = load_named(&path, None).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(c.format, format, "{file}");
        assert_eq!(c.camera.size(), size, "{file}");
        // The text alone gives the same camera as the path.
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(from_str(&text, None).unwrap().camera, c.camera, "{file}");
        assert_eq!(load(&path).unwrap(), c.camera, "{file}");
        // Pixel → ray → pixel round trip at a pixel between the centre and the rim.
        let (w, h) = size;
        let p = Point2::new(f64::from(w) * 0.5 + 80.0, f64::from(h) * 0.5 + 50.0);
        let ray = c
            .camera
            .unproject(&p)
            .unwrap_or_else(|| panic!("{file}: no ray"));
        let back = c.camera.project(&ray).unwrap();
        assert!((back - p).norm() < 1e-6, "{file}: {p} → {back}");
    }
}

#[test]
fn kalibr_reads_its_numbers_in_its_order_and_picks_a_camera_by_name() {
    let path = shared("kalibr/kalibr-wiki-omni-radtan-camchain.yaml");
    if !path.exists() {
        return;
    }
    let first = load_named(&path, None).unwrap();
    let second = load_named(&path, Some("cam1")).unwrap();
    assert_eq!(first.name.as_deref(), Some("cam0"));
    let (Camera::Unified(a), Camera::Unified(b)) = (&first.camera, &second.camera) else {
        panic!("omni + radtan is the unified model")
    };
    // intrinsics [ξ fu fv pu pv], distortion [k1 k2 r1 r2], as the file writes them.
    assert_eq!(
        (a.xi, a.gamma_u, a.u0),
        (0.671111239995445, 770.7765589675081, 362.1635863019238)
    );
    assert_eq!(a.distortion.k1, -0.3524047797899213);
    assert_eq!(b.xi, 0.7476616047651173);
    let e = load_named(&path, Some("cam7")).unwrap_err();
    assert!(e.to_string().contains("cam7"), "{e}");
}

#[test]
fn an_empty_file_is_not_a_camera() {
    for text in ["", "  \n\t\n"] {
        let path = tmp("empty.yml", text);
        let e = load(&path).unwrap_err();
        assert_eq!(e.file, path);
        assert_eq!(e.key, "file");
        assert!(e.what.contains("empty"), "{e}");
        assert!(from_str(text, None).is_err());
    }
}

#[test]
fn what_is_not_a_camera_is_refused_naming_the_key() {
    let cases = [
        // A Kalibr model this crate does not read.
        ("cam0:\n  camera_model: fisheye62\n  distortion_model: none\n  intrinsics: [1, 2, 3, 4]\n  resolution: [640, 480]\n", "fisheye62"),
        // OpenCV's camera matrix without ξ: a pinhole calibration, not cv::omnidir.
        ("%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [500., 0., 320., 0., 500., 240., 0., 0., 1.]\ndistortion_coefficients: !!opencv-matrix\n  rows: 1\n  cols: 4\n  dt: d\n  data: [0., 0., 0., 0.]\nimage_width: 640\nimage_height: 480\n", "xi"),
        // Basalt JSON with a model outside the list.
        ("{\"value0\": {\"intrinsics\": [{\"camera_type\": \"pinhole\", \"intrinsics\": {}}], \"resolution\": [[640, 480]]}}", "pinhole"),
        // Our TOML with a camera model short of a parameter, and one that cannot be.
        ("[robot.camera.model]\ngamma_u = 300.0\n", "missing field `xi`"),
        (
            "[robot.camera.model]\nxi = 0.9\ngamma_u = -3.0\ngamma_v = 230.0\nu0 = 512.0\nv0 = 384.0\n",
            "robot.camera.model",
        ),
        // A camera table of the layout before [robot]: where it went.
        ("[sim.camera_model]\nxi = 0.9\n", "moved to robot.camera.model"),
        ("[sim]\ncamera = \"para\"\n", "moved to robot.camera.preset"),
    ];
    for (text, says) in cases {
        let path = tmp("bad", text);
        let e = load(&path).unwrap_err();
        let line = e.to_string();
        assert!(line.contains(&*path.to_string_lossy()), "{line}");
        assert!(line.contains(says), "{says}: {line}");
        assert!(!line.contains('\n'), "one line: {line}");
    }
}

#[test]
fn our_toml_is_the_camera_a_configuration_runs() {
    let preset = from_str("[robot.camera]\npreset = \"fisheye\"\n", None).unwrap();
    assert_eq!(preset.format, Format::Toml);
    assert_eq!(
        preset.camera,
        Camera::Unified(omniservo::CameraPreset::Fisheye.camera())
    );
    // Keys of the rest of a configuration are the law's and the simulator's: not read, not
    // refused.
    let config = from_str("[robot.paper]\ntau = 60.0\n\n[sim]\nnoise_px = 1.0\n", None).unwrap();
    assert_eq!(
        config.camera,
        Camera::Unified(omniservo::CameraPreset::Hyper.camera())
    );
}
