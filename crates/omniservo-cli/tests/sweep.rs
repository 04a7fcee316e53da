//! `omniservo sweep`: parallel runs, a summary with the accuracy floor, CSV streamed per run.

use serde_json::Value;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
}

/// Two studies into one folder interleaved their rows mid-line: while one writes, another is
/// refused with the folder named (exit 2), and the first's file is left as it was.
#[test]
fn a_second_sweep_into_a_folder_being_written_is_refused() {
    let dir = std::env::temp_dir().join(format!("omniservo-sweep-lock-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("sweep.csv");
    std::fs::write(&csv, "rows of a study in progress\n").unwrap();
    let held = std::fs::OpenOptions::new().write(true).open(&csv).unwrap();
    held.lock().unwrap();
    let sweep = || {
        bin()
            .args(["sweep", "--start", "5,-5,45", "--dt", "0.1", "--out"])
            .arg(&dir)
            .output()
            .unwrap()
    };
    let o = sweep();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("another sweep is writing"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap(),
        "rows of a study in progress\n"
    );
    drop(held);
    let o = sweep();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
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
    // The basin figure's legend counts what the runs say (at 10 Hz they end 0.1–1.1 cm off).
    let below_1cm = doc["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["position_error_m"].as_f64().unwrap() < 0.01)
        .count();
    assert!(below_1cm >= 3, "{below_1cm} runs below 1 cm");
    let basin = format!("reached, < 1 cm ({below_1cm})");
    for (fig, label) in [("basin", basin.as_str()), ("errors", "fraction of runs")] {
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
        vec!["sweep", "--phi1", "known,zero"],
    ] {
        let o = bin().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}

/// A sweep run as four `--shard K/N` slices and merged is the unsharded sweep: the same rows,
/// the same sweep.json to the byte, the same figures; a slice missing, given twice, or a
/// whole study given as a slice is refused with exit 2.
#[test]
fn four_shards_merged_equal_the_unsharded_study() {
    let root = std::env::temp_dir().join(format!("omniservo-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let study = [
        "sweep",
        "--starts",
        "table1",
        "--seeds",
        "3",
        "--law",
        "robust",
        "--dt",
        "0.05",
        "--noise-px",
        "0.5",
    ];
    let run = |extra: &[&str], out: &std::path::Path| {
        let o = bin()
            .args(study)
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let whole = root.join("whole");
    let summary = run(&[], &whole);
    let slices: Vec<_> = (0..4).map(|k| root.join(format!("slice{k}"))).collect();
    for (k, dir) in slices.iter().enumerate() {
        run(&["--shard", &format!("{k}/4")], dir);
    }
    let merge = |dirs: &[&std::path::PathBuf], out: &std::path::Path| {
        bin()
            .args(["sweep", "merge"])
            .args(dirs)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let merged = root.join("merged");
    let o = merge(&[&slices[2], &slices[0], &slices[3], &slices[1]], &merged);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8(o.stdout).unwrap(), summary);
    let rows = |dir: &std::path::Path| {
        let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        lines.sort();
        lines
    };
    assert_eq!(rows(&whole).len(), 13);
    assert_eq!(rows(&merged), rows(&whole));
    let read = |dir: &std::path::Path, f: &str| std::fs::read(dir.join(f)).unwrap();
    assert!(read(&merged, "sweep.json") == read(&whole, "sweep.json"));
    for f in [
        "figures/basin.svg",
        "figures/errors.svg",
        "figures/basin.png",
    ] {
        assert!(read(&merged, f) == read(&whole, f), "{f} differs");
    }
    for (dirs, why) in [
        (
            vec![&slices[0], &slices[1], &slices[2]],
            "slice 3/4 is missing",
        ),
        (
            vec![&slices[0], &slices[0], &slices[2], &slices[3]],
            "given twice",
        ),
        (vec![&whole], "whole study"),
    ] {
        let o = merge(&dirs, &root.join("bad"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(why), "{err}");
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// The failure kinds docs/cli.md lists: a run that does not reach carries one of them.
const DOCUMENTED_KINDS: [&str; 22] = [
    "images",
    "begin",
    "no_frame",
    "too_few_triplets",
    "degenerate",
    "non_finite_bearing",
    "non_finite_tensor",
    "near_zero_normalizer",
    "localize",
    "near_zero_t112",
    "non_finite_command",
    "no_epipoles",
    "no_axis_fit",
    "no_plane",
    "no_homography",
    "false_arrival",
    "short_of_target",
    "left_room",
    "non_finite_state",
    "never_done",
    "outside_tolerance",
    "requested",
];

/// Every run of the grid that does not reach says why, by a documented kind and a sentence;
/// the paper's law from (−1, −5, 10°) finishes 2 m off turned away, and says where step 2
/// began and that the target was abeam there.
#[test]
fn every_run_that_does_not_reach_carries_a_documented_kind() {
    let o = bin()
        .args(["sweep", "--starts", "grid", "--dt", "0.05", "--json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let runs = doc["runs"].as_array().unwrap();
    let failed: Vec<&Value> = runs.iter().filter(|r| r["outcome"] != "reached").collect();
    assert!(failed.len() > 50, "the paper's law misses most of the grid");
    for r in &failed {
        let kind = r["failure_kind"].as_str().unwrap();
        assert!(DOCUMENTED_KINDS.contains(&kind), "{kind}: {r}");
        assert!(!r["failure"].as_str().unwrap().is_empty(), "{r}");
    }
    for kind in doc["summary"]["failure_kinds"].as_object().unwrap().keys() {
        assert!(DOCUMENTED_KINDS.contains(&kind.as_str()), "{kind}");
    }
    let o = bin()
        .args(["simulate", "--start", "-1,-5,10", "--json"])
        .output()
        .unwrap();
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let run = &doc["runs"][0];
    assert_eq!(run["outcome"], "failed", "{run}");
    assert_eq!(run["failure_kind"], "outside_tolerance", "{run}");
    let why = run["failure"].as_str().unwrap();
    assert!(
        why.contains("step 2 began") && why.contains("abeam"),
        "{why}"
    );
}
