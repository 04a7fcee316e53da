//! `omniservo ros-sim`: a simulated robot on ROS 2. It takes `geometry_msgs/Twist` on the
//! command topic, integrates the unicycle at its own rate, renders the omnidirectional image
//! at its pose and publishes it (mono8) with `nav_msgs/Odometry` (REP 103 axes in a frame at
//! the target: x along its forward axis, y to its left). In lockstep (the default)
//! simulated time advances one camera period per command received; without an answer within
//! `reply_timeout` the same instant's image goes out again. So the pair runs as fast as
//! rendering and control allow, and neither the machine's load nor a lost image changes the
//! result.

use crate::convert::from_gray;
use crate::msgs::{Header, Image, Odometry, Time, Twist};
use crate::transport::{reliable, sensor, Network, RosError, RosNode};
use omniservo::{Pose2, Unicycle, Velocity};
use omniservo_vision::Renderer;
use serde::Serialize;
use std::time::{Duration, Instant};

#[derive(Debug, Clone)]
pub struct SimOptions {
    pub network: Network,
    pub start: Pose2,
    pub image_topic: String,
    pub cmd_vel_topic: String,
    pub odom_topic: String,
    /// Images per simulated second.
    pub camera_hz: f64,
    /// Integration steps per simulated second.
    pub rate_hz: f64,
    /// Wall time to wait for a command before sending the image again (lockstep), or the
    /// command timeout after which the robot stops (real time).
    pub reply_timeout: Duration,
    /// Pace by the wall clock instead of lockstep.
    pub realtime: bool,
    /// Leave after this much wall time without any command once commands have come.
    pub quit_after: Duration,
    /// Leave after this much simulated time in any case.
    pub max_time_s: f64,
}

/// Where the robot ended.
#[derive(Debug, Clone, Serialize)]
pub struct SimReport {
    pub final_x: f64,
    pub final_y: f64,
    pub final_phi_deg: f64,
    pub position_error_m: f64,
    pub heading_error_deg: f64,
    pub sim_time_s: f64,
    pub images: usize,
    pub commands: usize,
}

/// Runs the simulated robot until `quit_after` of silence or `max_time_s`.
pub fn run_sim(renderer: &Renderer, opt: &SimOptions) -> Result<SimReport, RosError> {
    if !(opt.camera_hz > 0.0 && opt.rate_hz >= opt.camera_hz) {
        return Err(RosError::Input(format!(
            "camera rate {} Hz and integration rate {} Hz: need 0 < camera ≤ integration",
            opt.camera_hz, opt.rate_hz
        )));
    }
    let mut ros = RosNode::new("omniservo_sim", &opt.network)?;
    let cmd =
        ros.subscription::<Twist>(&opt.cmd_vel_topic, "geometry_msgs", "Twist", &reliable())?;
    let images = ros.publisher::<Image>(&opt.image_topic, "sensor_msgs", "Image", &sensor())?;
    let odom = ros.publisher::<Odometry>(&opt.odom_topic, "nav_msgs", "Odometry", &reliable())?;
    let (mut pose, mut t, mut command) = (opt.start, 0.0f64, Velocity::ZERO);
    let (mut n_images, mut n_commands) = (0usize, 0usize);
    let mut last_command = Instant::now();
    let period = 1.0 / opt.camera_hz;
    let substeps = (opt.rate_hz / opt.camera_hz).round().max(1.0) as usize;
    // Discovery: give the other node a moment to see our topics.
    std::thread::sleep(Duration::from_millis(500));
    while t < opt.max_time_s {
        let wall = Instant::now();
        let header = Header {
            stamp: Time::from_seconds(t),
            frame_id: "omni_camera".into(),
        };
        let _ = images.publish(from_gray(&renderer.render(&pose), header.clone()));
        let _ = odom.publish(odometry(&pose, command, header));
        n_images += 1;
        // Lockstep: wait for the reply to this image; real time: until the next period.
        let wait = if opt.realtime {
            Duration::from_secs_f64(period).saturating_sub(wall.elapsed())
        } else {
            opt.reply_timeout
        };
        let deadline = Instant::now() + wait;
        let mut replied = false;
        loop {
            while let Ok(Some((twist, _))) = cmd.take() {
                command = Velocity::new(twist.linear.x, twist.angular.z);
                n_commands += 1;
                last_command = Instant::now();
                replied = true;
            }
            if (replied && !opt.realtime) || Instant::now() >= deadline {
                break;
            }
            std::thread::sleep(Duration::from_micros(500));
        }
        if n_commands > 0 && last_command.elapsed() > opt.quit_after {
            break;
        }
        if !opt.realtime && !replied {
            // No answer (the node is busy, not there yet, or the image was lost): the same
            // instant again, so that a slow or lossy link never changes the simulation.
            continue;
        }
        // A base stops on its own when commands stop coming.
        if last_command.elapsed() > opt.reply_timeout {
            command = Velocity::ZERO;
        }
        for _ in 0..substeps {
            pose = Unicycle::step(&pose, command, period / substeps as f64);
        }
        t += period;
    }
    Ok(SimReport {
        final_x: pose.x,
        final_y: pose.y,
        final_phi_deg: pose.phi.to_degrees(),
        position_error_m: pose.distance_to_origin(),
        heading_error_deg: omniservo::geometry::wrap_angle(pose.phi).to_degrees().abs(),
        sim_time_s: t,
        images: n_images,
        commands: n_commands,
    })
}

fn odometry(pose: &Pose2, v: Velocity, header: Header) -> Odometry {
    let mut o = Odometry {
        header,
        child_frame_id: "base_link".into(),
        ..Odometry::default()
    };
    o.header.frame_id = "odom".into();
    o.pose.pose = crate::convert::to_rep103(pose);
    o.twist.twist = Twist::planar(v.v, v.omega);
    o
}
