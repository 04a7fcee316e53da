//! The simulator and the robot give the same run: one start through `omniservo simulate
//! --measure images` and through `omniservo ros` driving `ros-sim` in lockstep over DDS on
//! loopback (stamps = simulated time, one exact unicycle step a period, the same rendered
//! pictures). The same phases in the same order, every period's command equal to 1e-6, the
//! final poses within 1 mm; and `omniservo replay` of the node's recording commands the same
//! again. One start of each law; a route repeated (and its recording replayed with
//! `replay --route`), and a route taught on the robot (its recording replayed with `replay
//! --teach` builds the same route). Each test has its own ROS domain.

use omniservo_ros::bag::{self, BagMessage};
use omniservo_ros::msgs::Twist;
mod nodes;

use nodes::{bin, finish, spawn};
use serde_json::Value;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The robot's limits (the node always runs with some) and estimator, for both shells.
const CONFIG: &str = r#"
[robot]
estimator = "msac"

[robot.limits]
v_max = 0.5
omega_max = 1.0
accel_max = 0.5
alpha_max = 1.0
"#;

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-lockstep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Value {
    let o = bin().args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `ros-sim` from `start` in lockstep at 10 Hz on the network and configuration `net`.
fn ros_sim(start: &str, net: &[&str]) -> std::process::Child {
    let mut args = vec![
        "ros-sim",
        "--start",
        start,
        "--rate-hz",
        "10",
        "--quit-after",
        "3",
    ];
    args.extend(net);
    spawn(&args)
}

/// One period as a shell saw it: the phase's name and the command.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    phase: String,
    v: f64,
    omega: f64,
}

/// The simulator's periods from its CSV: the mode column (`premotion`, the law's modes).
fn simulated(csv_path: &Path) -> Vec<Row> {
    let mut r = csv::Reader::from_path(csv_path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (v, omega, mode) = (col("v"), col("omega"), col("mode"));
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            Row {
                phase: rec[mode].to_string(),
                v: rec[v].parse().unwrap(),
                omega: rec[omega].parse().unwrap(),
            }
        })
        .collect()
}

/// The node's periods from its recording: each Twist it sent, with the mode of the status
/// it published after it (`premotion` before control).
fn recorded(bag_path: &Path) -> Vec<Row> {
    recorded_as(bag_path, |status| match status["phase"].as_str().unwrap() {
        "premotion" => "premotion".to_string(),
        _ => status["mode"].as_str().unwrap_or("none").to_string(),
    })
}

/// Each Twist the node sent, with `phase` of the status it published after it.
fn recorded_as(bag_path: &Path, phase: impl Fn(&Value) -> String) -> Vec<Row> {
    let mut rows: Vec<Row> = Vec::new();
    let mut pending: Option<Twist> = None;
    bag::visit(bag_path, &mut |m: BagMessage<'_>| {
        match m.topic {
            "/cmd_vel" => pending = Some(bag::decode(m.data).unwrap()),
            "/omniservo/status" => {
                let text: String = bag::decode(m.data).unwrap();
                let status: Value = serde_json::from_str(&text).unwrap();
                if let Some(t) = pending.take() {
                    rows.push(Row {
                        phase: phase(&status),
                        v: t.linear.x,
                        omega: t.angular.z,
                    });
                }
            }
            _ => {}
        }
        ControlFlow::Continue(())
    })
    .unwrap();
    rows
}

/// The commands of a replay's `commands.csv` (`stamp,v,omega,phase`), the phase as `phase`
/// names it.
fn replayed(out: &Path, phase: impl Fn(&str) -> String) -> Vec<Row> {
    let mut r = csv::Reader::from_path(out.join("commands.csv")).unwrap();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            Row {
                phase: phase(&rec[3]),
                v: rec[1].parse().unwrap(),
                omega: rec[2].parse().unwrap(),
            }
        })
        .collect()
}

/// The phases in the order they came, each once.
fn sequence(rows: &[Row]) -> Vec<&str> {
    let mut out: Vec<&str> = rows.iter().map(|r| r.phase.as_str()).collect();
    out.dedup();
    out
}

fn assert_same_commands(a: &[Row], b: &[Row], what: &str) {
    assert_eq!(
        a.len(),
        b.len(),
        "{what}: {} periods against {}",
        a.len(),
        b.len()
    );
    let worst = a.iter().zip(b).fold(0.0f64, |m, (x, y)| {
        m.max((x.v - y.v).abs()).max((x.omega - y.omega).abs())
    });
    eprintln!(
        "{what}: {} periods, largest difference {worst:.1e}",
        a.len()
    );
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let (dv, dw) = ((x.v - y.v).abs(), (x.omega - y.omega).abs());
        assert!(
            dv <= 1e-6 && dw <= 1e-6,
            "{what}: period {k} ({}): ({}, {}) against ({}, {})",
            x.phase,
            x.v,
            x.omega,
            y.v,
            y.omega
        );
    }
}

/// The start through the simulator, then through the node and ros-sim, then the replay.
fn same_run(tag: &str, domain: &str, start: &str, law: &[&str]) {
    let d = dir(tag);
    let config = d.join("robot.toml");
    std::fs::write(&config, CONFIG).unwrap();
    let config = config.to_str().unwrap();
    // The simulator.
    let sim_out = d.join("sim");
    let mut args = vec![
        "simulate",
        "--config",
        config,
        "--start",
        start,
        "--measure",
        "images",
    ];
    args.extend(["--dt", "0.1", "--json", "--out", sim_out.to_str().unwrap()]);
    args.extend(law);
    let simulated_run = run(&args);
    let csv_path = std::fs::read_dir(&sim_out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "csv") && p.to_string_lossy().contains("run"))
        .expect("the simulator's run CSV");
    let sim_rows = simulated(&csv_path);
    // The robot: the node driving ros-sim in lockstep, one exact unicycle step a period.
    let target = d.join("target");
    let o = bin()
        .args(["render", "--pose", "0,0,0", "--samples", "2", "--out"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success());
    let png = target.join("frame_0000.png");
    let bag_path = d.join("robot.mcap");
    let net = ["--localhost", "--domain", domain, "--config", config];
    let robot = ros_sim(start, &net);
    let mut node_args = vec![
        "ros",
        "--target",
        png.to_str().unwrap(),
        "--exit-when-finished",
    ];
    node_args.extend(["--record", bag_path.to_str().unwrap()]);
    node_args.extend(net);
    node_args.extend(law);
    let (report, err) = finish(spawn(&node_args), Duration::from_secs(900));
    let report = report.unwrap_or_else(|| panic!("the node gave no report: {err}"));
    let (robot, err) = finish(robot, Duration::from_secs(30));
    let robot = robot.unwrap_or_else(|| panic!("ros-sim gave no report: {err}"));
    eprintln!("node: {report}\nros-sim: {robot}");
    let node_rows = recorded(&bag_path);
    // The same phases, the same commands, the same end.
    assert_eq!(sequence(&sim_rows), sequence(&node_rows));
    assert_same_commands(&sim_rows, &node_rows, "simulator against node");
    let fin = &simulated_run["runs"][0]["final"];
    let gap = (fin["x"].as_f64().unwrap() - robot["final_x"].as_f64().unwrap())
        .hypot(fin["y"].as_f64().unwrap() - robot["final_y"].as_f64().unwrap());
    eprintln!(
        "phases {:?}; final poses {:.2e} m apart",
        sequence(&sim_rows),
        gap
    );
    assert!(gap <= 1e-3, "final poses {:.3} mm apart", gap * 1e3);
    // The replay of the recording: the same commands again.
    let replay_out = d.join("replay");
    let mut replay_args = vec!["replay", bag_path.to_str().unwrap(), "--config", config];
    replay_args.extend(["--out", replay_out.to_str().unwrap()]);
    replay_args.extend(law);
    run(&replay_args);
    let replayed = replayed(&replay_out, |_| String::new());
    assert_same_commands(&node_rows, &replayed, "node against its replay");
}

#[test]
fn the_paper_law_runs_the_same_in_the_simulator_and_on_the_robot() {
    same_run("paper", "51", "0,-8,0", &["--law", "paper", "--tau", "40"]);
}

#[test]
fn the_robust_law_runs_the_same_in_the_simulator_and_on_the_robot() {
    same_run("robust", "52", "4,-7,150", &["--law", "robust"]);
}

/// The `pbvs` peer (docs/peers.md) through the same run object: simulator, node, replay.
#[test]
fn the_pbvs_peer_runs_the_same_in_the_simulator_and_on_the_robot() {
    same_run("pbvs", "56", "4,-7,150", &["--law", "pbvs"]);
}

/// The `epipolar` peer (docs/peers.md) through the same run object: simulator, node, replay.
#[test]
fn the_epipolar_peer_runs_the_same_in_the_simulator_and_on_the_robot() {
    same_run("epipolar", "57", "5,-5,45", &["--law", "epipolar"]);
}

/// The `homography` peer (docs/peers.md) through the same run object: simulator, node,
/// replay.
#[test]
fn the_homography_peer_runs_the_same_in_the_simulator_and_on_the_robot() {
    same_run("homography", "58", "5,-5,45", &["--law", "homography"]);
}

/// A taught route repeated by `omniservo repeat` (the simulator) and by `omniservo ros
/// --route` driving `ros-sim` in lockstep: every period's command equal, the same final pose.
#[test]
fn a_route_repeats_the_same_in_the_simulator_and_on_the_robot() {
    let d = dir("route");
    let config = d.join("robot.toml");
    // ros-sim renders as `teach` and `repeat` do (3×3 antialiasing).
    std::fs::write(&config, format!("{CONFIG}\n[sim]\nrender_samples = 3\n")).unwrap();
    let config = config.to_str().unwrap();
    let path = d.join("path.csv");
    std::fs::write(&path, "x,y\n0,-12\n0,-10\n2,-10\n").unwrap();
    let route = d.join("route");
    let o = bin()
        .args(["teach", "--path", path.to_str().unwrap(), "--out"])
        .arg(&route)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let route = route.to_str().unwrap();
    let sim_out = d.join("sim");
    let simulated_run = run(&[
        "repeat",
        route,
        "--json",
        "--out",
        sim_out.to_str().unwrap(),
    ]);
    assert_eq!(simulated_run["outcome"], "reached", "{simulated_run}");
    let mut r = csv::Reader::from_path(sim_out.join("repeat.csv")).unwrap();
    let sim_rows: Vec<(Row, f64, f64)> = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            let row = Row {
                phase: rec[7].to_string(),
                v: rec[4].parse().unwrap(),
                omega: rec[5].parse().unwrap(),
            };
            (row, rec[1].parse().unwrap(), rec[2].parse().unwrap())
        })
        .collect();
    let bag_path = d.join("robot.mcap");
    let net = ["--localhost", "--domain", "53", "--config", config];
    let robot = ros_sim("0,-12,0", &net);
    let mut node_args = vec!["ros", "--route", route, "--exit-when-finished"];
    node_args.extend(["--record", bag_path.to_str().unwrap()]);
    node_args.extend(net);
    let (report, err) = finish(spawn(&node_args), Duration::from_secs(600));
    let report = report.unwrap_or_else(|| panic!("the node gave no report: {err}"));
    let (robot, err) = finish(robot, Duration::from_secs(30));
    let robot = robot.unwrap_or_else(|| panic!("ros-sim gave no report: {err}"));
    eprintln!("node: {report}\nros-sim: {robot}");
    assert_eq!(report["phase"], "done", "{report}");
    // The node's commands, with the phase of the status after each.
    let node_rows = recorded_as(&bag_path, |status| {
        status["phase"].as_str().unwrap().to_string()
    });
    let sim_commands: Vec<Row> = sim_rows.iter().map(|r| r.0.clone()).collect();
    assert_eq!(sequence(&sim_commands), sequence(&node_rows));
    assert_same_commands(&sim_commands, &node_rows, "repeat against node");
    let (x, y) = (sim_rows.last().unwrap().1, sim_rows.last().unwrap().2);
    let gap =
        (x - robot["final_x"].as_f64().unwrap()).hypot(y - robot["final_y"].as_f64().unwrap());
    assert!(gap <= 1e-3, "final poses {:.3} mm apart", gap * 1e3);
    // The replay of the node's recording against the route: the same commands again.
    let replay_out = d.join("replay");
    let bag_arg = bag_path.to_str().unwrap();
    let mut replay_args = vec!["replay", bag_arg, "--route", route, "--config", config];
    replay_args.extend(["--out", replay_out.to_str().unwrap()]);
    let replayed_report = run(&replay_args);
    assert_eq!(replayed_report["phase"], "done", "{replayed_report}");
    let replayed = replayed(&replay_out, |phase| phase.to_string());
    assert_eq!(sequence(&node_rows), sequence(&replayed));
    assert_same_commands(&node_rows, &replayed, "node against its replay");
}

/// A route taught on the robot: `omniservo ros --teach` records the camera and odometry of
/// `ros-sim` while `omniservo ros --route` drives it along a route taught in the simulator;
/// "stop" on the order topic writes the route, which `omniservo repeat` then drives to its
/// end, on the drive's own odometry.
#[test]
fn a_route_taught_on_the_robot_repeats_in_the_simulator() {
    use omniservo_ros::transport::{reliable, Network, RosNode};
    use std::time::Instant;
    let d = dir("teach");
    let config = d.join("robot.toml");
    std::fs::write(&config, format!("{CONFIG}\n[sim]\nrender_samples = 3\n")).unwrap();
    let config = config.to_str().unwrap();
    let path = d.join("path.csv");
    std::fs::write(&path, "x,y\n0,-12\n0,-9.5\n").unwrap();
    let (driven, taught) = (d.join("driven"), d.join("taught"));
    let o = bin()
        .args(["teach", "--path", path.to_str().unwrap(), "--out"])
        .arg(&driven)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let net = ["--localhost", "--domain", "54", "--config", config];
    let mut teach_args = vec![
        "ros",
        "--teach",
        taught.to_str().unwrap(),
        "--exit-when-finished",
    ];
    teach_args.extend(["--status-topic", "/omniservo/teach_status"]);
    let teach_bag = d.join("teach.mcap");
    teach_args.extend(["--record", teach_bag.to_str().unwrap()]);
    teach_args.extend(net);
    let teacher = spawn(&teach_args);
    let mut orders = RosNode::new(
        "orders",
        &Network {
            domain: 54,
            only: vec![std::net::Ipv4Addr::LOCALHOST.into()],
            security: None,
        },
    )
    .unwrap();
    let order = orders
        .publisher::<String>("/omniservo/command", "std_msgs", "String", &reliable())
        .unwrap();
    let up = Instant::now();
    while up.elapsed() < Duration::from_secs(60) && order.get_subscription_count(&orders.node) == 0
    {
        std::thread::sleep(Duration::from_millis(10));
    }
    let robot = ros_sim("0,-12,0", &net);
    let mut node_args = vec![
        "ros",
        "--route",
        driven.to_str().unwrap(),
        "--exit-when-finished",
    ];
    node_args.extend(net);
    let (report, err) = finish(spawn(&node_args), Duration::from_secs(600));
    let report = report.unwrap_or_else(|| panic!("the driving node gave no report: {err}"));
    assert_eq!(report["phase"], "done", "{report}");
    let _ = finish(robot, Duration::from_secs(30));
    let _ = order.publish("stop".to_string());
    let (taught_report, err) = finish(teacher, Duration::from_secs(60));
    let taught_report =
        taught_report.unwrap_or_else(|| panic!("the teaching node gave no report: {err}"));
    eprintln!("teach node: {taught_report}");
    assert_eq!(taught_report["phase"], "done", "{taught_report}\n{err}");
    // The teaching node's recording, replayed: the same route, rebuilt.
    let rebuilt = d.join("rebuilt");
    let report = run(&[
        "replay",
        teach_bag.to_str().unwrap(),
        "--teach",
        rebuilt.to_str().unwrap(),
        "--config",
        config,
    ]);
    assert_eq!(report["phase"], "done", "{report}");
    let route_json = |dir: &Path| -> Value {
        serde_json::from_slice(&std::fs::read(dir.join("route.json")).unwrap()).unwrap()
    };
    let (live, again) = (route_json(&taught), route_json(&rebuilt));
    assert_eq!(live["key_images"], again["key_images"]);
    assert_eq!(live["legs"], again["legs"]);
    for k in 0..live["key_images"].as_array().unwrap().len() {
        let png = format!("key_{k:03}.png");
        let same =
            std::fs::read(taught.join(&png)).unwrap() == std::fs::read(rebuilt.join(&png)).unwrap();
        assert!(same, "{png} differs between the live node and its replay");
    }
    let summary = bin().args(["route"]).arg(&taught).output().unwrap();
    assert!(
        summary.status.success(),
        "{}",
        String::from_utf8_lossy(&summary.stderr)
    );
    eprintln!("{}", String::from_utf8_lossy(&summary.stdout));
    // A route taught on a robot names no world: the one ros-sim rendered.
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/../../worlds/reference.toml");
    let repeated = run(&[
        "repeat",
        taught.to_str().unwrap(),
        "--world",
        world,
        "--json",
    ]);
    eprintln!("{repeated}");
    assert_eq!(repeated["outcome"], "reached", "{repeated}");
    assert_eq!(repeated["scored_against"], "odometry");
    assert!(
        repeated["cross_track_rmse_m"].as_f64().unwrap() < 0.005,
        "{repeated}"
    );
    assert!(
        repeated["final_position_error_m"].as_f64().unwrap() < 0.01,
        "{repeated}"
    );
}
