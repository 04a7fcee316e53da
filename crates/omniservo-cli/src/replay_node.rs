//! `omniservo replay BAG --route DIR` and `--teach DIR` (feature `ros2`): a bag through the
//! route node or the teaching node, as `omniservo ros --route`/`--teach` would have run it;
//! the commands and statuses to `--out`, a report on stdout (JSON).

use crate::args::ReplayArgs;
use crate::config::robot_config;
use crate::error::CliError;
use crate::ros::{print_json, route_run, servo_params, teach_node, CAMERA_PERIOD_S};
use omniservo_ros::logic::NodeLogic;
use omniservo_ros::replay_node::{replay_node, NodeReplay, NodeReplayOptions, NodeRow};
use omniservo_ros::RouteNode;
use serde::Serialize;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// What a node replay prints.
#[derive(Debug, Serialize)]
struct Report {
    bag: String,
    images: usize,
    commands: usize,
    phase: &'static str,
    reason: Option<String>,
    /// The node's last status, as its status topic carried it.
    status: serde_json::Value,
    /// The route written (`--teach`).
    route: Option<String>,
    images_per_second: f64,
    error: Option<String>,
}

/// `omniservo replay --route` or `--teach`; `false` when neither is given.
pub fn run(a: &ReplayArgs) -> Result<bool, CliError> {
    if a.route.is_none() && a.teach.is_none() {
        return Ok(false);
    }
    let mut robot = robot_config(a.config.as_deref(), a.camera, a.calibration.as_deref())?;
    let params = servo_params(&mut robot, &a.servo)?;
    if a.start_stamp.is_some_and(|s| !s.is_finite()) {
        return Err(CliError::bad("--start-stamp: must be finite"));
    }
    let opt = NodeReplayOptions {
        image_topic: a.image_topic.clone(),
        command_topic: a.command_topic.clone(),
        odom_topic: a.odom_topic.clone(),
        start_stamp: a.start_stamp,
    };
    if let Some(dir) = &a.route {
        let run = route_run(dir, &robot, &params, a.reverse)?;
        let mut node = RouteNode::new(run, a.join, CAMERA_PERIOD_S, a.servo.image_timeout);
        finish(a, &mut node, &opt, None)?;
    } else if let Some(dir) = &a.teach {
        let mut node = teach_node(dir, &robot, &params);
        finish(a, &mut node, &opt, Some(dir))?;
    }
    Ok(true)
}

/// Replays, ends a drive the bag left open (teaching: its end writes the route), writes
/// `--out` and the report.
fn finish<L: NodeLogic>(
    a: &ReplayArgs,
    node: &mut L,
    opt: &NodeReplayOptions,
    route: Option<&Path>,
) -> Result<(), CliError> {
    let clock = Instant::now();
    let mut result = replay_node(&a.bag, node, opt);
    let elapsed = clock.elapsed().as_secs_f64();
    if result.error.is_none() && route.is_some() && !node.is_finished() {
        let stamp = result.rows.last().map_or(0.0, |r| r.stamp);
        node.stop(stamp, "the bag ended");
        result.rows.push(NodeRow {
            stamp,
            command: None,
            phase: node.phase_name(),
            status: node.status_json(),
        });
    }
    if let Some(dir) = &a.out {
        write_out(dir, &result)?;
    }
    let report = Report {
        bag: a.bag.display().to_string(),
        images: result.images,
        commands: result.rows.iter().filter(|r| r.command.is_some()).count(),
        phase: node.phase_name(),
        reason: node.reason(),
        status: serde_json::from_str(&node.status_json()).unwrap_or_default(),
        route: route.map(|p| p.display().to_string()),
        images_per_second: result.images as f64 / elapsed.max(1e-9),
        error: result.error.as_ref().map(ToString::to_string),
    };
    print_json(&report)?;
    if let Some(e) = result.error {
        return Err(CliError::bad(e.to_string()));
    }
    if route.is_some() && node.phase_name() != "done" {
        return Err(CliError::Failed(format!(
            "no route written: {}",
            node.reason().unwrap_or_default()
        )));
    }
    Ok(())
}

/// `commands.csv` (stamp, v, omega, phase) and `status.jsonl` (the stamp and each status).
fn write_out(dir: &Path, r: &NodeReplay) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", dir.display()), e))?;
    let mut commands = String::from("stamp,v,omega,phase\n");
    let mut status = String::new();
    for row in &r.rows {
        if let Some(c) = row.command {
            commands += &format!("{},{},{},{}\n", row.stamp, c.v, c.omega, row.phase);
        }
        let mut line: serde_json::Value = serde_json::from_str(&row.status).unwrap_or_default();
        if let Some(map) = line.as_object_mut() {
            map.insert("stamp".into(), row.stamp.into());
        }
        status += &format!("{line}\n");
    }
    for (name, text) in [("commands.csv", commands), ("status.jsonl", status)] {
        let path = dir.join(name);
        let mut f = std::fs::File::create(&path)
            .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))?;
        f.write_all(text.as_bytes())
            .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))?;
    }
    Ok(())
}
