//! Bags (feature `ros2`): a lockstep drive of `ros-sim` and `ros --record` on loopback, read
//! back by PyPI `rosbags` (an independent rosbag2 implementation), rewritten by it as MCAP and
//! SQLite bags with raw, PNG and JPEG images, and replayed by `omniservo replay`: the replays
//! give the commands the live node sent, the two storages identical outputs, and bad bags one
//! line and exit 2 with what came before the fault kept.

mod nodes;

use nodes::{bin, finish, interop_python, spawn};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::Duration;

const IMAGES: &str = "/camera/image_raw";

/// The recorded drive every test reads.
struct Drive {
    dir: PathBuf,
    target: PathBuf,
    bag: PathBuf,
    node: Value,
    sim: Value,
    python: PathBuf,
    /// The recording as rosbags decodes it.
    inspected: Value,
}

fn drive() -> Option<&'static Drive> {
    static DRIVE: OnceLock<Option<Drive>> = OnceLock::new();
    DRIVE.get_or_init(record_drive).as_ref()
}

fn record_drive() -> Option<Drive> {
    let python = interop_python("rosbags, PIL")?;
    let dir = std::env::temp_dir().join(format!("omniservo-bags-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let o = bin()
        .args(["render", "--pose", "0,0,0", "--samples", "2", "--out"])
        .arg(dir.join("target"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let target = dir.join("target/frame_0000.png");
    let bag = dir.join("drive.mcap");
    let sim = spawn(&[
        "ros-sim",
        "--localhost",
        "--domain",
        "71",
        "--start",
        "1,-3,20",
        "--max-time",
        "22",
        "--quit-after",
        "3",
    ]);
    let (node, err) = finish(
        spawn(&[
            "ros",
            "--localhost",
            "--domain",
            "71",
            "--target",
            target.to_str().unwrap(),
            "--record",
            bag.to_str().unwrap(),
            "--exit-when-finished",
        ]),
        Duration::from_secs(600),
    );
    let node = node.unwrap_or_else(|| panic!("the node gave no report: {err}"));
    let (sim, err) = finish(sim, Duration::from_secs(30));
    let sim = sim.unwrap_or_else(|| panic!("ros-sim gave no report: {err}"));
    eprintln!("node: {node}\nsim: {sim}");
    let inspected = peer(&python, &["inspect", bag.to_str().unwrap()]);
    Some(Drive {
        dir,
        target,
        bag,
        node,
        sim,
        python,
        inspected,
    })
}

/// The recording rewritten by rosbags as six rosbag2 folders ({mcap,db3}-{raw,png,jpeg}).
fn rewritten(d: &Drive) -> PathBuf {
    static DONE: OnceLock<PathBuf> = OnceLock::new();
    DONE.get_or_init(|| {
        let written = d.dir.join("rewritten");
        let info = peer(
            &d.python,
            &[
                "rewrite",
                d.bag.to_str().unwrap(),
                written.to_str().unwrap(),
                IMAGES,
            ],
        );
        assert_eq!(info["images"], d.node["recorded"]["images"], "{info}");
        written
    })
    .clone()
}

fn peer(python: &Path, args: &[&str]) -> Value {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../interop/bag_peer.py");
    let o = Command::new(python)
        .arg(script)
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "bag_peer {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `omniservo replay BAG ARGS… --out DIR`.
fn replay(bag: &Path, out: &Path, args: &[&str]) -> Output {
    bin()
        .arg("replay")
        .arg(bag)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap()
}

/// (stamp, v, ω) of each row of a replay's commands.csv.
fn commands(out: &Path) -> Vec<(f64, f64, f64)> {
    let text = std::fs::read_to_string(out.join("commands.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("stamp,v,omega,phase"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
            )
        })
        .collect()
}

fn ok(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "replay failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The Twists the live node sent, as rosbags reads them from the recording.
fn live_twists(d: &Drive) -> Vec<(f64, f64)> {
    d.inspected["twists"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| (t[0].as_f64().unwrap(), t[1].as_f64().unwrap()))
        .collect()
}

/// The replayed commands are the live ones: every image's answer, then what the live node's
/// watchdog sent when ros-sim's images stopped (no image in the bag carries it): the last
/// answer held, then one zero Twist.
fn assert_live_commands(d: &Drive, replayed: &[(f64, f64, f64)], what: &str) {
    let live = live_twists(d);
    let watchdog = &live[replayed.len().min(live.len())..];
    let (zero, held) = watchdog.split_last().expect("no watchdog command");
    assert_eq!(zero, &(0.0, 0.0), "{what}: {live:?}");
    let last = replayed.last().map(|r| (r.1, r.2));
    assert!(
        held.iter().all(|h| Some(*h) == last),
        "{what}: {watchdog:?}"
    );
    assert!(held.len() <= 10, "{what}: held for {} periods", held.len());
    assert_live_commands_prefix(d, replayed, what);
}

#[test]
fn rosbags_reads_the_recording_topics_types_counts_and_stamps() {
    let Some(d) = drive() else { return };
    let topics = &d.inspected["topics"];
    let recorded = &d.node["recorded"];
    let expect = [
        (IMAGES, "sensor_msgs/msg/Image", &recorded["images"]),
        (
            "/omniservo/target",
            "sensor_msgs/msg/Image",
            &Value::from(1),
        ),
        ("/cmd_vel", "geometry_msgs/msg/Twist", &recorded["commands"]),
        (
            "/omniservo/status",
            "std_msgs/msg/String",
            &recorded["status"],
        ),
        ("/odom", "nav_msgs/msg/Odometry", &recorded["odometry"]),
    ];
    for (topic, kind, count) in expect {
        assert_eq!(topics[topic]["type"], kind, "{topic}: {topics}");
        assert_eq!(&topics[topic]["count"], count, "{topic}: {topics}");
    }
    // Every image the node took, and every command it sent.
    assert_eq!(recorded["images"], d.node["images"], "{}", d.node);
    assert_eq!(recorded["commands"], d.node["commands"], "{}", d.node);
    // The offered QoS, as rosbags parses it from each channel's metadata.
    let qos = topics[IMAGES]["qos"].to_string();
    assert!(qos.contains("BEST_EFFORT"), "images are best effort: {qos}");
    let qos = topics["/cmd_vel"]["qos"].to_string();
    assert!(qos.contains("RELIABLE") && qos.contains("10"), "{qos}");
    // ros-sim stamps its images in simulated time, one camera period apart (an image not
    // answered in time goes out again with its stamp: the first, while the node matches).
    let stamps: Vec<f64> = d.inspected["image_stamps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_f64().unwrap())
        .collect();
    assert!(stamps.len() > 40, "{stamps:?}");
    for w in stamps.windows(2) {
        assert!(
            w[1] == w[0] || (w[1] - w[0] - 0.1).abs() < 1e-9,
            "{stamps:?}"
        );
    }
    // REP 103 odometry: x along the target's forward axis (our y), y to its left (−x): the
    // start (1, −3, 20°) is at (−3, −1), and the pre-motion creeps (≤ 0.1 m/s) for its first
    // second.
    let first = &d.inspected["odometry"][0];
    assert!(first[0].as_f64().unwrap() < 1.0, "{first}");
    assert!((first[1].as_f64().unwrap() + 3.0).abs() < 0.1, "{first}");
    assert!((first[2].as_f64().unwrap() + 1.0).abs() < 0.1, "{first}");
}

#[test]
fn a_recording_replays_to_the_commands_it_holds_with_figures_and_report() {
    let Some(d) = drive() else { return };
    let out = d.dir.join("replay-recorded");
    // No --target: the recording's own target channel.
    let report = ok(&replay(&d.bag, &out, &[]));
    assert_live_commands(d, &commands(&out), "the recording");
    assert_eq!(report["images"], d.node["images"], "{report}");
    let status = std::fs::read_to_string(out.join("status.jsonl")).unwrap();
    assert_eq!(
        status.lines().count(),
        d.node["images"].as_u64().unwrap() as usize
    );
    let first: Value = serde_json::from_str(status.lines().next().unwrap()).unwrap();
    assert_eq!(first["phase"], "premotion", "{first}");
    for f in [
        "figures/paths.svg",
        "figures/velocities_1.png",
        "report.html",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The odometry is the figures' and summary's pose: where ros-sim had the robot.
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let end = &summary["runs"][0]["final"];
    let dx = end["x"].as_f64().unwrap() - d.sim["final_x"].as_f64().unwrap();
    let dy = end["y"].as_f64().unwrap() - d.sim["final_y"].as_f64().unwrap();
    assert!(dx.hypot(dy) < 0.1, "{end} vs {}", d.sim);
    // Without odometry the poses are unknown (null in JSON), and the report is still made.
    let blind = d.dir.join("replay-no-odometry");
    ok(&replay(&d.bag, &blind, &["--odom-topic", "/none"]));
    assert_live_commands(d, &commands(&blind), "without odometry");
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(blind.join("summary.json")).unwrap())
            .unwrap();
    assert!(summary["runs"][0]["final"]["x"].is_null(), "{summary}");
    assert!(blind.join("report.html").exists());
}

#[test]
fn rosbags_written_bags_replay_to_the_live_commands_and_both_storages_agree() {
    let Some(d) = drive() else { return };
    let written = rewritten(d);
    let target = d.target.to_str().unwrap();
    let mut lossless = None;
    for kind in ["raw", "png", "jpeg"] {
        let mut outputs = Vec::new();
        for storage in ["mcap", "db3"] {
            let name = format!("{storage}-{kind}");
            let out = d.dir.join(format!("replay-{name}"));
            ok(&replay(&written.join(&name), &out, &["--target", target]));
            let rows = commands(&out);
            if kind != "jpeg" {
                // Lossless images: exactly what the node saw live.
                assert_live_commands(d, &rows, &name);
                lossless = Some(rows.len());
            } else {
                // Every image answered, as in the lossless replays.
                assert_eq!(Some(rows.len()), lossless, "{name}");
            }
            let read = |f: &str| std::fs::read(out.join(f)).unwrap();
            outputs.push((read("commands.csv"), read("status.jsonl")));
        }
        assert!(
            outputs[0] == outputs[1],
            "{kind}: MCAP and db3 replays differ"
        );
    }
}

/// A bad bag: exit 2, one line on stderr naming the bag and the fault.
fn refused(o: &Output, bag: &Path, says: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: bag '"), "{err}");
    assert!(err.contains(&bag.display().to_string()), "{err}");
    assert!(err.contains(says), "expected '{says}': {err}");
}

#[test]
fn bad_bags_are_refused_in_one_line_keeping_what_came_before() {
    let Some(d) = drive() else { return };
    let target = d.target.to_str().unwrap();
    // Truncated: the replay up to the cut is kept.
    let bytes = std::fs::read(&d.bag).unwrap();
    let cut = d.dir.join("truncated.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 5]).unwrap();
    let out = d.dir.join("replay-truncated");
    refused(&replay(&cut, &out, &[]), &cut, "after ");
    let kept = commands(&out);
    assert!(kept.len() > 10, "{} rows kept", kept.len());
    assert_live_commands_prefix(d, &kept, "before the cut");
    // Written by rosbags.
    let bad = d.dir.join("bad");
    peer(&d.python, &["bad", bad.to_str().unwrap(), IMAGES]);
    let cases = [
        ("wrong-type", "type geometry_msgs/msg/Twist"),
        ("empty-topic", "no messages"),
        ("unknown-encoding", "encoding 'yuv422'"),
    ];
    for (name, says) in cases {
        let bag = bad.join(name);
        let o = replay(
            &bag,
            &d.dir.join(format!("replay-{name}")),
            &["--target", target],
        );
        refused(&o, &bag, says);
        assert!(String::from_utf8_lossy(&o.stderr).contains(IMAGES));
    }
    // A stamp the bag has no image at, a topic it lacks, a file that is no bag.
    let o = replay(&d.bag, &d.dir.join("r1"), &["--target-stamp", "12345"]);
    refused(&o, &d.bag, "no image stamped 12345 s");
    let o = replay(&d.bag, &d.dir.join("r2"), &["--image-topic", "/nope"]);
    refused(&o, &d.bag, "/nope: not in the bag (topics: ");
    let text = d.dir.join("notes.mcap");
    std::fs::write(&text, "not a bag").unwrap();
    refused(
        &replay(&text, &d.dir.join("r3"), &[]),
        &text,
        "not an MCAP file",
    );
    // A cut SQLite file, as rosbags wrote it.
    let db3 = std::fs::read_dir(rewritten(d).join("db3-raw"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "db3"))
        .unwrap();
    let bytes = std::fs::read(&db3).unwrap();
    let cut = d.dir.join("cut.db3");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = replay(&cut, &d.dir.join("r5"), &["--target", target]);
    refused(&o, &cut, "database disk image is malformed");
    let db = d.dir.join("notes.db3");
    std::fs::write(&db, "not a bag either").unwrap();
    refused(
        &replay(&db, &d.dir.join("r4"), &[]),
        &db,
        "cannot read it as a rosbag2 SQLite file: file is not a database",
    );
}

/// The replayed rows are the live node's first commands, to rounding.
fn assert_live_commands_prefix(d: &Drive, rows: &[(f64, f64, f64)], what: &str) {
    let live = live_twists(d);
    for (k, (l, r)) in live.iter().zip(rows).enumerate() {
        assert!(
            (l.0 - r.1).abs() < 1e-12 && (l.1 - r.2).abs() < 1e-12,
            "{what}: command {k}: live {l:?}, replayed {r:?}"
        );
    }
}

#[test]
fn a_target_taken_from_the_bag_by_stamp_starts_from_the_next_images() {
    let Some(d) = drive() else { return };
    // The first image as the target, the rest as the drive: the node starts on the second.
    let stamps = d.inspected["image_stamps"].as_array().unwrap();
    let first = stamps[0].as_f64().unwrap();
    let resent = stamps.iter().filter(|s| s.as_f64() == Some(first)).count();
    let out = d.dir.join("replay-stamp");
    let report = ok(&replay(
        &d.bag,
        &out,
        &["--target-stamp", &first.to_string()],
    ));
    assert_eq!(
        report["images"].as_u64().unwrap() as usize + resent,
        d.node["images"].as_u64().unwrap() as usize,
        "{report}"
    );
    let rows = commands(&out);
    assert!(rows[0].0 > first, "{rows:?}");
    // --start-stamp: the images before it are not the node's.
    let out = d.dir.join("replay-start");
    let target = d.target.to_str().unwrap();
    ok(&replay(
        &d.bag,
        &out,
        &["--target", target, "--start-stamp", "5"],
    ));
    let rows = commands(&out);
    assert!((rows[0].0 - 5.0).abs() < 1e-9, "{rows:?}");
}

#[test]
fn both_laws_replay_the_recording_from_the_same_pre_motion() {
    let Some(d) = drive() else { return };
    let robust = d.dir.join("replay-robust");
    ok(&replay(&d.bag, &robust, &["--law", "robust"]));
    let paper = d.dir.join("replay-paper");
    ok(&replay(&d.bag, &paper, &["--law", "paper"]));
    let phases = |dir: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join("commands.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().to_string())
            .collect()
    };
    let (r, p) = (commands(&robust), commands(&paper));
    let premotion = phases(&paper).iter().filter(|s| *s == "premotion").count();
    assert!(premotion > 50, "{premotion}");
    assert_eq!(r[..premotion], p[..premotion]);
    // Each law's own phases: ours localizes, aligns, drives, rotates; the paper's has steps.
    let ours = phases(&robust);
    let known = ["premotion", "localize", "align", "drive", "rotate", "done"];
    assert!(ours.iter().all(|p| known.contains(&p.as_str())), "{ours:?}");
    assert!(ours.iter().any(|p| p == "drive"), "{ours:?}");
    assert!(
        phases(&paper).iter().any(|s| s == "step1"),
        "{:?}",
        phases(&paper)
    );
    assert_ne!(
        r[premotion..],
        p[premotion..],
        "the laws differ once control begins"
    );
}

/// The replay reads a configuration's `[robot]` table alone: a `[sim]` beside it is not its
/// business, and a key of the old layout is refused naming its new place before any bag is
/// read.
#[test]
fn replay_reads_the_robot_table_and_names_moved_keys() {
    let dir = std::env::temp_dir().join(format!("omniservo-bags-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let old = dir.join("old.toml");
    std::fs::write(&old, "[failsafe]\nhold_s = 2\n").unwrap();
    let missing = dir.join("no-such-bag.mcap");
    let o = replay(
        &missing,
        &dir.join("out"),
        &["--config", old.to_str().unwrap()],
    );
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("failsafe: moved to robot.failsafe"), "{e}");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[robot.frontend.lk]\nlevels = 0\n[sim]\nbogus_world_key = 1\n",
    )
    .unwrap();
    let o = replay(
        &missing,
        &dir.join("out"),
        &["--config", bad.to_str().unwrap()],
    );
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("robot.frontend.lk.levels = 0"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A route replay's bad input: a missing route directory, and the route flags without
/// `--route` — one line, exit 2, before any bag is read; a bag without the image topic is
/// named with the topics it has.
#[test]
fn a_route_replay_refuses_bad_input_in_one_line() {
    let dir = std::env::temp_dir().join(format!("omniservo-bags-route-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("no-such-bag.mcap");
    let out = dir.join("out");
    let one_line = |o: &Output, says: &str| {
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(e.contains(says), "{e}");
    };
    let no_route = dir.join("no-route");
    let o = replay(&missing, &out, &["--route", no_route.to_str().unwrap()]);
    one_line(&o, "route.json");
    one_line(&replay(&missing, &out, &["--reverse"]), "--route");
    let route = dir.join("route");
    let t = replay(&missing, &out, &["--teach", route.to_str().unwrap()]);
    one_line(&t, "no-such-bag.mcap");
    let _ = std::fs::remove_dir_all(&dir);
}
