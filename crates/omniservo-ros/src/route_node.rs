//! `omniservo ros --route ROUTE/`: the node repeats a taught route through the route's
//! [`RouteRun`] — the object `omniservo repeat` runs in the simulator — image by image. The
//! status topic carries the key image tracked from, the features tracked and used, the
//! believed cross-track error and the phase.

use crate::logic::NodeLogic;
use image::GrayImage;
use omniservo::route::{RepeatPhase, RepeatStep};
use omniservo::Velocity;
use omniservo_route::RouteRun;
use serde::Serialize;

/// What the node publishes after every image.
#[derive(Debug, Clone, Serialize)]
pub struct RouteStatus {
    /// `starting` before the first image, then the repeat's: `following`, `reapproaching`,
    /// `aligning`, `done`, `stopped`.
    pub phase: &'static str,
    pub reason: Option<String>,
    /// `lost`, `off_route`, `not_found`, `requested`, `images`.
    pub reason_kind: Option<&'static str>,
    pub t: Option<f64>,
    /// The key image the leg's features are tracked from, and the leg (order of travel).
    pub key_image: Option<usize>,
    pub leg: Option<usize>,
    /// Features tracked into the image, and used by its resection.
    pub matched: usize,
    pub resected: Option<usize>,
    /// Believed distance from the taught path (left of travel positive), m.
    pub cross_track_m: Option<f64>,
    pub belief: Option<crate::Belief>,
    pub v: f64,
    pub omega: f64,
}

/// The node's route logic; see the module documentation.
pub struct RouteNode {
    run: RouteRun,
    /// Join the route from the first image (the robot is anywhere near it).
    join: bool,
    /// The camera's period, and the gap after an image past which periods are missed, s.
    period_s: f64,
    timeout_s: f64,
    last_stamp: Option<f64>,
    /// The last period counted without an image.
    last_miss: Option<f64>,
    stopped: bool,
    status: RouteStatus,
}

impl RouteNode {
    pub fn new(run: RouteRun, join: bool, period_s: f64, timeout_s: f64) -> Self {
        Self {
            run,
            join,
            period_s,
            timeout_s,
            last_stamp: None,
            last_miss: None,
            stopped: false,
            status: RouteStatus {
                phase: "starting",
                reason: None,
                reason_kind: None,
                t: None,
                key_image: None,
                leg: None,
                matched: 0,
                resected: None,
                cross_track_m: None,
                belief: None,
                v: 0.0,
                omega: 0.0,
            },
        }
    }

    pub fn status(&self) -> &RouteStatus {
        &self.status
    }

    fn report(&mut self, t: f64, step: &RepeatStep) -> Velocity {
        let s = &mut self.status;
        s.phase = step.phase.name();
        s.t = Some(t);
        s.key_image = Some(step.entry_key);
        s.leg = Some(step.leg);
        s.matched = self.run.tracked();
        s.resected = step.resected;
        s.cross_track_m = Some(step.at.cross_track);
        s.belief = Some(crate::Belief {
            x: step.belief.x,
            y: step.belief.y,
            phi_deg: step.belief.phi.to_degrees(),
        });
        if let Some(stop) = &step.stop {
            s.reason = Some(stop.to_string());
            s.reason_kind = Some(stop.kind());
        }
        (s.v, s.omega) = (step.command.v, step.command.omega);
        step.command
    }

    fn fail(&mut self, kind: &'static str, reason: String) -> Option<Velocity> {
        self.stopped = true;
        let s = &mut self.status;
        (s.phase, s.reason, s.reason_kind) = ("stopped", Some(reason), Some(kind));
        (s.v, s.omega) = (0.0, 0.0);
        Some(Velocity::ZERO)
    }
}

impl NodeLogic for RouteNode {
    fn image_size(&self) -> (u32, u32) {
        self.run.camera().size()
    }
    fn phase_name(&self) -> &'static str {
        self.status.phase
    }
    fn is_moving(&self) -> bool {
        !self.stopped
            && matches!(
                self.run.repeat().phase(),
                RepeatPhase::Following | RepeatPhase::Aligning
            )
            && self.last_stamp.is_some()
    }
    fn is_finished(&self) -> bool {
        self.stopped || self.run.repeat().is_finished()
    }
    fn reason(&self) -> Option<String> {
        self.status.reason.clone()
    }
    fn status_json(&self) -> String {
        serde_json::to_string(&self.status).unwrap_or_default()
    }

    fn on_image(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        if self.is_finished() || self.last_stamp.is_some_and(|last| stamp <= last) {
            return None;
        }
        if self.join && self.last_stamp.is_none() {
            if let Err(e) = self.run.join(img) {
                let kind = match e {
                    omniservo_route::JoinError::NotFound { .. } => "not_found",
                    omniservo_route::JoinError::Frame(_) => "images",
                };
                return self.fail(kind, e.to_string());
            }
        }
        self.last_stamp = Some(stamp);
        self.last_miss = None;
        match self.run.frame(stamp, img) {
            Ok(step) => Some(self.report(stamp, &step)),
            Err(e) => self.fail("images", e.to_string()),
        }
    }

    fn watchdog(&mut self, now: f64) -> Vec<Velocity> {
        let Some(last) = self.last_stamp else {
            return Vec::new();
        };
        let mut due = Vec::new();
        let mut t = self
            .last_miss
            .map_or(last + self.timeout_s, |m| m + self.period_s);
        while t <= now && !self.is_finished() {
            let step = self.run.missed(t);
            due.push(self.report(t, &step));
            self.last_miss = Some(t);
            t += self.period_s;
        }
        due
    }

    fn stop(&mut self, _stamp: f64, reason: &str) -> Option<Velocity> {
        if self.is_finished() {
            return None;
        }
        self.fail("requested", reason.to_string())
    }

    fn order(&mut self, _order: &str) -> Result<(), &'static str> {
        Err("stop (a route node takes no other order)")
    }
}
