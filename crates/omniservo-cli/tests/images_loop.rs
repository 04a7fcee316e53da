//! `--measure images`: the room rendered at every control period, the initial and target
//! images matched, the features tracked — no simulator correspondence — and the paper's law
//! at 10 Hz still ends within 3 cm and 0.5° from every Table 1 start (the paper's real
//! robot: 2–3 cm); the robust law within a centimetre.

use serde_json::Value;
use std::process::Command;

fn omniservo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .unwrap()
}

/// `omniservo sweep --measure images --dt 0.1 --json` with `args`: its JSON document.
fn sweep_through_pictures(args: &[&str]) -> Value {
    let mut all = vec!["sweep", "--measure", "images", "--dt", "0.1", "--json"];
    all.extend(args);
    let o = omniservo(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn table1_starts_reach_the_target_through_pictures() {
    let doc = sweep_through_pictures(&["--starts", "table1"]);
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        let (e, h) = (
            r["position_error_m"].as_f64().unwrap(),
            r["heading_error_deg"].as_f64().unwrap(),
        );
        eprintln!(
            "({}, {}, {}°): {:.2} cm, {:.3}°",
            r["start_x"],
            r["start_y"],
            r["start_phi_deg"],
            100.0 * e,
            h
        );
        assert_eq!(r["outcome"], "reached", "{r}");
        assert!(e <= 0.03 && h <= 0.5, "{r}");
    }
}

/// A one-run sweep's run, its final position error (m) and heading error (°).
fn only_run(doc: &Value) -> (&Value, f64, f64) {
    let r = &doc["runs"][0];
    let error = |key: &str| r[key].as_f64().unwrap();
    (r, error("position_error_m"), error("heading_error_deg"))
}

/// The robust law through the same pictures, from the far turned start (0.37 cm, 0.05° when
/// written; the paper's law 1.00 cm): what a robot with a real camera gets.
#[test]
fn the_robust_law_through_pictures_ends_within_a_centimetre() {
    let doc = sweep_through_pictures(&["--start", "-5,-12,-30", "--law", "robust"]);
    let (r, e, h) = only_run(&doc);
    eprintln!("robust law, (-5, -12, -30°): {:.2} cm, {h:.3}°", 100.0 * e);
    assert_eq!(r["outcome"], "reached", "{r}");
    assert!(e <= 0.01 && h <= 0.5, "{r}");
}

/// The grid's farthest turned start, 16 m out: its first match finds too few features with
/// 300 corners and widens to 900 (`frontend/first_match.rs`); the robust law then ends within
/// 1 cm and 0.2° (0.49 cm, 0.001° when written; before the widening it stopped after 9 s
/// with "no pose fits this frame", its first pose from 5 triplets 7 m wrong).
#[test]
fn the_robust_law_through_pictures_from_16_m_away() {
    let doc = sweep_through_pictures(&["--start", "6,-15,-30", "--law", "robust"]);
    let (r, e, h) = only_run(&doc);
    eprintln!("robust law, (6, -15, -30°): {:.2} cm, {h:.3}°", 100.0 * e);
    assert_eq!(r["outcome"], "reached", "{r}");
    assert!(e <= 0.01 && h <= 0.2, "{r}");
}

/// Through Basalt's T265 fisheye (Kannala–Brandt, looking up), pictures rendered at its
/// 848×800: the robust law reaches from (5, −5, 45°) within 1.2 cm and 0.2°. Since the
/// tracker follows the pre-motion (as on the robot) it ends 1.005 cm off, believing 0.69 cm:
/// inside the law's 0.8 cm re-approach tolerance, with 25 triplets left to localize from
/// (0.14 cm with the pre-motion blind, 0.32 cm before the one run; docs/results.md). Its
/// re-approach turn loses most tracks (the walls are a thin ring at the rim): before a pose
/// needed 5 bearings and misses near the target were ridden out, 3 triplets put the belief
/// 30 cm off and the run stopped with "no pose fits this frame".
#[test]
fn the_robust_law_through_a_t265_fisheyes_pictures() {
    let t265 = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/calibrations/basalt/t265_kb4_calib.json");
    let t265 = t265.to_str().unwrap();
    let doc = sweep_through_pictures(&[
        "--start",
        "5,-5,45",
        "--law",
        "robust",
        "--calibration",
        t265,
    ]);
    let (r, e, h) = only_run(&doc);
    eprintln!(
        "robust law, T265, (5, -5, 45°): {:.2} cm, {h:.3}°",
        100.0 * e
    );
    assert_eq!(r["outcome"], "reached", "{r}");
    assert!(e <= 0.012 && h <= 0.2, "{r}");
}

/// A real camera's pictures: 2 gray levels of sensor noise in every image and the run's
/// views 20 % darker than the target image. The front end copes (normalized correlation for
/// matching, tracking within the run's own views, the current view's brightness matched to
/// the target image's before refining target positions): from the farthest Table 1 start the
/// robust law ends within 2 cm and 0.3° (0.36 cm, 0.04° when written; 5.1 cm before the
/// brightness was matched).
#[test]
fn the_robust_law_copes_with_sensor_noise_and_a_change_of_illumination() {
    let doc = sweep_through_pictures(&[
        "--start",
        "1,-14,-6",
        "--law",
        "robust",
        "--image-noise",
        "2",
        "--illumination",
        "0.8",
    ]);
    let (r, e, h) = only_run(&doc);
    eprintln!(
        "robust law, noise 2, illumination 0.8: {:.2} cm, {h:.3}°",
        100.0 * e
    );
    assert_eq!(r["outcome"], "reached", "{r}");
    assert!(e <= 0.02 && h <= 0.3, "{r}");
}

/// Appearance belongs to rendered pictures: asked of projected points it is an error.
#[test]
fn appearance_is_refused_without_images() {
    for flags in [["--image-noise", "2"], ["--illumination", "0.8"]] {
        let mut args = vec!["simulate", "--start", "0,-8,0"];
        args.extend(flags);
        let o = omniservo(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("measure = \"images\""), "{err}");
    }
    let o = omniservo(&["simulate", "--measure", "images", "--illumination", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn point_faults_are_refused_with_images() {
    for flags in [["--noise-px", "1"], ["--outliers", "0.2"]] {
        let mut args = vec!["simulate", "--start", "0,-8,0", "--measure", "images"];
        args.extend(flags);
        let o = omniservo(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("images") && err.lines().count() == 1, "{err}");
    }
}
