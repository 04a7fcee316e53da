//! `omniservo sweep`: parallel runs, a summary with the accuracy floor, CSV streamed per run.

use serde_json::Value;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

#[test]
fn table1_sweep_summary_and_csv() {
    let dir = std::env::temp_dir().join(format!("omniservo-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = bin()
        .args([
            "sweep",
            "--dt",
            "0.1",
            "--json",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["summary"]["runs"], 4);
    assert_eq!(doc["summary"]["reached"], 4);
    assert!(doc["summary"]["position_error_p90_m"].as_f64().unwrap() < 0.015);
    for r in doc["runs"].as_array().unwrap() {
        // The run lasts past the switch to the bounded law, which comes before τ = 100 s.
        let (t, switch) = (
            r["duration_s"].as_f64().unwrap(),
            r["switch_time_s"].as_f64(),
        );
        assert!(switch.is_some_and(|s| s < t) && t > 100.0, "{r}");
    }
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.lines().next().unwrap().contains("position_error_m"));
    assert!(dir.join("sweep.json").exists());
    for (fig, label) in [
        ("basin", "reached, < 1 cm (4)"),
        ("errors", "fraction of runs"),
    ] {
        let svg = std::fs::read_to_string(dir.join(format!("figures/{fig}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let found = doc
            .descendants()
            .filter(|n| n.is_text())
            .any(|n| n.text().is_some_and(|t| t.trim() == label));
        assert!(found, "{fig}.svg lacks '{label}'");
        assert!(dir.join(format!("figures/{fig}.png")).exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn noisy_sweep_reports_the_floor_and_failure_reasons() {
    let o = bin()
        .args([
            "sweep",
            "--start",
            "5,-10,35",
            "--noise-px",
            "1",
            "--seeds",
            "4",
            "--dt",
            "0.1",
            "--tau",
            "60",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("4 runs"), "{text}");
    assert!(text.contains("accuracy floor:"), "{text}");
    assert!(text.contains("achieved/floor"), "{text}");
}

#[test]
fn an_interrupted_sweep_keeps_the_runs_that_finished() {
    let dir = std::env::temp_dir().join(format!("omniservo-sweep-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut child = bin()
        .args([
            "sweep",
            "--starts",
            "grid",
            "--seeds",
            "50",
            "--out",
            dir.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let csv = dir.join("sweep.csv");
    let deadline = Instant::now() + Duration::from_secs(120);
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 4 {
        assert!(Instant::now() < deadline, "no rows streamed");
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    let _ = child.wait();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let width = reader.headers().unwrap().len();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert!(rows.len() >= 3 && rows.len() < 5250, "{} rows", rows.len());
    // Every record but possibly the last (cut by the kill) is complete and parses.
    for r in &rows[..rows.len() - 1] {
        assert_eq!(r.len(), width, "{r:?}");
        assert!(r[7].parse::<f64>().is_ok(), "{r:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_sweep_input_exits_2() {
    for args in [
        vec!["sweep", "--seeds", "0"],
        vec!["sweep", "--starts", "moon"],
        vec!["sweep", "--outliers", "1.5"],
    ] {
        let o = bin().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}
