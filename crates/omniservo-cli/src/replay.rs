//! `omniservo replay BAG` (feature `ros2`): a bag through the servo node with the same
//! configuration and flags as `omniservo ros`; what it would have commanded to stdout (JSON)
//! and, with `--out DIR`, per image to `commands.csv` and `status.jsonl`, with the figures,
//! summary and report of `simulate --out` (the belief against the bag's odometry).

use crate::args::ReplayArgs;
use crate::config::robot_config;
use crate::error::CliError;
use crate::output::{figures, json};
use crate::ros::{print_json, servo_params, target_image};
use crate::simulate::Job;
use omniservo::run::Phase as RunPhase;
use omniservo::Pose2;
use omniservo_config::RobotConfig;
use omniservo_record::{ImageRecord, Outcome, Phi1Mode, RunFailure, RunResult, Sample};
use omniservo_ros::replay::{replay, Replay, ReplayOptions, ReplayRow, TargetSource};
use omniservo_ros::{Phase as NodePhase, ServoNode};
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// What `replay` prints.
#[derive(Debug, Serialize)]
struct ReplayReport {
    bag: String,
    images: usize,
    commands: usize,
    phase: NodePhase,
    reason: Option<String>,
    /// Images through the node per second of wall time (decoding included).
    images_per_second: f64,
    /// The bag's fault, when one ended the replay early.
    error: Option<String>,
}

/// `omniservo replay`.
pub fn run(a: &ReplayArgs) -> Result<(), CliError> {
    if crate::replay_node::run(a)? {
        return Ok(());
    }
    let mut robot = robot_config(a.config.as_deref(), a.camera, a.calibration.as_deref())?;
    let params = servo_params(&mut robot, &a.servo)?;
    let size = params.camera.size();
    let target = match (&a.target, a.target_stamp) {
        (Some(path), _) => TargetSource::Image(target_image(path, size)?),
        (None, Some(t)) if t.is_finite() => TargetSource::Stamp(t),
        (None, Some(t)) => {
            return Err(CliError::bad(format!("--target-stamp {t}: must be finite")))
        }
        (None, None) => TargetSource::Recorded,
    };
    if a.start_stamp.is_some_and(|s| !s.is_finite()) {
        return Err(CliError::bad("--start-stamp: must be finite"));
    }
    let opt = ReplayOptions {
        image_topic: a.image_topic.clone(),
        command_topic: a.command_topic.clone(),
        odom_topic: a.odom_topic.clone(),
        target,
        start_stamp: a.start_stamp,
    };
    let clock = Instant::now();
    let result = replay(&a.bag, ServoNode::new(params), &opt);
    let elapsed = clock.elapsed().as_secs_f64();
    if let Some(dir) = &a.out {
        write_out(dir, &result, &robot)?;
    }
    let last = result.rows.last().map(|r| &r.status);
    let report = ReplayReport {
        bag: a.bag.display().to_string(),
        images: result.images,
        commands: result.rows.iter().filter(|r| r.command.is_some()).count(),
        phase: last.map_or(NodePhase::WaitingForTarget, |s| s.phase),
        reason: last.and_then(|s| s.reason.clone()),
        images_per_second: result.images as f64 / elapsed.max(1e-9),
        error: result.error.as_ref().map(ToString::to_string),
    };
    print_json(&report)?;
    match result.error {
        Some(e) => Err(CliError::bad(e.to_string())),
        None => Ok(()),
    }
}

fn write_out(dir: &Path, r: &Replay, robot: &RobotConfig) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", dir.display()), e))?;
    write_commands(&dir.join("commands.csv"), &r.rows)?;
    write_status(&dir.join("status.jsonl"), &r.rows)?;
    let run = run_result(r);
    if run.samples.is_empty() {
        return Ok(());
    }
    let runs = [run];
    figures::write_all(dir, &runs, robot)?;
    let job = Job {
        start: runs[0].start,
        phi1: runs[0].phi1,
        paper: None,
    };
    json::write(
        &dir.join("summary.json"),
        &json::document(&Replayed { robot }, &[job], &runs, &[]),
    )?;
    omniservo_report::html::write_report(dir).map_err(|e| CliError::Failed(e.to_string()))?;
    Ok(())
}

/// The configuration a replay ran, as its summary writes it: the robot's table alone.
#[derive(Serialize)]
struct Replayed<'a> {
    robot: &'a RobotConfig,
}

fn write_commands(path: &Path, rows: &[ReplayRow]) -> Result<(), CliError> {
    let err = |e: csv::Error| CliError::io(&format!("cannot write '{}'", path.display()), e);
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    w.write_record(["stamp", "v", "omega", "phase"])
        .map_err(err)?;
    for row in rows {
        if let Some(c) = row.command {
            let phase = serde_json::to_value(row.status.phase).unwrap_or_default();
            w.write_record([
                format!("{}", row.stamp),
                format!("{}", c.v),
                format!("{}", c.omega),
                phase.as_str().unwrap_or("").to_string(),
            ])
            .map_err(err)?;
        }
    }
    w.flush()
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}

/// One line per image (and per order that stopped the node): its stamp and the node's status.
fn write_status(path: &Path, rows: &[ReplayRow]) -> Result<(), CliError> {
    let err = |e: std::io::Error| CliError::io(&format!("cannot write '{}'", path.display()), e);
    let file = std::fs::File::create(path).map_err(err)?;
    let mut w = std::io::BufWriter::new(file);
    for row in rows {
        #[derive(Serialize)]
        struct Line<'a> {
            stamp: f64,
            #[serde(flatten)]
            status: &'a omniservo_ros::Status,
        }
        let line = serde_json::to_string(&Line {
            stamp: row.stamp,
            status: &row.status,
        })
        .map_err(|e| CliError::io("cannot encode JSON", e))?;
        writeln!(w, "{line}").map_err(err)?;
    }
    w.flush().map_err(err)
}

/// The replay as a run's record, so that its figures and report apply: each period through
/// the one mapping the simulator uses (`Sample::of`), the "true" pose the bag's odometry
/// (NaN without one), never the node's belief.
fn run_result(r: &Replay) -> RunResult {
    let control_start = r
        .rows
        .iter()
        .find_map(|row| row.status.t.map(|t| row.stamp - t))
        .unwrap_or_else(|| r.rows.first().map_or(0.0, |row| row.stamp));
    let samples: Vec<Sample> = r
        .rows
        .iter()
        .filter(|row| row.command.is_some())
        .filter_map(|row| {
            let period = row.period.as_ref()?;
            let pose = odometry_at(&r.odometry, row.stamp);
            Some(Sample::of(period, row.stamp - control_start, pose))
        })
        .collect();
    let nan = Pose2 {
        x: f64::NAN,
        y: f64::NAN,
        phi: f64::NAN,
    };
    let last = r.rows.last().map(|row| &row.status);
    let done = last.is_some_and(|s| s.phase == NodePhase::Run(RunPhase::Done));
    RunResult {
        start: samples.first().map_or(nan, |s| s.pose),
        phi1: Phi1Mode::Zero,
        final_pose: samples.last().map_or(nan, |s| s.pose),
        switch_time: None,
        tracking_mse: None,
        outcome: if done {
            Outcome::Reached
        } else {
            Outcome::Failed
        },
        failure: last
            .and_then(|s| {
                let kind = s.reason_kind.unwrap_or("node");
                let reason = s.reason.clone()?;
                Some(RunFailure::Node { kind, reason })
            })
            .filter(|_| !done),
        phi1_estimated: None,
        centre_offset_px: None,
        motion: omniservo_record::MotionScore::of(&samples),
        samples,
        image: ImageRecord::default(),
    }
}

/// The odometry pose nearest in stamp (NaN when the bag has none).
fn odometry_at(odometry: &[(f64, Pose2)], stamp: f64) -> Pose2 {
    odometry
        .iter()
        .min_by(|a, b| (a.0 - stamp).abs().total_cmp(&(b.0 - stamp).abs()))
        .map_or(
            Pose2 {
                x: f64::NAN,
                y: f64::NAN,
                phi: f64::NAN,
            },
            |&(_, p)| p,
        )
}
