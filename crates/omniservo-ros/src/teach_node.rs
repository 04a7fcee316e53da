//! `omniservo ros --teach ROUTE/`: the node records a route while someone else drives the
//! robot: every image with the odometry's latest pose goes to the route's [`Teacher`] — the
//! object `omniservo teach` runs in the simulator. An image waits for the odometry of its
//! instant (interpolated between the messages stamped either side), since the two topics
//! arrive in either order. "stop" on the order topic ends the drive and writes the route
//! directory. The node sends no command.

use crate::logic::NodeLogic;
use image::GrayImage;
use omniservo::{Pose2, Velocity};
use omniservo_route::Teacher;
use serde::Serialize;
use std::collections::VecDeque;
use std::path::PathBuf;

/// Odometry messages kept, and images waiting for theirs at most.
const KEPT: usize = 64;
const WAITING: usize = 8;

/// What the node publishes after every image.
#[derive(Debug, Clone, Serialize)]
pub struct TeachStatus {
    /// `teaching`, then `done` (the route written) or `stopped` (it could not be).
    pub phase: &'static str,
    pub reason: Option<String>,
    pub frames: usize,
    pub key_images: usize,
    /// Features of the last key image still tracked.
    pub tracked: usize,
    /// The odometry's latest pose, our axes (docs/ros2.md).
    pub odometry: Option<crate::Belief>,
}

/// The node's teaching logic; see the module documentation.
pub struct TeachNode {
    teacher: Option<Teacher>,
    out: PathBuf,
    size: (u32, u32),
    period_s: f64,
    odometry: Option<Pose2>,
    /// Recent odometry (stamp, pose), and the images waiting for the odometry of their
    /// stamp.
    history: VecDeque<(f64, Pose2)>,
    pending: VecDeque<(f64, GrayImage)>,
    /// The first and last taught images' stamps, and the odometry's distance since the
    /// first: the drive's mean speed for `route.json`.
    first_stamp: Option<f64>,
    last_stamp: Option<f64>,
    driven_m: f64,
    status: TeachStatus,
}

impl TeachNode {
    pub fn new(teacher: Teacher, size: (u32, u32), period_s: f64, out: PathBuf) -> Self {
        Self {
            teacher: Some(teacher),
            out,
            size,
            period_s,
            odometry: None,
            history: VecDeque::new(),
            pending: VecDeque::new(),
            first_stamp: None,
            last_stamp: None,
            driven_m: 0.0,
            status: TeachStatus {
                phase: "teaching",
                reason: None,
                frames: 0,
                key_images: 0,
                tracked: 0,
                odometry: None,
            },
        }
    }

    /// The odometry at `stamp`: interpolated between the messages either side; `None` until
    /// one at or after it has come.
    fn pose_at(&self, stamp: f64) -> Option<Pose2> {
        let after = self.history.iter().position(|(t, _)| *t >= stamp)?;
        let (t1, p1) = self.history[after];
        let Some(&(t0, p0)) = after.checked_sub(1).map(|k| &self.history[k]) else {
            return (t1 - stamp < 1e-6).then_some(p1);
        };
        let s = (stamp - t0) / (t1 - t0);
        let phi = p0.phi + s * omniservo::geometry::wrap_angle(p1.phi - p0.phi);
        Some(Pose2::new(
            p0.x + s * (p1.x - p0.x),
            p0.y + s * (p1.y - p0.y),
            phi,
        ))
    }

    /// Teaches the waiting images whose odometry has come, in order.
    fn teach_pending(&mut self) {
        while let Some((stamp, _)) = self.pending.front() {
            let Some(pose) = self.pose_at(*stamp) else {
                break;
            };
            let Some((stamp, img)) = self.pending.pop_front() else {
                break;
            };
            let Some(teacher) = self.teacher.as_mut() else {
                return;
            };
            self.first_stamp.get_or_insert(stamp);
            self.last_stamp = Some(stamp);
            match teacher.frame(stamp, &img, pose) {
                Ok(_) => {
                    self.status.reason = None;
                    self.status.frames += 1;
                    self.status.key_images = teacher.keys();
                    self.status.tracked = teacher.tracked();
                }
                Err(e) => self.status.reason = Some(e.to_string()),
            }
        }
    }

    /// Ends the drive: the route written to the directory, or why not.
    fn finish(&mut self) {
        let Some(teacher) = self.teacher.take() else {
            return;
        };
        let speed = self.mean_speed();
        let written = teacher
            .finish("robot", self.period_s, speed)
            .map_err(|e| e.to_string())
            .and_then(|route| route.save(&self.out).map_err(|e| e.to_string()));
        match written {
            Ok(()) => self.status.phase = "done",
            Err(e) => (self.status.phase, self.status.reason) = ("stopped", Some(e)),
        }
    }

    fn mean_speed(&self) -> f64 {
        match (self.first_stamp, self.last_stamp) {
            (Some(t0), Some(t1)) if t1 > t0 => self.driven_m / (t1 - t0),
            _ => 0.0,
        }
    }
}

impl NodeLogic for TeachNode {
    fn image_size(&self) -> (u32, u32) {
        self.size
    }
    fn phase_name(&self) -> &'static str {
        self.status.phase
    }
    fn is_moving(&self) -> bool {
        false
    }
    fn is_finished(&self) -> bool {
        self.teacher.is_none()
    }
    fn reason(&self) -> Option<String> {
        self.status.reason.clone()
    }
    fn status_json(&self) -> String {
        serde_json::to_string(&self.status).unwrap_or_default()
    }

    fn odometry(&mut self, stamp: f64, pose: Pose2) {
        if let (Some(last), Some(_)) = (self.odometry, self.first_stamp) {
            self.driven_m += (pose.position() - last.position()).norm();
        }
        self.odometry = Some(pose);
        self.status.odometry = Some(crate::Belief {
            x: pose.x,
            y: pose.y,
            phi_deg: pose.phi.to_degrees(),
        });
        if self.history.back().is_none_or(|(t, _)| stamp > *t) {
            self.history.push_back((stamp, pose));
            if self.history.len() > KEPT {
                self.history.pop_front();
            }
        }
        self.teach_pending();
    }

    fn on_image(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        if self.teacher.is_none() || self.last_stamp.is_some_and(|last| stamp <= last) {
            return None;
        }
        if self.pending.back().is_none_or(|(t, _)| stamp > *t) {
            self.pending.push_back((stamp, img.clone()));
            if self.pending.len() > WAITING {
                self.pending.pop_front();
                self.status.reason = Some("images arrive without odometry".into());
            }
        }
        self.teach_pending();
        None
    }

    fn watchdog(&mut self, _now: f64) -> Vec<Velocity> {
        Vec::new()
    }

    fn stop(&mut self, _stamp: f64, _reason: &str) -> Option<Velocity> {
        self.finish();
        None
    }

    fn order(&mut self, _order: &str) -> Result<(), &'static str> {
        Err("stop: the drive is over, write the route")
    }
}
