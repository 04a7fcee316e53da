//! `omniservo compare` end to end on a short scenario list: every law runs in every
//! scenario, the claim is weighed by its numbers, and the tables, figures and report are
//! written.

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn omniservo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .unwrap()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-compare-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One start of Table 1, and a scattered scene with no dominant plane; the claim that a
/// homography needs a plane, weighed against both tensor laws.
const SHORT: &str = r#"
[[scenario]]
name = "table1-one"
title = "Table 1's (5, -5, 45°), exact bearings"
sweep = ["--start", "5,-5,45", "--dt", "0.05"]
group = "noise"
x = 0.0

[[scenario]]
name = "no-plane"
title = "A scattered scene"
sweep = ["--start", "0,-8,0", "--dt", "0.05", "--scene", "scattered"]
laws = ["paper", "robust", "homography"]

[[claim]]
name = "non-planar scene"
statement = "A homography needs a plane."
scenario = "no-plane"
peer = "homography"
tensor = ["paper", "robust"]
"#;

#[test]
fn a_short_comparison_runs_every_law_and_weighs_the_claim() {
    let dir = temp("short");
    let scenarios = dir.join("short.toml");
    std::fs::write(&scenarios, SHORT).unwrap();
    let out = dir.join("out");
    let o = omniservo(&[
        "compare",
        "--out",
        out.to_str().unwrap(),
        "--scenarios",
        scenarios.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value =
        serde_json::from_slice(&std::fs::read(out.join("compare.json")).unwrap()).unwrap();
    let scenarios = doc["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 2);
    let laws: Vec<&str> = scenarios[0]["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["law"].as_str().unwrap())
        .collect();
    assert_eq!(laws, ["paper", "robust", "pbvs", "epipolar", "homography"]);
    // Every law reaches Table 1's (5, -5, 45°) on exact bearings, within 5 cm.
    for c in scenarios[0]["cells"].as_array().unwrap() {
        let run = &c["runs"][0];
        assert_eq!(run["outcome"], "reached", "{}", c["law"]);
        assert!(run["position_error_m"].as_f64().unwrap() < 0.05);
        assert!(run["path_m"].as_f64().unwrap() > 7.0, "{run}");
        assert!(run["effort"].as_f64().unwrap() > 0.0, "{run}");
    }
    // The scattered scene stops the homography peer for want of a plane, and only it.
    let cells = scenarios[1]["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 3);
    let homography = cells.iter().find(|c| c["law"] == "homography").unwrap();
    assert_eq!(homography["runs"][0]["failure_kind"], "no_plane");
    assert_eq!(homography["summary"]["failure_kinds"]["no_plane"], 1);
    let claim = &doc["claims"][0];
    assert_eq!(claim["name"], "non-planar scene");
    for w in claim["weighings"].as_array().unwrap() {
        assert_eq!(w["verdict"], "confirmed", "{w}");
        assert!(
            w["evidence"].as_str().unwrap().contains("homography 0/1"),
            "{w}"
        );
    }
    assert!(doc["which_law"]["no-plane"]
        .as_array()
        .unwrap()
        .iter()
        .all(|l| l != "homography"));
    // The tables, the figures and the report.
    let md = std::fs::read_to_string(out.join("compare.md")).unwrap();
    assert!(
        md.contains("## Which law, when") && md.contains("| no-plane |"),
        "{md}"
    );
    assert!(md.contains("against `robust`: **confirmed**"), "{md}");
    for f in ["paths_table1-one", "paths_no-plane", "against_noise"] {
        for ext in ["svg", "png"] {
            let p = out.join("figures").join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h2>Which law, when</h2>") && html.matches("<svg").count() >= 3);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("claim 'non-planar scene' against paper: confirmed"),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The built-in list prints, and reads back as a scenario file.
#[test]
fn the_built_in_scenarios_print_and_read_back() {
    let o = omniservo(&["compare", "--print-scenarios"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("name = \"short-baseline\"") && text.contains("[[claim]]"));
    let dir = temp("print");
    let file = dir.join("mine.toml");
    std::fs::write(&file, text.as_bytes()).unwrap();
    let o = omniservo(&[
        "compare",
        "--scenarios",
        file.to_str().unwrap(),
        "--only",
        "nope",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--only nope: no such scenario"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scenario that sets what compare owns, one that sweep would refuse (no seeds), and a
/// missing --out, are refused in one line.
#[test]
fn bad_input_is_refused_in_one_line() {
    let dir = temp("bad");
    let seeds = dir.join("seeds.toml");
    std::fs::write(
        &seeds,
        "[[scenario]]\nname = \"none\"\ntitle = \"t\"\nsweep = [\"--seeds\", \"0\"]\n",
    )
    .unwrap();
    let o = omniservo(&[
        "compare",
        "--scenarios",
        seeds.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("scenario 'none': --seeds 0"), "{err}");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[[scenario]]\nname = \"x\"\ntitle = \"t\"\nsweep = [\"--out\", \"/tmp\"]\n",
    )
    .unwrap();
    for args in [
        vec![
            "compare",
            "--scenarios",
            file.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ],
        vec!["compare", "--scenarios", file.to_str().unwrap()],
    ] {
        let o = omniservo(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
