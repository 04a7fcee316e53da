//! `omniservo ros`: the servo node on ROS 2. Images in (sensor_msgs/Image, mono8 / rgb8 /
//! bgr8), `geometry_msgs/Twist` out on the command topic after every image, a JSON status
//! (std_msgs/String) beside it; "teach" and "stop" arrive as std_msgs/String commands.
//! Images that stop arriving while the robot moves: the run's watchdog, in stamp time (the
//! last image's stamp plus the wall time since), holds the last command, then stops.

use crate::bag::record::{RecordCounts, RecordTopics, Recorder};
use crate::convert::{to_gray, ImageError};
use crate::intake::{quantile, Intake, IntakeCounts};
use crate::logic::NodeLogic;
use crate::msgs::{Image, Odometry, Twist};
use crate::servo::ServoNode;
use crate::transport::{reliable, sensor, Network, RosError, RosNode};
use image::GrayImage;
use serde::Serialize;
use std::time::{Duration, Instant};

/// Topics and timing of the node.
#[derive(Debug, Clone)]
pub struct ServoOptions {
    pub network: Network,
    pub image_topic: String,
    pub cmd_vel_topic: String,
    pub status_topic: String,
    pub command_topic: String,
    /// Odometry, logged in the status only (never used for control).
    pub odom_topic: Option<String>,
    /// Leave once done or stopped (after the zero Twist), instead of staying up.
    pub exit_when_finished: bool,
    /// Record what the node receives and sends to this MCAP bag.
    pub record: Option<RecordOptions>,
}

/// `--record OUT.mcap`: where, and how many images to keep.
#[derive(Debug, Clone)]
pub struct RecordOptions {
    pub path: std::path::PathBuf,
    /// Every n-th image is recorded (1: all; a decimated bag does not replay to the same
    /// commands).
    pub image_every: usize,
}

/// What the node measured of itself, printed when it leaves.
#[derive(Debug, Clone, Serialize)]
pub struct ServoReport {
    pub phase: &'static str,
    pub reason: Option<String>,
    pub images: usize,
    pub rejected: usize,
    pub commands: usize,
    /// From taking an image off the topic to publishing its Twist, milliseconds.
    pub latency_ms_median: Option<f64>,
    pub latency_ms_p90: Option<f64>,
    pub latency_ms_p99: Option<f64>,
    /// Commands per second of wall time while controlling.
    pub control_rate_hz: Option<f64>,
    pub last_odometry: Option<[f64; 3]>,
    /// What became of every image taken off the topic (the status topic's `intake`).
    pub intake: IntakeCounts,
    /// What the recording holds, when the node recorded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recorded: Option<RecordCounts>,
}

/// Runs the homing node until it finishes (with `exit_when_finished`) or forever.
pub fn run_servo(
    mut servo: ServoNode,
    target: Option<GrayImage>,
    opt: &ServoOptions,
) -> Result<ServoReport, RosError> {
    if let Some(t) = &target {
        servo.set_target(t.clone());
    }
    run_node(servo, target.as_ref(), opt)
}

/// Runs a node's logic (homing, or a route) until it finishes (with `exit_when_finished`)
/// or forever; `target`, a target image given up front, goes into the recording.
pub fn run_node<N: NodeLogic>(
    mut servo: N,
    target: Option<&GrayImage>,
    opt: &ServoOptions,
) -> Result<ServoReport, RosError> {
    let mut ros = RosNode::new("omniservo", &opt.network)?;
    let images = ros.subscription::<Image>(&opt.image_topic, "sensor_msgs", "Image", &sensor())?;
    let commands =
        ros.subscription::<String>(&opt.command_topic, "std_msgs", "String", &reliable())?;
    let odom = match &opt.odom_topic {
        Some(t) => Some(ros.subscription::<Odometry>(t, "nav_msgs", "Odometry", &reliable())?),
        None => None,
    };
    let mut recorder = match &opt.record {
        Some(r) => Some(
            Recorder::create(&r.path, &record_topics(opt), r.image_every)
                .map_err(RosError::Input)?,
        ),
        None => None,
    };
    let cmd_vel =
        ros.publisher::<Twist>(&opt.cmd_vel_topic, "geometry_msgs", "Twist", &reliable())?;
    let status = ros.publisher::<String>(&opt.status_topic, "std_msgs", "String", &reliable())?;
    if let (Some(t), Some(rec)) = (target, recorder.as_mut()) {
        rec.target(t);
    }
    let mut report = ServoReport {
        phase: servo.phase_name(),
        reason: None,
        images: 0,
        rejected: 0,
        commands: 0,
        latency_ms_median: None,
        latency_ms_p90: None,
        latency_ms_p99: None,
        control_rate_hz: None,
        last_odometry: None,
        intake: IntakeCounts::default(),
        recorded: None,
    };
    let mut intake = Intake::default();
    let (mut latencies, mut first_command, mut last_image) = (Vec::new(), None, Instant::now());
    // The clock the run reads: the newest image's stamp, and the wall time since it.
    let mut last_stamp: Option<f64> = None;
    let now = |last_stamp: Option<f64>, last_image: Instant| {
        last_stamp.map(|s| s + last_image.elapsed().as_secs_f64())
    };
    let log = |text: &str| eprintln!("omniservo ros: {text}");
    let send = |twist: Twist, rec: &mut Option<Recorder>| {
        let _ = cmd_vel.publish(twist);
        if let Some(r) = rec.as_mut() {
            r.command(&twist);
        }
    };
    let publish_status = |text: String, intake: &Intake, rec: &mut Option<Recorder>| {
        let text = with_intake(&text, &intake.counts());
        if let Some(r) = rec.as_mut() {
            r.status(&text);
        }
        let _ = status.publish(text);
    };
    loop {
        while let Ok(Some((cmd, _))) = commands.take() {
            if let Some(r) = recorder.as_mut() {
                r.order(&cmd);
            }
            match cmd.trim() {
                "stop" => {
                    let stamp = now(last_stamp, last_image).unwrap_or(0.0);
                    if let Some(v) = servo.stop(stamp, "stop requested") {
                        send(Twist::planar(v.v, v.omega), &mut recorder);
                    }
                }
                other => {
                    if let Err(known) = servo.order(other) {
                        log(&format!("unknown command '{other}' ({known})"));
                    }
                }
            }
        }
        if let Some(o) = &odom {
            while let Ok(Some((m, _))) = o.take() {
                if let Some(r) = recorder.as_mut() {
                    r.odometry(&m);
                }
                let p = m.pose.pose;
                report.last_odometry = Some([p.position.x, p.position.y, p.orientation.to_yaw()]);
                servo.odometry(m.header.stamp.seconds(), crate::convert::from_rep103(&p));
            }
        }
        // The newest image only: a late one is worth nothing to a controller.
        let mut newest = None;
        while let Ok(Some((m, info))) = images.take() {
            let (taken, publisher) = (Instant::now(), info.publisher_gid());
            let stamp = m.header.stamp.seconds();
            intake.received(publisher.as_bytes(), (m.width, m.height), stamp);
            if !intake.from_camera(publisher.as_bytes(), taken) {
                continue;
            }
            if newest.is_some() {
                intake.superseded();
            }
            newest = Some((m, taken));
        }
        let moving = servo.is_moving();
        match newest {
            Some((msg, received)) => {
                report.images += 1;
                if let Some(r) = recorder.as_mut() {
                    r.image(&msg);
                }
                match to_gray(&msg).and_then(|g| check_size(g, &servo)) {
                    Err(e) => {
                        report.rejected += 1;
                        intake.rejected(&e);
                        log(&format!("image rejected: {e}"));
                        let text = format!("{{\"rejected\": {:?}}}", e.to_string());
                        publish_status(text, &intake, &mut recorder);
                    }
                    Ok(gray) => {
                        let stamp = msg.header.stamp.seconds();
                        last_stamp = Some(stamp);
                        match servo.on_image(&gray, stamp) {
                            Some(v) => {
                                send(Twist::planar(v.v, v.omega), &mut recorder);
                                let ms = received.elapsed().as_secs_f64() * 1e3;
                                latencies.push(ms);
                                intake.answered(ms);
                                report.commands += 1;
                                first_command.get_or_insert_with(Instant::now);
                            }
                            None => intake.unanswered(servo.phase_name()),
                        }
                        publish_status(servo.status_json(), &intake, &mut recorder);
                    }
                }
                // The watchdog counts from when the node is ready for the next image: a long
                // first frame (matching) is not a gap in the stream.
                last_image = Instant::now();
            }
            None if moving => {
                let due = now(last_stamp, last_image).map_or(Vec::new(), |t| servo.watchdog(t));
                for v in &due {
                    send(Twist::planar(v.v, v.omega), &mut recorder);
                    report.commands += 1;
                }
                if !due.is_empty() {
                    log(servo.reason().as_deref().unwrap_or("no image"));
                    publish_status(servo.status_json(), &intake, &mut recorder);
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            None => std::thread::sleep(Duration::from_millis(1)),
        }
        if opt.exit_when_finished && servo.is_finished() {
            // Let the last messages reach their readers.
            std::thread::sleep(Duration::from_millis(500));
            break;
        }
    }
    if let Some(r) = recorder {
        report.recorded = Some(r.finish().map_err(RosError::Input)?);
    }
    report.phase = servo.phase_name();
    report.reason = servo.reason();
    report.latency_ms_median = quantile(&mut latencies, 0.5);
    report.latency_ms_p90 = quantile(&mut latencies, 0.9);
    report.latency_ms_p99 = quantile(&mut latencies, 0.99);
    report.intake = intake.counts();
    report.control_rate_hz = first_command.map(|t: Instant| {
        report.commands.saturating_sub(1) as f64 / t.elapsed().as_secs_f64().max(1e-9)
    });
    Ok(report)
}

/// A status document with the intake's counts beside the logic's fields.
fn with_intake(status: &str, intake: &IntakeCounts) -> String {
    let mut doc: serde_json::Value = serde_json::from_str(status).unwrap_or_default();
    if let (Some(map), Ok(counts)) = (doc.as_object_mut(), serde_json::to_value(intake)) {
        map.insert("intake".into(), counts);
    }
    doc.to_string()
}

/// The picture, if it has the camera model's size.
fn check_size(img: GrayImage, servo: &impl NodeLogic) -> Result<GrayImage, ImageError> {
    let want = servo.image_size();
    if img.dimensions() != want {
        return Err(ImageError::Dimensions {
            got: img.dimensions(),
            want,
        });
    }
    Ok(img)
}

fn record_topics(opt: &ServoOptions) -> RecordTopics {
    RecordTopics {
        image: opt.image_topic.clone(),
        cmd_vel: opt.cmd_vel_topic.clone(),
        status: opt.status_topic.clone(),
        command: opt.command_topic.clone(),
        odom: opt.odom_topic.clone().unwrap_or_else(|| "/odom".into()),
    }
}
