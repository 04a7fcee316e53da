//! `omniservo track DIR`: tracks through rendered and real catadioptric sequences, the
//! tensor per frame against the truth, and strict handling of bad folders.

use omniservo::{Pose2, Tensor1D};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-track-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A pose in the frame of `target` (x right, y forward of the target robot).
fn relative(p: &Pose2, target: &Pose2) -> Pose2 {
    let local = target.to_local(&p.position());
    Pose2::new(local.x, local.y, p.phi - target.phi)
}

#[test]
fn rendered_sequence_gives_tracks_and_the_true_tensor() {
    let frames = tmp("frames");
    let poses = [(1.0, -6.0, 20.0), (0.2, -2.0, 10.0)];
    let o = bin()
        .args([
            "render",
            "--from",
            "1,-6,20",
            "--to",
            "0.2,-2,10",
            "--frames",
            "7",
            "--samples",
            "2",
            "--out",
        ])
        .arg(&frames)
        .output()
        .unwrap();
    assert!(o.status.success());
    let out = tmp("out");
    let o = bin()
        .arg("track")
        .arg(&frames)
        .args(["--centre", "512,384", "--json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["frames"], 7);
    assert!(
        doc["tracked_to_target"].as_u64().unwrap() >= 60,
        "{}",
        doc["tracked_to_target"]
    );
    // Frame 3 against the truth: poses along the interpolated trajectory, target = last frame.
    let lerp = |s: f64| {
        let (a, b) = (poses[0], poses[1]);
        Pose2::from_degrees(
            a.0 + s * (b.0 - a.0),
            a.1 + s * (b.1 - a.1),
            a.2 + s * (b.2 - a.2),
        )
    };
    let target = lerp(1.0);
    let truth = Tensor1D::from_poses(
        &relative(&lerp(0.0), &target),
        &relative(&lerp(0.5), &target),
    )
    .normalized()
    .unwrap();
    let est = &doc["estimates"][3];
    let [xi1, xi2] = truth.outputs();
    assert!(
        (est["xi1"].as_f64().unwrap() - xi1).abs() < 0.05,
        "{est} vs {xi1}"
    );
    assert!(
        (est["xi2"].as_f64().unwrap() - xi2).abs() < 0.05,
        "{est} vs {xi2}"
    );
    let tracks = std::fs::read_to_string(out.join("tracks.csv")).unwrap();
    assert!(tracks.starts_with("frame,id,u,v\n"));
    assert!(
        std::fs::read_to_string(out.join("estimates.csv"))
            .unwrap()
            .lines()
            .count()
            == 8
    );
    let _ = std::fs::remove_dir_all(&frames);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn works_on_real_catadioptric_images() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/real-omni/vmr-catadioptric");
    assert!(dir.exists(), "{}", dir.display());
    let o = bin()
        .arg("track")
        .arg(&dir)
        .args(["--centre", "515.4,384.7", "--target", "1", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["frames"], 10);
    assert!(doc["features"].as_u64().unwrap() >= 50);
}

#[test]
fn bad_folders_name_the_file_and_exit_2() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let run = |d: &Path| {
        bin()
            .arg("track")
            .arg(d)
            .args(["--centre", "10,10"])
            .output()
            .unwrap()
    };
    let o = run(&dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 image"));
    image::GrayImage::new(100, 80)
        .save(dir.join("a.png"))
        .unwrap();
    image::GrayImage::new(100, 80)
        .save(dir.join("b.png"))
        .unwrap();
    std::fs::write(dir.join("c.png"), b"not a picture").unwrap();
    let o = run(&dir);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("c.png") && err.lines().count() == 1, "{err}");
    std::fs::remove_file(dir.join("c.png")).unwrap();
    image::GrayImage::new(90, 80)
        .save(dir.join("d.png"))
        .unwrap();
    let o = run(&dir);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("d.png") && err.contains("mixed sizes"),
        "{err}"
    );
    std::fs::write(dir.join("empty.pgm"), b"").unwrap();
    std::fs::remove_file(dir.join("d.png")).unwrap();
    let o = run(&dir);
    assert!(String::from_utf8_lossy(&o.stderr).contains("empty.pgm"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn real_images_through_their_calibration() {
    // The VMR set's cv2.omnidir calibration (calibration.json) as a TOML camera model.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/real-omni/vmr-catadioptric");
    let cal: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("calibration.json")).unwrap())
            .unwrap();
    let f = |k: &str| cal[k].as_f64().unwrap();
    let d = |i: usize| cal["k1k2p1p2"][i].as_f64().unwrap();
    let toml = format!(
        "[robot.camera.model]\nxi = {}\ngamma_u = {}\ngamma_v = {}\nu0 = {}\nv0 = {}\nwidth = 1024\nheight = 768\nmin_elevation = -1.55\nmax_elevation = 1.56\ndistortion = {{ k1 = {}, k2 = {}, p1 = {}, p2 = {} }}\n",
        f("xi"), f("gamma1"), f("gamma2"), f("u0"), f("v0"), d(0), d(1), d(2), d(3)
    );
    let cfg = tmp("vmr").with_extension("toml");
    std::fs::write(&cfg, toml).unwrap();
    let o = bin()
        .arg("track")
        .arg(&dir)
        .args(["--target", "1", "--json", "--config"])
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(doc["features"].as_u64().unwrap() >= 50);
    // Without --centre and --config there is no way to read bearings: exit 2, one line.
    let o = bin().arg("track").arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--centre"));
    let _ = std::fs::remove_file(&cfg);
}

#[test]
fn tracking_is_steadier_than_matching_every_frame() {
    // §5.2: the tensor from tracked features varies smoothly, from per-frame matches it jumps.
    let frames = tmp("steady");
    let o = bin()
        .args([
            "render",
            "--from",
            "1,-6,20",
            "--to",
            "0.6,-4,15",
            "--frames",
            "11",
        ])
        .args(["--samples", "2", "--out"])
        .arg(&frames)
        .output()
        .unwrap();
    assert!(o.status.success());
    let run = |mode: &str| -> Value {
        let o = bin()
            .arg("track")
            .arg(&frames)
            .args(["--centre", "512,384", "--json", "--features", mode])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (t, m) = (run("track"), run("match"));
    let r = |d: &Value, k: &str| d[k].as_f64().unwrap();
    eprintln!(
        "roughness ξ2: tracking {:.5}, matching {:.5}",
        r(&t, "xi2_roughness"),
        r(&m, "xi2_roughness")
    );
    assert!(r(&t, "xi2_roughness") * 5.0 < r(&m, "xi2_roughness"));
    assert!(r(&t, "xi1_roughness") * 5.0 < r(&m, "xi1_roughness"));
    let _ = std::fs::remove_dir_all(&frames);
}
