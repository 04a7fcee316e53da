//! `omniservo ros` and `omniservo ros-sim` (feature `ros2`) in separate processes over DDS on
//! loopback: the pair reaches the target from a Table 1 start with the paper's law and from
//! behind the robot with the robust law, a cut image stream stops the robot with one zero
//! Twist once the fail-safe's hold has passed, and malformed images are refused with a logged reason.
//! Each test has its own ROS domain so that they can run at the same time.

use omniservo_ros::msgs::{Header, Image, Twist};
use omniservo_ros::transport::{reliable, sensor, Network, RosNode};
mod nodes;

use nodes::{bin, finish, spawn};
use serde_json::Value;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("omniservo-ros-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The target image: the room from the origin, as ros-sim renders it.
fn target_png(tag: &str) -> PathBuf {
    let dir = tmp(tag);
    let o = bin()
        .args(["render", "--pose", "0,0,0", "--samples", "2", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join("frame_0000.png")
}

/// The test's own node on the loopback interface of `domain`.
fn loopback(name: &str, domain: u16) -> RosNode {
    let net = Network {
        domain,
        only: vec![std::net::Ipv4Addr::LOCALHOST.into()],
        security: None,
    };
    RosNode::new(name, &net).unwrap()
}

/// `ros-sim` from `start` and `ros` with `node_args` on `domain`, in lockstep: the node's
/// report and the simulator's.
fn pair(tag: &str, domain: &str, start: &str, node_args: &[&str]) -> (Value, Value) {
    let target = target_png(tag);
    let sim = spawn(&[
        "ros-sim",
        "--localhost",
        "--domain",
        domain,
        "--start",
        start,
        "--quit-after",
        "3",
    ]);
    let mut args = vec![
        "ros",
        "--localhost",
        "--domain",
        domain,
        "--target",
        target.to_str().unwrap(),
        "--exit-when-finished",
    ];
    args.extend(node_args);
    let (report, err) = finish(spawn(&args), Duration::from_secs(900));
    let report = report.unwrap_or_else(|| panic!("the node gave no report: {err}"));
    eprintln!("node: {report}");
    let (sim, err) = finish(sim, Duration::from_secs(30));
    let sim = sim.unwrap_or_else(|| panic!("the simulator gave no report: {err}"));
    eprintln!("sim: {sim}");
    (report, sim)
}

#[test]
fn the_pair_reaches_the_target_on_loopback() {
    let (report, sim) = pair("pair", "41", "0,-8,0", &["--law", "paper", "--tau", "40"]);
    assert_eq!(report["phase"], "done", "{report}");
    let e = sim["position_error_m"].as_f64().unwrap();
    assert!(e <= 0.03, "ended {:.2} cm from the target", 100.0 * e);
    assert!(sim["heading_error_deg"].as_f64().unwrap() <= 0.5, "{sim}");
    assert!(report["latency_ms_median"].as_f64().is_some());
}

/// The robust law on the robot, from a start the paper's law cannot reach: the target
/// behind it. (Measured: 0.31 cm and 0.197° off; the bound on the heading leaves a margin
/// over the simulator's 0.05° through pictures, which has no command limits.)
#[test]
fn the_robust_law_reaches_a_target_behind_the_robot_on_loopback() {
    let (report, sim) = pair("robust", "44", "4,-7,150", &["--law", "robust"]);
    assert_eq!(report["phase"], "done", "{report}");
    let e = sim["position_error_m"].as_f64().unwrap();
    assert!(e <= 0.01, "ended {:.2} cm from the target", 100.0 * e);
    assert!(sim["heading_error_deg"].as_f64().unwrap() <= 0.3, "{sim}");
}

#[test]
fn a_cut_image_stream_stops_the_robot() {
    let target = target_png("cut");
    let domain = "42";
    let mut net = loopback("watcher", 42);
    let twists = net
        .subscription::<Twist>("/cmd_vel", "geometry_msgs", "Twist", &reliable())
        .unwrap();
    let images = net
        .subscription::<Image>("/camera/image_raw", "sensor_msgs", "Image", &sensor())
        .unwrap();
    // Five simulated seconds of images, then the simulator leaves: the stream is cut.
    let sim = spawn(&[
        "ros-sim",
        "--localhost",
        "--domain",
        domain,
        "--start",
        "0,-8,0",
        "--max-time",
        "5",
    ]);
    let node = spawn(&[
        "ros",
        "--localhost",
        "--domain",
        domain,
        "--target",
        target.to_str().unwrap(),
        "--image-timeout",
        "0.5",
        "--exit-when-finished",
    ]);
    let (mut last_image, mut last_twist): (Option<Instant>, Option<(Instant, Twist)>) =
        (None, None);
    let mut moving = false;
    let start = Instant::now();
    let mut node = Some(node);
    while start.elapsed() < Duration::from_secs(120) {
        while let Ok(Some(_)) = images.take() {
            last_image = Some(Instant::now());
        }
        while let Ok(Some((t, _))) = twists.take() {
            moving |= t.linear.x != 0.0;
            last_twist = Some((Instant::now(), t));
        }
        if node.as_mut().unwrap().try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    // The node has left: its last Twist (the zero) is in flight or here; wait for it.
    let gone = Instant::now();
    while gone.elapsed() < Duration::from_secs(5)
        && last_twist
            .as_ref()
            .is_none_or(|(_, t)| *t != Twist::planar(0.0, 0.0))
    {
        while let Ok(Some((t, _))) = twists.take() {
            last_twist = Some((Instant::now(), t));
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let (report, err) = finish(node.take().unwrap(), Duration::from_secs(5));
    let _ = finish(sim, Duration::from_secs(10));
    let report = report.unwrap_or_else(|| panic!("no report: {err}"));
    eprintln!("{report}");
    assert!(moving, "the robot never moved");
    assert_eq!(report["phase"], "stopped", "{report}");
    assert!(
        report["reason"].as_str().unwrap().contains("no frame"),
        "{report}"
    );
    let (at, twist) = last_twist.expect("no Twist seen");
    assert_eq!(twist, Twist::planar(0.0, 0.0), "the last command moves");
    let gap = at
        .duration_since(last_image.expect("no image seen"))
        .as_secs_f64();
    // The watchdog's first miss after 0.5 s, one each 0.1 s after, the stop once the
    // fail-safe's 1 s hold has passed: 1.1 s, with a margin for the two processes.
    assert!(
        (1.0..1.1 + 0.5).contains(&gap),
        "zero Twist {gap:.2} s after the last image"
    );
}

#[test]
fn malformed_images_are_refused_with_a_reason() {
    let target = target_png("bad");
    let domain = "43";
    let mut net = loopback("feeder", 43);
    let images = net
        .publisher::<Image>("/camera/image_raw", "sensor_msgs", "Image", &sensor())
        .unwrap();
    let commands = net
        .publisher::<String>("/omniservo/command", "std_msgs", "String", &reliable())
        .unwrap();
    let status = net
        .subscription::<String>("/omniservo/status", "std_msgs", "String", &reliable())
        .unwrap();
    let node = spawn(&[
        "ros",
        "--localhost",
        "--domain",
        domain,
        "--target",
        target.to_str().unwrap(),
        "--exit-when-finished",
    ]);
    // Until the node has subscribed to both topics (discovery), bounded.
    let up = Instant::now();
    while up.elapsed() < Duration::from_secs(60)
        && (images.get_subscription_count(&net.node) == 0
            || commands.get_subscription_count(&net.node) == 0)
    {
        std::thread::sleep(Duration::from_millis(10));
    }
    // Each image, once the node has answered the last on its status topic (it takes only
    // the newest of those waiting), bounded.
    let send = |img: Image| {
        let _ = images.publish(img);
        let sent = Instant::now();
        while sent.elapsed() < Duration::from_secs(5) {
            if let Ok(Some(_)) = status.take() {
                return;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    };
    let bad = |encoding: &str, data: usize| Image {
        header: Header::default(),
        height: 768,
        width: 1024,
        encoding: encoding.into(),
        is_bigendian: 0,
        step: 1024,
        data: vec![0; data],
    };
    for _ in 0..5 {
        send(bad("32FC1", 1024 * 768));
        send(bad("mono8", 1000));
        send(Image {
            height: 10,
            width: 10,
            step: 10,
            ..bad("mono8", 100)
        });
    }
    let _ = commands.publish("stop".to_string());
    let (report, err) = finish(node, Duration::from_secs(20));
    let report = report.unwrap_or_else(|| panic!("the node gave no report: {err}"));
    eprintln!("{report}\n{err}");
    assert!(report["rejected"].as_u64().unwrap() >= 3, "{report}");
    assert_eq!(report["phase"], "stopped");
    assert!(err.contains("encoding '32FC1' is not supported"), "{err}");
    assert!(err.contains("data holds 1000 bytes"), "{err}");
    assert!(err.contains("the camera's is (1024, 768)"), "{err}");
}
