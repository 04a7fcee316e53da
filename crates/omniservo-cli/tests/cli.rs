//! The command-line contract (docs/cli.md), exercised on the built binary.

use serde_json::Value;
use std::process::{Command, Output};

fn omniservo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .expect("run omniservo")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn simulate_without_arguments_prints_table1_beside_the_paper() {
    let o = omniservo(&["simulate"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("Table 1"));
    // Paper values of two cells appear beside ours.
    assert!(text.contains("-0.28") && text.contains("0.98"), "{text}");
    // The paper's two blocks and φ1 estimated from the images.
    assert_eq!(text.matches("reached").count(), 12, "{text}");
}

#[test]
fn json_follows_the_contract() {
    let o = omniservo(&["simulate", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: Value = serde_json::from_slice(&o.stdout).expect("exactly one JSON document");
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    for r in runs {
        for k in ["x", "y", "phi_deg"] {
            assert!(r["start"][k].is_f64(), "{r}");
            assert!(r["final"][k].is_f64(), "{r}");
        }
        assert!(r["switch_time_s"].is_f64() || r["switch_time_s"].is_null());
        assert!(r["tracking_mse"].as_f64().unwrap() <= 1e-5);
        assert_eq!(r["outcome"], "reached");
        assert!(r["final"]["x"].as_f64().unwrap().abs() < 0.01);
    }
}

/// `--phi1` as a list keeps those blocks of Table 1 in one process, each run the same as in
/// the whole table; with `--start`, a run per value, in the order given, repeats dropped.
#[test]
fn phi1_as_a_list_keeps_its_blocks() {
    let runs = |args: &[&str]| -> Vec<Value> {
        let o = omniservo(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
        doc["runs"].as_array().unwrap().clone()
    };
    let all = runs(&["simulate", "--json"]);
    let paper = runs(&["simulate", "--phi1", "known,zero", "--json"]);
    assert_eq!(paper.len(), 8);
    for (r, want) in paper.iter().zip(&all) {
        assert_eq!(r["phi1"], want["phi1"]);
        assert_eq!(r["final"], want["final"], "{r}");
        assert!(r["paper_final"].is_object(), "{r}");
    }
    assert_eq!(paper[0]["phi1"], "known");
    assert_eq!(paper[7]["phi1"], "zero");
    let one = runs(&[
        "simulate",
        "--start",
        "1,-14,-6",
        "--phi1",
        "zero,known,zero",
        "--json",
    ]);
    let phi1: Vec<&str> = one.iter().map(|r| r["phi1"].as_str().unwrap()).collect();
    assert_eq!(phi1, ["zero", "known"]);
    assert_eq!(
        one[1]["final"], all[3]["final"],
        "the start's φ1-known cell"
    );
}

#[test]
fn one_start_with_flags() {
    let o = omniservo(&[
        "simulate",
        "--start",
        "-5,-12,-30",
        "--camera",
        "para",
        "--noise-px",
        "0",
        "--points",
        "20",
        "--seed",
        "3",
        "--tau",
        "80",
        "--dt",
        "0.05",
        "--phi1",
        "zero",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &doc["runs"][0];
    assert_eq!(doc["runs"].as_array().unwrap().len(), 1);
    assert_eq!(r["start"]["x"], -5.0);
    assert_eq!(r["phi1"], "zero");
    assert_eq!(doc["config"]["robot"]["camera"]["preset"], "para");
    assert_eq!(doc["config"]["robot"]["paper"]["tau"], 80.0);
    assert_eq!(r["outcome"], "reached", "{r}");
}

#[test]
fn out_writes_a_csv_per_run_and_a_summary() {
    let dir = std::env::temp_dir().join(format!("omniservo-cli-out-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = omniservo(&[
        "simulate",
        "--start",
        "0,-8,0",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csvs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "csv"))
        .collect();
    assert_eq!(csvs.len(), 1);
    let text = std::fs::read_to_string(csvs[0].path()).unwrap();
    let header = text.lines().next().unwrap();
    for col in [
        "t", "x", "y", "phi", "v", "omega", "xi1", "xi2", "xi1_ref", "xi2_ref", "det", "mode",
        "T111", "T222",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "missing {col} in {header}"
        );
    }
    // 1 s of pre-motion plus τ + 20 s of control at 100 Hz.
    assert!(text.lines().count() > 12_000);
    let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
    assert_eq!(last[11], "done");
    assert!(dir.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A file of the layout before the `[robot]` table is refused in one line that names the
/// key's new place, exit 2 (the shipped configurations: crates/omniservo-sim/tests/config.rs).
#[test]
fn an_old_config_file_names_where_its_key_went() {
    let path = std::env::temp_dir().join(format!("omniservo-cli-old-{}.toml", std::process::id()));
    std::fs::write(&path, "[law]\ntau = 50\n[sim]\ncontroller = \"robust\"\n").unwrap();
    let o = omniservo(&[
        "simulate",
        "--start",
        "0,-8,0",
        "--config",
        path.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("law: moved to robot.paper"), "{e}");
    assert!(e.contains(path.to_str().unwrap()), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    let _ = std::fs::remove_file(&path);
}

#[test]
fn config_file_sets_parameters_and_flags_override_it() {
    let path = std::env::temp_dir().join(format!("omniservo-cli-cfg-{}.toml", std::process::id()));
    std::fs::write(&path, "[robot.paper]\ntau = 50\n[sim]\npoints = 25\n").unwrap();
    let o = omniservo(&[
        "simulate",
        "--start",
        "0,-8,0",
        "--config",
        path.to_str().unwrap(),
        "--points",
        "40",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["config"]["robot"]["paper"]["tau"], 50.0);
    assert_eq!(doc["config"]["sim"]["points"], 40);
    let _ = std::fs::remove_file(&path);
}

#[test]
fn bad_input_is_one_line_naming_the_value_with_exit_2() {
    let bad_cfg =
        std::env::temp_dir().join(format!("omniservo-cli-bad-{}.toml", std::process::id()));
    std::fs::write(&bad_cfg, "[sim]\npoints = \"many\"\n").unwrap();
    let bad = bad_cfg.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--start", "1,2"], "1,2"),
        (vec!["--start", "1,x,2"], "x"),
        (vec!["--start", "nan,1,2"], "nan"),
        (vec!["--start", "1e308,0,0"], "1e308"),
        (vec!["--start", "0,9,0"], "outside the room"),
        (vec!["--noise-px", "abc"], "abc"),
        (vec!["--noise-px", "NaN"], "NaN"),
        (vec!["--tau", "-5"], "-5"),
        (vec!["--tau", "1e300"], "1e300"),
        (vec!["--dt", "1e-9"], "1e-9"),
        (vec!["--dt", "0"], "0"),
        (vec!["--camera", "foo"], "foo"),
        (vec!["--points", "3"], "3"),
        (vec!["--phi1", "maybe"], "maybe"),
        (vec!["--phi1", "known,maybe"], "maybe"),
        (
            vec!["--config", "/nonexistent/omniservo.toml"],
            "/nonexistent/omniservo.toml",
        ),
        (vec!["--config", bad], "many"),
    ];
    for (args, value) in cases {
        let mut full = vec!["simulate"];
        full.extend(&args);
        let o = omniservo(&full);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(value), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    let _ = std::fs::remove_file(&bad_cfg);
}

#[test]
fn a_reader_that_goes_away_ends_the_output_quietly() {
    // `omniservo simulate | true`: the reader is gone before the first line is written, for
    // the table and for the JSON document.
    for json in [false, true] {
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_omniservo"));
        cmd.arg("simulate");
        if json {
            cmd.arg("--json");
        }
        let mut child = cmd
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(out.status.code(), Some(0), "{err}");
    }
}

#[test]
fn a_start_outside_the_room_is_refused_by_sweep_too() {
    let o = omniservo(&["sweep", "--start", "1e308,0,0"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("1e308") && err.contains("outside the room"),
        "{err}"
    );
    assert!(err.len() < 200, "{err}");
}

#[test]
fn the_robust_law_table_says_not_applicable_rather_than_nan() {
    let o = omniservo(&[
        "simulate", "--law", "robust", "--start", "0,-5,0", "--dt", "0.05",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(!text.to_lowercase().contains("nan"), "{text}");
    let row = text.lines().find(|l| l.starts_with("(0, -5, 0)")).unwrap();
    assert_eq!(row.matches('—').count(), 3, "{row}");
    assert!(row.ends_with("reached"), "{row}");
}
