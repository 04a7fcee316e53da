//! `omniservo ros` and `omniservo ros-sim` against an independent DDS implementation: Eclipse
//! Cyclone DDS (PyPI `cyclonedds`, its own libddsc, no ROS install), driven by the Python peer
//! `interop/cyclone_peer.py`. Both sides on the loopback interface only, each test in its own
//! ROS domain, every wait bounded.
//!
//! The peer's Python is `OMNISERVO_INTEROP_PYTHON` (set by `.ci/run`, which installs the
//! package in a virtual environment), else `python3` if it can import `cyclonedds`. Without
//! one the tests say so and pass, except in CI (`CI` set), where they fail.

mod nodes;

use nodes::{bin, finish, spawn};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The Python that has `cyclonedds`, or `None` (outside CI) when this machine has none.
fn python() -> Option<PathBuf> {
    nodes::interop_python("cyclonedds, PIL")
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-cyclone-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn render(args: &[&str], out: &Path) {
    let o = bin()
        .arg("render")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Cyclone DDS on the loopback interface alone, multicast on it for discovery.
fn cyclone_config(dir: &Path) -> String {
    let path = dir.join("cyclonedds.xml");
    std::fs::write(
        &path,
        r#"<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General></Domain></CycloneDDS>"#,
    )
    .unwrap();
    format!("file://{}", path.display())
}

/// The peer in `mode` with `args`, on `domain`: its JSON document.
fn peer(python: &Path, dir: &Path, domain: &str, args: &[&str]) -> Value {
    let o: Output = Command::new(python)
        .arg(repo().join("interop/cyclone_peer.py"))
        .args(args)
        .env("CYCLONEDDS_URI", cyclone_config(dir))
        .env("ROS_DOMAIN_ID", domain)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "the peer failed: {err}");
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("peer output: {e}: {err}"))
}

/// The Cyclone peer feeds `omniservo ros` 20 rendered frames in `encoding` with `reliability`,
/// enlarged `scale` times: every image is answered with a Twist, and when the images stop the
/// node holds the last command for the fail-safe's hold, then stops the robot with exactly one
/// zero Twist.
fn servo_case(domain: &str, encoding: &str, reliability: &str, scale: u32) {
    let Some(python) = python() else { return };
    let dir = tmp(&format!("servo-{domain}"));
    let (frames, teach) = (dir.join("frames"), dir.join("teach"));
    render(
        &[
            "--from",
            "0,-8,0",
            "--to",
            "0,-7.8,0",
            "--frames",
            "20",
            "--samples",
            "2",
        ],
        &frames,
    );
    render(&["--pose", "0,0,0", "--samples", "2"], &teach);
    let mut node = vec![
        "ros",
        "--localhost",
        "--domain",
        domain,
        "--exit-when-finished",
    ];
    let (target, config);
    if scale == 1 {
        target = teach.join("frame_0000.png");
    } else {
        // The same camera with every length in pixels `scale` times longer.
        let s = f64::from(scale);
        config = dir.join("camera.toml");
        std::fs::write(
            &config,
            format!(
                "[robot.camera.model]\nxi = 0.9\ngamma_u = {g}\ngamma_v = {g}\nu0 = {u}\nv0 = {v}\n\
                 width = {w}\nheight = {h}\nmin_elevation = {lo}\nmax_elevation = {hi}\n",
                g = 230.0 * s,
                u = 512.0 * s + (s - 1.0) / 2.0,
                v = 384.0 * s + (s - 1.0) / 2.0,
                w = 1024 * scale,
                h = 768 * scale,
                lo = (-25f64).to_radians(),
                hi = 60f64.to_radians(),
            ),
        )
        .unwrap();
        target = dir.join("target.png");
        let t = image::open(teach.join("frame_0000.png"))
            .unwrap()
            .to_luma8();
        let big = image::imageops::resize(&t, 1024 * scale, 768 * scale, image::imageops::Triangle);
        big.save(&target).unwrap();
        node.extend(["--config", config.to_str().unwrap()]);
    }
    node.extend(["--target", target.to_str().unwrap()]);
    let node = spawn(&node);
    let scale_arg = scale.to_string();
    let fed = peer(
        &python,
        &dir,
        domain,
        &[
            "servo",
            frames.to_str().unwrap(),
            encoding,
            reliability,
            &scale_arg,
        ],
    );
    let (report, err) = finish(node, Duration::from_secs(30));
    let report = report.unwrap_or_else(|| panic!("the node gave no report: {err}"));
    eprintln!("peer: {fed}\nnode: {report}");
    assert_eq!(fed["sent"], 20, "{fed}");
    assert_eq!(fed["width"], 1024 * scale, "{fed}");
    assert_eq!(fed["unanswered"], 0, "an image went unanswered: {fed}");
    assert_eq!(fed["answers"], 20, "{fed}");
    // The watchdog holds the last answer for the fail-safe's hold, then one zero.
    let after = fed["after_stop"].as_array().unwrap();
    let (zero, held) = after.split_last().expect("no command after the images");
    assert_eq!(zero, &serde_json::json!([0.0, 0.0]), "{fed}");
    assert!(held.len() <= 2, "{fed}");
    assert!(held.iter().all(|h| h[0] != 0.0), "a second zero: {fed}");
    assert_eq!(fed["last_status"]["phase"], "stopped", "{fed}");
    assert_eq!(fed["last_status"]["reason_kind"], "no_frame", "{fed}");
    assert_eq!(report["phase"], "stopped", "{report}");
    assert!(
        report["reason"].as_str().unwrap().contains("no frame"),
        "{report}"
    );
    assert_eq!(report["rejected"], 0, "{report}");
}

#[test]
fn cyclone_mono8_reliable_images_are_each_answered_and_the_node_stops_safely() {
    servo_case("61", "mono8", "reliable", 1);
}

#[test]
fn cyclone_rgb8_best_effort_images_are_each_answered_and_the_node_stops_safely() {
    servo_case("62", "rgb8", "best-effort", 1);
}

#[test]
fn cyclone_bgr8_reliable_images_are_each_answered_and_the_node_stops_safely() {
    servo_case("63", "bgr8", "reliable", 1);
}

#[test]
fn cyclone_2048x1536_best_effort_images_are_each_answered_and_the_node_stops_safely() {
    servo_case("64", "mono8", "best-effort", 2);
}

/// The other direction: the Cyclone peer is the controller of `omniservo ros-sim`, answering
/// each of its images with a Twist; the simulated robot's odometry follows the commands.
#[test]
fn cyclone_drives_ros_sim_and_reads_its_images_and_odometry() {
    let Some(python) = python() else { return };
    let dir = tmp("sim");
    let sim = spawn(&[
        "ros-sim",
        "--localhost",
        "--domain",
        "65",
        "--start",
        "0,-8,0",
        "--quit-after",
        "3",
    ]);
    let drove = peer(&python, &dir, "65", &["sim", "20", "0.2", "0.0"]);
    let (report, err) = finish(sim, Duration::from_secs(30));
    let report = report.unwrap_or_else(|| panic!("ros-sim gave no report: {err}"));
    eprintln!("peer: {drove}\nros-sim: {report}");
    assert_eq!(drove["images"], 20, "{drove}");
    assert_eq!(
        drove["shapes"],
        serde_json::json!([[1024, 768, "mono8", 1024, 786432]]),
        "{drove}"
    );
    // 20 commands of 0.2 m/s, each held for one camera period (0.1 s) in lockstep.
    assert_eq!(report["commands"], 20, "{report}");
    let moved = report["final_y"].as_f64().unwrap() + 8.0;
    assert!(
        (moved - 0.4).abs() < 1e-9,
        "the robot moved {moved} m: {report}"
    );
    // REP 103 odometry: x is the target's forward axis, our y.
    let last = &drove["last"];
    assert!(
        (last[0].as_f64().unwrap() - report["final_y"].as_f64().unwrap()).abs() < 1e-9,
        "{drove}"
    );
}

/// A controller that stalls for longer than its own lease (Cyclone's 10 s) is dropped by
/// RustDDS; when it comes back the two must find each other again, or images and commands
/// never flow again while both processes run. The peer is frozen (SIGSTOP) for 13 s; in the
/// last 10 s of its 40 it must read images and odometry again and drive the robot
/// (vendor/rustdds/PATCHES.md: 0.15.1 as released never rematches).
#[test]
fn a_controller_frozen_past_its_lease_finds_ros_sim_again() {
    let Some(python) = python() else { return };
    let dir = tmp("freeze");
    let sim = spawn(&[
        "ros-sim",
        "--localhost",
        "--domain",
        "58",
        "--start",
        "0,-8,0",
        "--quit-after",
        "60",
    ]);
    let peer = Command::new(&python)
        .arg(repo().join("interop/cyclone_peer.py"))
        .args(["drive", "40", "0.01", "0.0"])
        .env("CYCLONEDDS_URI", cyclone_config(&dir))
        .env("ROS_DOMAIN_ID", "58")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let signal = |name: &str| {
        let pid = peer.id().to_string();
        assert!(Command::new("kill")
            .args([name, &pid])
            .status()
            .unwrap()
            .success());
    };
    std::thread::sleep(Duration::from_secs(8));
    signal("-STOP");
    std::thread::sleep(Duration::from_secs(13));
    signal("-CONT");
    let out = peer.wait_with_output().unwrap();
    let (_, err) = finish(sim, Duration::from_secs(0));
    assert!(
        out.status.success(),
        "the peer failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let drove: Value = serde_json::from_slice(&out.stdout).unwrap();
    let per_second = drove["per_second"].as_array().unwrap();
    let read = |from: usize, to: usize, k: usize| -> u64 {
        per_second[from..to]
            .iter()
            .map(|c| c[k].as_u64().unwrap())
            .sum()
    };
    eprintln!("per second [images, odometry]: {per_second:?}");
    assert!(
        read(2, 8, 0) > 0 && read(2, 8, 1) > 0,
        "never connected: {err}"
    );
    assert!(
        read(30, 40, 0) > 0 && read(30, 40, 1) > 0,
        "nothing after the freeze: {:?}",
        &per_second[20..]
    );
}
