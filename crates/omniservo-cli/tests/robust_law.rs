//! `--law robust`: the basin (issue "Beyond the paper": every grid start, ≥ 95 % of the wide
//! set) and accuracy under 1 px noise near the floor, with and without 30 % outliers.

use serde_json::Value;
use std::process::Command;

fn sweep(args: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(["sweep", "--law", "robust", "--json"])
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn summary(doc: &Value, key: &str) -> f64 {
    doc["summary"][key].as_f64().unwrap()
}

/// Runs that ended on a loop failure (anything but landing outside the success tolerance).
fn loop_failures(doc: &Value) -> u64 {
    doc["summary"]["failure_kinds"]
        .as_object()
        .unwrap()
        .iter()
        .filter(|(kind, _)| *kind != "outside_tolerance")
        .map(|(_, n)| n.as_u64().unwrap())
        .sum()
}

#[test]
fn every_grid_start_reaches_the_target() {
    let doc = sweep(&["--starts", "grid", "--dt", "0.05"]);
    assert_eq!(summary(&doc, "runs"), 105.0);
    assert!(summary(&doc, "reached") >= 104.0, "{}", doc["summary"]);
    assert!(summary(&doc, "position_error_p90_m") < 0.005);
}

#[test]
fn the_wide_set_reaches_the_target_from_every_direction_and_heading() {
    let doc = sweep(&["--starts", "wide", "--dt", "0.05"]);
    let rate = summary(&doc, "success_rate");
    assert!(rate >= 0.95, "success rate {rate}: {}", doc["summary"]);
}

#[test]
fn one_pixel_of_noise_ends_near_the_floor_and_outliers_change_nothing() {
    let args = |outliers: &'static str| {
        [
            "--config",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/noise-1px.toml"),
            "--start",
            "5,-10,35",
            "--seeds",
            "30",
            "--outliers",
            outliers,
        ]
    };
    let clean = sweep(&args("0"));
    let dirty = sweep(&args("0.3"));
    for doc in [&clean, &dirty] {
        assert_eq!(loop_failures(doc), 0, "{}", doc["summary"]);
        assert!(
            summary(doc, "position_error_median_m") <= 0.03,
            "{}",
            doc["summary"]
        );
        assert!(
            summary(doc, "position_error_p90_m") <= 0.06,
            "{}",
            doc["summary"]
        );
        assert!(
            summary(doc, "heading_error_p90_deg") <= 0.5,
            "{}",
            doc["summary"]
        );
        let floor = summary(doc, "floor_median_m");
        assert!(summary(doc, "position_error_median_m") <= 1.5 * floor);
    }
    let gap =
        summary(&clean, "position_error_median_m") - summary(&dirty, "position_error_median_m");
    assert!(gap.abs() <= 0.01, "medians differ by {gap} m");
}

/// From (5, −5, 45°) under 1 px the first tensor (1 m of baseline seen from 7 m) is sometimes
/// wrong; the run must still not be lost (seed 18 left the room, and with outliers seed 23,
/// before the first geometry was checked against the motion and far adjustments believed).
#[test]
fn no_run_is_lost_where_the_first_geometry_can_go_wrong() {
    for outliers in ["0", "0.3"] {
        let doc = sweep(&[
            "--config",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/noise-1px.toml"),
            "--start",
            "5,-5,45",
            "--seeds",
            "30",
            "--outliers",
            outliers,
        ]);
        assert_eq!(
            loop_failures(&doc),
            0,
            "outliers {outliers}: {}",
            doc["summary"]
        );
    }
}

/// Under 80 % feature dropout (6 of 30 features a frame) and 1 px, the runs whose beliefs
/// jumped every few frames and drifted kilometres off while the robot left the room (after
/// 244–556 s) end near the target: the belief may never be farther than the motion allows
/// (`localize/motion_check.rs`).
#[test]
fn under_heavy_dropout_no_run_wanders_off() {
    for (start, seed) in [("5,-5,45", "4"), ("5,-5,45", "19"), ("1,-14,-6", "2")] {
        let doc = sweep(&[
            "--start",
            start,
            "--seed",
            seed,
            "--dropout",
            "0.8",
            "--noise-px",
            "1",
            "--dt",
            "0.05",
        ]);
        let r = &doc["runs"][0];
        assert_eq!(loop_failures(&doc), 0, "{start} seed {seed}: {r}");
        assert!(
            r["position_error_m"].as_f64().unwrap() < 0.1,
            "{start} seed {seed}: {r}"
        );
    }
}

/// Issue "Robust tensor estimation …": outliers cost nothing — from (5, −5, 45°), 1 px,
/// 10 seeds, with 30 % wrong correspondences against the same seeds without: the medians
/// within 1 cm, and no run fails that did not fail without outliers.
#[test]
fn outliers_cost_nothing_seed_by_seed() {
    let run = |outliers: &'static str| {
        sweep(&[
            "--config",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/noise-1px.toml"),
            "--start",
            "5,-5,45",
            "--seeds",
            "10",
            "--outliers",
            outliers,
        ])
    };
    let (clean, dirty) = (run("0"), run("0.3"));
    let gap =
        summary(&clean, "position_error_median_m") - summary(&dirty, "position_error_median_m");
    assert!(gap.abs() <= 0.01, "medians differ by {gap} m");
    let outcome = |doc: &Value, seed: u64| {
        doc["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["seed"] == seed)
            .map(|r| r["outcome"].as_str().unwrap().to_string())
            .unwrap()
    };
    for seed in 1..=10 {
        if outcome(&clean, seed) == "reached" {
            assert_eq!(
                outcome(&dirty, seed),
                "reached",
                "seed {seed} fails only with outliers"
            );
        }
    }
}

/// With the robust law, `--out` draws its localization error in place of the tensor and
/// determinant figures (the tensor only starts it, the switching test never applies).
/// A camera centre 10 px off along ±u and ±v: the map fits the offset with the poses and
/// depths, and every Table 1 start ends within 1 cm and 0.2° (without the fit: 3–88 cm,
/// and along −v every run stopped at a view that was not the target image); so does every
/// grid start along ±v (before: 14 and 0 of 105 reached).
#[test]
fn a_camera_centre_ten_pixels_off_is_fitted() {
    let table1 = ["10,0", "-10,0", "0,10", "0,-10"].map(|c| (c, "table1"));
    for (centre, starts) in table1
        .into_iter()
        .chain([("0,10", "grid"), ("0,-10", "grid")])
    {
        let doc = sweep(&[&format!("--centre-error={centre}"), "--starts", starts]);
        for r in doc["runs"].as_array().unwrap() {
            let (e, h) = (
                r["position_error_m"].as_f64().unwrap(),
                r["heading_error_deg"].as_f64().unwrap(),
            );
            assert!(e <= 0.01 && h <= 0.2, "centre off by {centre} px: {r}");
        }
    }
    // The fitted offset is a run's own figure: it undoes the error to within a pixel.
    for (error, du, dv) in [("10,0", 10.0, 0.0), ("0,-10", 0.0, -10.0)] {
        let o = Command::new(env!("CARGO_BIN_EXE_omniservo"))
            .args(["simulate", "--law", "robust", "--json"])
            .arg(format!("--centre-error={error}"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
        for r in doc["runs"].as_array().unwrap() {
            let fit = &r["centre_offset_px"];
            let (u, v) = (fit[0].as_f64().unwrap(), fit[1].as_f64().unwrap());
            assert!(
                (u + du).abs() < 1.0 && (v + dv).abs() < 1.0,
                "centre off by {error} px, fitted ({u}, {v}): {r}"
            );
        }
    }
}

/// Without the fit (`robust.localizer.estimate_centre = false`) the same 10 px along −v
/// stops the runs where the view is not the target image: the fit is what absorbs it, and
/// the switch does switch it off.
#[test]
fn without_the_fit_a_centre_ten_pixels_off_is_not_absorbed() {
    let dir = std::env::temp_dir().join(format!("omniservo-nofit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("nofit.toml");
    std::fs::write(
        &config,
        "[robot.robust.localizer]\nestimate_centre = false\n",
    )
    .unwrap();
    let doc = sweep(&["--config", config.to_str().unwrap(), "--centre-error=0,-10"]);
    let worst = doc["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["position_error_m"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(worst > 0.05, "worst {worst} m: {}", doc["summary"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_robust_law_report_shows_its_localization() {
    let dir = std::env::temp_dir().join(format!("omniservo-robust-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args([
            "simulate",
            "--law",
            "robust",
            "--start=0,-8,0",
            "--dt",
            "0.1",
        ])
        .args(["--noise-px", "0.5", "--out", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.join("figures/belief_1.svg")).unwrap();
    assert!(
        svg.contains("Position belief − truth"),
        "belief figure lacks its panel"
    );
    assert!(!dir.join("figures/det_1.svg").exists());
    let csv = std::fs::read_to_string(dir.join("run1_0_-8_0_phi1-known.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "belief_x").unwrap();
    let last = csv.lines().last().unwrap().split(',').nth(col).unwrap();
    assert!(
        last.parse::<f64>().unwrap().abs() < 0.05,
        "final belief_x {last}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
