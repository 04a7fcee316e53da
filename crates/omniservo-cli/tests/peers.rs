//! The peer laws (docs/peers.md) against cases with a known answer: from Table 1's starts,
//! through bearings without noise, each reaches the target within the 5 cm.

use serde_json::Value;
use std::process::Command;

fn omniservo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_omniservo"))
        .args(args)
        .output()
        .unwrap()
}

/// The one run of `simulate --law LAW --start START` through exact bearings.
fn run(law: &str, start: &str) -> Value {
    let o = omniservo(&[
        "simulate",
        "--law",
        law,
        "--measure",
        "points",
        "--start",
        start,
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    doc["runs"][0].clone()
}

/// `law` from each of `starts` reaches the target within the 5 cm and 0.2°.
fn reaches(law: &str, starts: &[&str]) {
    for start in starts {
        let r = run(law, start);
        let err = r["position_error_m"].as_f64().unwrap();
        let heading = r["heading_error_deg"].as_f64().unwrap();
        assert_eq!(r["outcome"], "reached", "{law} from {start}: {r}");
        assert!(err < 0.05, "{law} from {start}: {err} m");
        assert!(heading.abs() < 0.2, "{law} from {start}: {heading}°");
    }
}

/// The posture law on the resected pose ends on the target posture from Table 1's
/// (0, −8, 0°) and (5, −5, 45°), and from behind the target at 150°.
#[test]
fn pbvs_reaches_table_1_starts() {
    reaches("pbvs", &["0,-8,0", "5,-5,45", "4,-7,150"]);
}

/// The epipolar law ends within 5 cm from Table 1's (0, −8, 0°), on the target's axis
/// already, and (5, −5, 45°), which it must first align; and from in front of the target,
/// translating backwards.
#[test]
fn epipolar_reaches_table_1_starts() {
    reaches("epipolar", &["0,-8,0", "5,-5,45", "2,4,160"]);
}

/// The homography law, on the dominant wall of the reference room, ends within 5 cm from
/// Table 1's (0, −8, 0°) and (5, −5, 45°), and from behind the target facing away.
#[test]
fn homography_reaches_table_1_starts() {
    reaches("homography", &["0,-8,0", "5,-5,45", "2,4,160"]);
}

/// Without a dominant plane the homography law refuses to start, and says why: of the
/// grid's first starts in a scattered scene, each fails with `no_plane` (docs/peers.md).
#[test]
fn homography_needs_a_plane() {
    let o = omniservo(&[
        "simulate",
        "--law",
        "homography",
        "--measure",
        "points",
        "--scene",
        "scattered",
        "--start",
        "0,-8,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &doc["runs"][0];
    assert_eq!(r["outcome"], "failed", "{r}");
    assert_eq!(r["failure_kind"], "no_plane", "{r}");
}

/// A gain out of range is refused in one line naming its key, exit 2.
#[test]
fn peer_gains_are_validated() {
    let dir = std::env::temp_dir().join(format!("omniservo-peers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (law, key, value) in [
        ("pbvs", "k_delta", "-1"),
        ("epipolar", "k_axis", "0.5"),
        ("homography", "gate_rad", "2"),
    ] {
        let file = dir.join(format!("bad-{law}.toml"));
        let toml = format!("[robot]\nlaw = \"{law}\"\n[robot.{law}]\n{key} = {value}\n");
        std::fs::write(&file, toml).unwrap();
        let o = omniservo(&["simulate", "--config", file.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(&format!("robot.{law}.{key} = {value}")),
            "{stderr}"
        );
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    }
}
