//! `omniservo ros` and `omniservo ros-sim` (feature `ros2`): the configuration of the two
//! ROS 2 nodes from the same TOML and flags as `simulate`, and their reports as JSON. The
//! servo node (and `replay`) reads the file's `[robot]` table alone, as a [`RobotConfig`];
//! `ros-sim`, the simulated robot, reads the whole simulator configuration.

use crate::args::{RosArgs, RosNetworkArgs, RosSimArgs, ServoArgs};
use crate::error::CliError;
use image::GrayImage;
use omniservo_config::RobotConfig;
use omniservo_ros::security::{self, SecurityFlags};
use omniservo_ros::{
    Network, RecordOptions, RosError, ServoNode, ServoOptions, ServoParams, SimOptions,
};
use omniservo_vision::{RenderedScene, Renderer};
use std::path::Path;
use std::time::Duration;

/// A robot camera's nominal frame period (10 Hz), seconds: the first command's period, and
/// that of an image whose stamp repeats.
pub(crate) const CAMERA_PERIOD_S: f64 = 0.1;

/// The ROS domain: the flag's, else ROS_DOMAIN_ID's, else 0.
pub(crate) fn domain(flag: Option<u16>) -> u16 {
    let env = std::env::var("ROS_DOMAIN_ID")
        .ok()
        .and_then(|d| d.parse().ok());
    flag.or(env).unwrap_or(0)
}

/// Where a node joins: its domain, interfaces and SROS2 enclave (`default_enclave` unless
/// the flags or ROS_SECURITY_ENCLAVE_OVERRIDE name another).
fn network(net: &RosNetworkArgs, default_enclave: &str) -> Result<Network, CliError> {
    crate::large_buffers::keep_mapped();
    let flags = SecurityFlags {
        keystore: net.keystore.clone(),
        enclave: net.enclave.clone(),
    };
    let resolved = security::resolve(&flags, |k| std::env::var(k).ok(), default_enclave)
        .map_err(|e| CliError::bad(e.to_string()))?;
    if let Some(w) = &resolved.warning {
        eprintln!("warning: {w}");
    }
    Ok(Network {
        domain: domain(net.domain),
        only: if net.localhost {
            vec![std::net::Ipv4Addr::LOCALHOST.into()]
        } else {
            Vec::new()
        },
        security: resolved.enclave,
    })
}

fn ros_error(e: RosError) -> CliError {
    match e {
        RosError::Input(m) | RosError::Name(m, _) => CliError::bad(m),
        e => CliError::Failed(e.to_string()),
    }
}

pub fn seconds(name: &str, v: f64) -> Result<Duration, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(CliError::bad(format!("--{name} {v}: must be > 0 s")))
    }
}

pub fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| CliError::io("cannot encode JSON", e))?;
    crate::output::print_document(&text)
}

/// The servo node's setup from the robot's configuration and the law's flags (`ros` and
/// `replay`); the flags are written into `robot`, which then describes what the node runs.
pub fn servo_params(robot: &mut RobotConfig, a: &ServoArgs) -> Result<ServoParams, CliError> {
    if let Some(t) = a.tau {
        robot.paper.tau = t;
    }
    if !a.phi1_deg.is_finite() {
        return Err(CliError::bad(format!(
            "--phi1-deg {}: must be finite",
            a.phi1_deg
        )));
    }
    seconds("image-timeout", a.image_timeout)?;
    robot.law = a.law.kind();
    robot.estimator = a.estimator.estimator();
    robot.validate().map_err(|e| CliError::bad(e.to_string()))?;
    // The robot's frames are images: their pre-motion (1 m unless set).
    let run = robot.run(
        a.phi1_deg.to_radians(),
        true,
        CAMERA_PERIOD_S,
        a.image_timeout,
    );
    run.validate()
        .map_err(|e| CliError::bad(format!("robot: {e}")))?;
    Ok(ServoParams {
        camera: robot.camera(),
        run,
        frontend: robot.frontend.clone(),
    })
}

/// A target image from a file, of the camera's size.
pub fn target_image(path: &Path, (width, height): (u32, u32)) -> Result<GrayImage, CliError> {
    let img = image::open(path)
        .map_err(|e| {
            CliError::bad(format!(
                "cannot read target image '{}': {e}",
                path.display()
            ))
        })?
        .to_luma8();
    if img.dimensions() != (width, height) {
        return Err(CliError::bad(format!(
            "target image '{}' is {}×{}, the camera's images are {width}×{height}",
            path.display(),
            img.width(),
            img.height(),
        )));
    }
    Ok(img)
}

/// `omniservo ros`.
pub fn run_servo(a: &RosArgs) -> Result<(), CliError> {
    let mut robot = crate::config::robot_config(
        a.net.config.as_deref(),
        a.net.camera,
        a.net.calibration.as_deref(),
    )?;
    let params = servo_params(&mut robot, &a.servo)?;
    if let Some(dir) = &a.route {
        return run_route(a, dir, &robot, &params);
    }
    if let Some(dir) = &a.teach {
        let node = teach_node(dir, &robot, &params);
        let mut opt = servo_options(a)?;
        opt.odom_topic = Some(a.net.odom_topic.clone());
        let report = omniservo_ros::run_node(node, None, &opt).map_err(ros_error)?;
        return print_json(&report);
    }
    let size = params.camera.size();
    let target = match &a.target {
        Some(path) => Some(target_image(path, size)?),
        None => None,
    };
    if a.record_images_every == 0 {
        return Err(CliError::bad("--record-images-every 0: must be at least 1"));
    }
    let opt = servo_options(a)?;
    let report =
        omniservo_ros::run_servo(ServoNode::new(params), target, &opt).map_err(ros_error)?;
    print_json(&report)
}

/// The node's topics and recording, from its flags.
fn servo_options(a: &RosArgs) -> Result<ServoOptions, CliError> {
    Ok(ServoOptions {
        network: network(&a.net, "/omniservo/servo")?,
        image_topic: a.net.image_topic.clone(),
        cmd_vel_topic: a.net.cmd_vel_topic.clone(),
        status_topic: a.status_topic.clone(),
        command_topic: a.command_topic.clone(),
        odom_topic: (a.log_odom || a.record.is_some()).then(|| a.net.odom_topic.clone()),
        exit_when_finished: a.exit_when_finished,
        record: a.record.as_ref().map(|path| RecordOptions {
            path: path.clone(),
            image_every: a.record_images_every,
        }),
    })
}

/// `omniservo ros --route DIR`: the node repeats a taught route.
fn run_route(
    a: &RosArgs,
    dir: &Path,
    robot: &RobotConfig,
    params: &ServoParams,
) -> Result<(), CliError> {
    let run = route_run(dir, robot, params, a.reverse)?;
    if a.record_images_every == 0 {
        return Err(CliError::bad("--record-images-every 0: must be at least 1"));
    }
    let node = omniservo_ros::RouteNode::new(run, a.join, CAMERA_PERIOD_S, a.servo.image_timeout);
    let report = omniservo_ros::run_node(node, None, &servo_options(a)?).map_err(ros_error)?;
    print_json(&report)
}

/// The run of a route on the robot (`ros --route`, `replay --route`): its key images checked
/// against the camera, the robot's limits capping the route's speed and turn rate.
pub(crate) fn route_run(
    dir: &Path,
    robot: &RobotConfig,
    params: &ServoParams,
    reverse: bool,
) -> Result<omniservo_route::RouteRun, CliError> {
    use omniservo::route::{Direction, RepeatParams};
    let route = omniservo_route::Route::load(dir).map_err(|e| CliError::bad(e.to_string()))?;
    let want = params.camera.size();
    if let Some(k) = route.key_images.iter().position(|k| k.dimensions() != want) {
        return Err(CliError::bad(format!(
            "route '{}': key image {k} is {:?}, the robot's camera takes {want:?}",
            dir.display(),
            route.key_images[k].dimensions()
        )));
    }
    let direction = if reverse {
        Direction::Reverse
    } else {
        Direction::Forward
    };
    let mut repeat = RepeatParams::default();
    let limits = robot.limits.or(omniservo_config::ROBOT_LIMITS);
    let f = &mut repeat.follower;
    f.speed = limits.v_max.map_or(f.speed, |v| f.speed.min(v));
    f.omega_max = limits.omega_max.map_or(f.omega_max, |w| f.omega_max.min(w));
    let start = omniservo_route::RouteRun::start_of(&route, direction);
    omniservo_route::RouteRun::new(route, direction, params.camera.clone(), start, repeat)
        .map_err(|e| CliError::bad(format!("route '{}': {e}", dir.display())))
}

/// The node that teaches a route into `dir` (`ros --teach`, `replay --teach`).
pub(crate) fn teach_node(
    dir: &Path,
    robot: &RobotConfig,
    params: &ServoParams,
) -> omniservo_ros::TeachNode {
    let teacher = omniservo_route::Teacher::new(robot.camera.clone(), Default::default());
    omniservo_ros::TeachNode::new(
        teacher,
        params.camera.size(),
        CAMERA_PERIOD_S,
        dir.to_path_buf(),
    )
}

/// `omniservo ros-sim`.
pub fn run_sim(a: &RosSimArgs) -> Result<(), CliError> {
    let mut c = match a.net.config.as_deref() {
        Some(path) => crate::config::load_config(path)?,
        None => omniservo_sim::Config::default(),
    };
    crate::config::apply_camera(
        &mut c.robot.camera,
        a.net.camera,
        a.net.calibration.as_deref(),
    )?;
    c.validate()?;
    let room = match &a.world {
        Some(path) => {
            omniservo_sim::World::load(path)
                .map_err(|e| CliError::bad(e.to_string()))?
                .room
        }
        None => omniservo_sim::images::room3(&c),
    };
    let mut renderer = Renderer::new(RenderedScene {
        room,
        camera: c.camera(),
        camera_height: c.sim.camera_height,
    });
    renderer.samples = c.sim.render_samples;
    let start = crate::simulate::start_pose("--start", a.start, &c)?;
    let opt = SimOptions {
        network: network(&a.net, "/omniservo/robot")?,
        start,
        image_topic: a.net.image_topic.clone(),
        cmd_vel_topic: a.net.cmd_vel_topic.clone(),
        odom_topic: a.net.odom_topic.clone(),
        camera_hz: a.camera_hz,
        rate_hz: a.rate_hz,
        reply_timeout: seconds("reply-timeout", a.reply_timeout)?,
        realtime: a.realtime,
        quit_after: seconds("quit-after", a.quit_after)?,
        max_time_s: a.max_time,
    };
    let report = omniservo_ros::run_sim(&renderer, &opt).map_err(ros_error)?;
    print_json(&report)
}
