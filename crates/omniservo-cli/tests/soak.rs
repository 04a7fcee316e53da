//! The servo node under a camera driver's worst day (`interop/load_peer.py`, Cyclone DDS):
//! 30, then 60, then 100 images a second, one in ten malformed, 2048×1536 bursts, a second
//! camera on the same topic, the driver restarting. The node stays up with flat memory, and
//! its status topic accounts for every image it took: answered, superseded, another camera's,
//! rejected by fault, unanswered by phase (docs/results.md, "The node under load").
//!
//! Two minutes by default; `OMNISERVO_SOAK_SECONDS=3600` for the hour,
//! `OMNISERVO_SOAK_OUT=FILE.json` keeps the run's samples (intake and resident memory, once a
//! second) as JSON and the node's log as FILE.node.log, and `OMNISERVO_SOAK_DOMAIN` moves it off ROS domain 68 (a second soak on
//! the same machine).

mod nodes;

use nodes::{bin, interop_python};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn render(args: &[&str], out: &Path) {
    let o = bin()
        .arg("render")
        .args(args)
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The resident memory of process `pid`, kB (Linux's /proc).
fn rss_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn count(v: &Value) -> u64 {
    v.as_object()
        .map_or(0, |m| m.values().filter_map(Value::as_u64).sum())
}

#[test]
fn the_node_accounts_for_every_image_of_a_flood_and_its_memory_stays_flat() {
    let Some(python) = interop_python("cyclonedds, PIL") else {
        return;
    };
    let seconds: u64 = std::env::var("OMNISERVO_SOAK_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120);
    let domain = std::env::var("OMNISERVO_SOAK_DOMAIN").unwrap_or_else(|_| "68".into());
    let dir = std::env::temp_dir().join(format!("omniservo-soak-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (frames, teach) = (dir.join("frames"), dir.join("teach"));
    let path = ["--from", "0,-8,0", "--to", "0,-7.8,0", "--frames", "20"];
    render(&[&path[..], &["--samples", "2"]].concat(), &frames);
    render(&["--pose", "0,0,0", "--samples", "2"], &teach);
    let config = dir.join("cyclonedds.xml");
    std::fs::write(
        &config,
        r#"<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General></Domain></CycloneDDS>"#,
    )
    .unwrap();
    let target = teach.join("frame_0000.png");
    // The node's log goes to a file: a pipe nobody reads for an hour would fill and block it.
    let node_log = dir.join("node.log");
    let mut node = bin()
        .args(["ros", "--localhost", "--domain", &domain, "--target"])
        .arg(&target)
        .stdout(std::process::Stdio::null())
        .stderr(std::fs::File::create(&node_log).unwrap())
        .spawn()
        .unwrap();
    let peer = Command::new(&python)
        .arg(repo().join("interop/load_peer.py"))
        .args([&seconds.to_string(), "30,60,100", frames.to_str().unwrap()])
        .env("CYCLONEDDS_URI", format!("file://{}", config.display()))
        .env("ROS_DOMAIN_ID", &domain)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Resident memory once a second while the peer floods, bounded by the run's length.
    let (pid, start) = (node.id(), Instant::now());
    let limit = Duration::from_secs(seconds + 120);
    let mut rss = Vec::new();
    let peer_pid = peer.id();
    while start.elapsed() < limit && Path::new(&format!("/proc/{peer_pid}/stat")).exists() {
        let zombie = std::fs::read_to_string(format!("/proc/{peer_pid}/stat"))
            .is_ok_and(|s| s.split_whitespace().nth(2) == Some("Z"));
        if zombie {
            break;
        }
        if let Some(kb) = rss_kb(pid) {
            rss.push((start.elapsed().as_secs_f64(), kb));
        }
        std::thread::sleep(Duration::from_secs(1));
    }
    let out = peer.wait_with_output().unwrap();
    let alive = node.try_wait().unwrap().is_none();
    let _ = node.kill();
    let _ = node.wait();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the load peer failed: {err}");
    let fed: Value = serde_json::from_slice(&out.stdout).unwrap();
    let log = std::fs::read_to_string(&node_log).unwrap_or_default();
    let tail: Vec<&str> = log.lines().rev().take(20).collect();
    let tail = tail.into_iter().rev().collect::<Vec<_>>().join("\n");
    assert!(alive, "the node left under load; its log ends:\n{tail}");
    if let Some(file) = std::env::var_os("OMNISERVO_SOAK_OUT") {
        let rss: Vec<Value> = rss.iter().map(|(t, kb)| json!([t, kb])).collect();
        let doc = json!({"seconds": seconds, "peer": fed, "rss_kb": rss});
        std::fs::write(&file, doc.to_string()).unwrap();
        // The node's whole log beside the samples, for what a failed hour needs explained.
        std::fs::copy(&node_log, Path::new(&file).with_extension("node.log")).unwrap();
    }
    eprintln!("the node's log ends:\n{tail}");
    check_intake(&fed);
    check_memory(&rss);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The last status's counts add up and saw every fault the peer made.
fn check_intake(fed: &Value) {
    let samples = fed["samples"].as_array().expect("no status with counts");
    let last = &samples.last().expect("no status with counts")["intake"];
    let sent = &fed["sent"];
    eprintln!(
        "sent {sent}, commands read {}, last intake {last}",
        fed["commands"]
    );
    let received = last["received"].as_u64().unwrap();
    let parts = last["answered"].as_u64().unwrap()
        + last["superseded"].as_u64().unwrap()
        + last["other_camera"].as_u64().unwrap()
        + count(&last["rejected"])
        + count(&last["unanswered"]);
    assert_eq!(received, parts, "the counts do not add up: {last}");
    let total = count(sent);
    assert!(received <= total, "{received} received of {total} sent");
    assert!(last["answered"].as_u64().unwrap() > 0, "{last}");
    let malformed = last["rejected"]["malformed"].as_u64().unwrap_or(0);
    assert!(
        malformed > 0 && malformed <= sent["malformed"].as_u64().unwrap(),
        "{last}"
    );
    assert!(
        last["rejected"]["wrong_size"].as_u64().unwrap_or(0) > 0,
        "{last}"
    );
    assert!(last["publishers"].as_u64().unwrap() >= 3, "{last}");
    assert!(last["size_changes"].as_u64().unwrap() >= 2, "{last}");
    assert!(last["stamps_back"].as_u64().unwrap() >= 1, "{last}");
    // The second camera's images are dropped while the camera lives; the restarted driver,
    // silent for 2 s, takes over.
    let other = last["other_camera"].as_u64().unwrap();
    assert!(
        other > 0 && other <= sent["second"].as_u64().unwrap(),
        "{last}"
    );
    assert!(last["camera_handovers"].as_u64().unwrap() >= 1, "{last}");
    assert!(last["latency_ms_p99"].as_f64().is_some(), "{last}");
}

/// Resident memory in the run's last third within 25 % (and 20 MB) of its middle third's, by
/// their medians: a burst of large images lifts it for a second, a leak for good.
fn check_memory(rss: &[(f64, u64)]) {
    assert!(rss.len() >= 30, "{} memory samples", rss.len());
    let third = rss.len() / 3;
    let median = |s: &[(f64, u64)]| {
        let mut kb: Vec<u64> = s.iter().map(|&(_, kb)| kb).collect();
        kb.sort_unstable();
        kb[kb.len() / 2]
    };
    let (middle, last) = (median(&rss[third..2 * third]), median(&rss[2 * third..]));
    eprintln!("resident memory (medians): middle third {middle} kB, last third {last} kB");
    assert!(
        last as f64 <= middle as f64 * 1.25 + 20_000.0,
        "memory grew: {middle} kB then {last} kB"
    );
}
