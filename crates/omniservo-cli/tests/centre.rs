//! `omniservo centre IMAGES…`: the mirror rim's centre from images. Against truths that are
//! not its own: the centre our renderer was given (moved, and through a real calibration's
//! distortion), and OpenCV's calibration of the real VMR camera; images that show no rim, or
//! not one, refused in one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

fn real(set: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/real-omni")
        .join(set);
    assert!(
        dir.is_dir(),
        "{} not found (shared/ beside the repo)",
        dir.display()
    );
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
        .collect();
    files.sort();
    files
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("omniservo-centre-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The JSON estimate of `images`.
fn centre(images: &[PathBuf]) -> serde_json::Value {
    let o = bin()
        .arg("centre")
        .arg("--json")
        .args(images)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn pair(v: &serde_json::Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

/// Two frames rendered through `camera` (extra `render` arguments).
fn rendered(name: &str, camera: &[&str]) -> Vec<PathBuf> {
    let dir = scratch(name);
    let o = bin()
        .args([
            "render",
            "--pose",
            "1,-6,20",
            "--pose",
            "-3,-9,130",
            "--samples",
            "2",
        ])
        .args(camera)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    vec![dir.join("frame_0000.png"), dir.join("frame_0001.png")]
}

/// Exit 2 and one line on stderr holding `needle`.
fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
}

/// The renderer's own centre, where it was put: the presets' (512, 384), and a camera moved
/// to (519.5, 377.25) by a calibration file.
#[test]
fn the_centre_of_rendered_images_is_the_cameras() {
    for preset in ["hyper", "para", "fisheye"] {
        let e = centre(&rendered(preset, &["--camera", preset]));
        let c = pair(&e["centre"]);
        assert!(
            (c[0] - 512.0).abs() < 0.1 && (c[1] - 384.0).abs() < 0.1,
            "{preset}: {e}"
        );
    }
    let dir = scratch("moved-camera");
    let toml = dir.join("moved.toml");
    std::fs::write(
        &toml,
        "[robot.camera.model]\nxi = 0.9\ngamma_u = 230.0\n\
         gamma_v = 230.0\nu0 = 519.5\nv0 = 377.25\nwidth = 1024\nheight = 768\n\
         min_elevation = -0.4363\nmax_elevation = 1.0472\n",
    )
    .unwrap();
    let e = centre(&rendered(
        "moved",
        &["--calibration", toml.to_str().unwrap()],
    ));
    let c = pair(&e["centre"]);
    assert!(
        (c[0] - 519.5).abs() < 0.1 && (c[1] - 377.25).abs() < 0.1,
        "{e}"
    );
}

/// The real VMR camera (10 images): the rim's centre within 2 px of OpenCV's calibrated
/// principal point (515.40, 384.74; the rim centre is 516.9, 384.4, the mirror being that far
/// off the lens axis or the calibration that far off), every image alone within a pixel of
/// the mean, and a σ of a fraction of a pixel.
#[test]
fn the_vmr_rim_centre_is_near_opencvs_principal_point() {
    let e = centre(&real("vmr-catadioptric"));
    let c = pair(&e["centre"]);
    assert!(
        (c[0] - 515.40).abs() < 2.0 && (c[1] - 384.74).abs() < 2.0,
        "{e}"
    );
    let sigma = pair(&e["sigma"]);
    assert!(sigma[0] < 0.5 && sigma[1] < 0.5, "{e}");
    let per_image = e["per_image"].as_array().unwrap();
    assert!(per_image.len() >= 8, "{e}");
    for p in per_image {
        let p = pair(p);
        assert!(
            (p[0] - c[0]).abs() < 1.0 && (p[1] - c[1]).abs() < 1.0,
            "{p:?} vs {c:?}"
        );
    }
}

/// The Mei paracatadioptric camera: one rim in every image (each within 1 px of the mean,
/// the points within 1.5 px rms of one circle). Its centre, (643.2, 521.5), is 13–16 px from
/// OpenCV's principal point (627.1, 524.9 with ξ free, 629.9, 523.4 with ξ = 1; that fit
/// leaves 1.1 px RMS and trades ξ for distortion): written in docs/cameras.md, not decided.
#[test]
fn the_mei_rim_is_one_circle_in_every_image() {
    let e = centre(&real("mei-paracatadioptric"));
    let c = pair(&e["centre"]);
    assert!(e["rms_px"].as_f64().unwrap() < 1.5, "{e}");
    assert_eq!(e["per_image"].as_array().unwrap().len(), 10, "{e}");
    for p in e["per_image"].as_array().unwrap() {
        let p = pair(p);
        assert!(
            (p[0] - c[0]).abs() < 1.0 && (p[1] - c[1]).abs() < 1.0,
            "{p:?} vs {c:?}"
        );
    }
}

#[test]
fn images_without_one_rim_are_refused() {
    // The Kaidan camera: a dark mount ring with a lit lens barrel beyond it.
    let o = bin()
        .arg("centre")
        .args(real("kaidan-catadioptric"))
        .output()
        .unwrap();
    refused(&o, "not one circle");
    // The MiniOmni camera: the mirror fills the frame.
    let o = bin()
        .arg("centre")
        .args(&real("miniomni-catadioptric")[..2])
        .output()
        .unwrap();
    refused(&o, "no mirror rim found");
    let dir = scratch("bad");
    let gray = dir.join("gray.png");
    image::GrayImage::from_pixel(320, 240, image::Luma([128]))
        .save(&gray)
        .unwrap();
    let o = bin().arg("centre").arg(&gray).output().unwrap();
    refused(&o, "no mirror rim found");
    let small = dir.join("small.png");
    image::GrayImage::from_pixel(200, 100, image::Luma([0]))
        .save(&small)
        .unwrap();
    let o = bin().arg("centre").arg(&gray).arg(&small).output().unwrap();
    refused(&o, "mixed sizes");
    let text = dir.join("not-an-image.png");
    std::fs::write(&text, "hello").unwrap();
    let o = bin().arg("centre").arg(&text).output().unwrap();
    refused(&o, "cannot read image");
    let o = bin().arg("centre").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}
