//! The servo node's logic, free of any transport: images with their stamps in, velocity
//! commands and a status out. It waits for a target, makes its front end from the first image
//! after it, and from then on hands every image to the method crate's [`Run`] — the same
//! object the simulator and a replay run: pre-motion, law, fail-safe, limits, watchdog and
//! stop orders are all in it. This node only turns images into frames and runs into status.

use image::GrayImage;
use omniservo::control::LawConfig;
use omniservo::run::{Period, Phase as RunPhase, Run, RunConfig, RunStop};
use omniservo::{Camera, ControlOutput, Velocity};
use omniservo_vision::frontend::{Correspondences, Frontend, FrontendParams, ImageFrame};
use serde::Serialize;

/// Everything the node is set up with.
#[derive(Debug, Clone)]
pub struct ServoParams {
    /// The camera model bearings are read through.
    pub camera: Camera,
    /// The robot side of the loop: law (for the paper's, φ1 is what the robot believes of its
    /// initial heading; 0 works, §5.1), estimator, fail-safe, limits, pre-motion, watchdog.
    pub run: RunConfig,
    pub frontend: FrontendParams,
}

/// Where the node is in its task: waiting for a target, or where its run is (the run's
/// phases, one vocabulary for the simulator's record, this status and a replay's rows).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    WaitingForTarget,
    Run(RunPhase),
}

impl Phase {
    /// Whether the robot is being driven (the image watchdog is armed).
    pub fn is_moving(self) -> bool {
        matches!(self, Self::Run(p) if p.is_moving())
    }

    /// Done or stopped: nothing more goes to the wheels.
    pub fn is_finished(self) -> bool {
        matches!(self, Self::Run(RunPhase::Done | RunPhase::Stopped))
    }

    /// The snake_case name the status topic carries.
    pub fn name(self) -> &'static str {
        match self {
            Self::WaitingForTarget => "waiting_for_target",
            Self::Run(p) => p.name(),
        }
    }
}

impl Serialize for Phase {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// What the node publishes on its status topic after every image.
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    pub phase: Phase,
    /// Why the node stopped, or why the last image gave nothing.
    pub reason: Option<String>,
    /// The reason's cause as a stable name, for grouping: the run's
    /// ([`omniservo::run::RunStop::kind`]: `images`, `begin`, `requested`, the fail-safe's
    /// kinds, `no_frame` for a gap in the images), or a miss's ([`omniservo::control::Miss::kind`]).
    pub reason_kind: Option<&'static str>,
    /// Control time, seconds since step 1 began (image stamps).
    pub t: Option<f64>,
    pub matched: usize,
    pub triplets: usize,
    pub outputs: Option<[f64; 2]>,
    pub references: Option<[f64; 2]>,
    pub mode: Option<&'static str>,
    /// Where the robust law believes the robot is (target frame), once it has localized.
    pub belief: Option<Belief>,
    /// The projection centre's offset (u, v) the robust law fitted, pixels (zero until it
    /// believes one; absent for the paper's law or with `estimate_centre` off).
    pub centre_offset_px: Option<[f64; 2]>,
    /// The frame's normalized tensor (T111 … T222), when one was estimated.
    pub tensor: Option<[f64; 8]>,
    pub v: f64,
    pub omega: f64,
}

/// A believed pose in the target frame: metres, metres, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Belief {
    pub x: f64,
    pub y: f64,
    pub phi_deg: f64,
}

/// The node; see the module documentation.
pub struct ServoNode {
    params: ServoParams,
    target: Option<GrayImage>,
    teach: bool,
    frontend: Option<Frontend>,
    run: Run,
    found: Correspondences,
    status: Status,
    /// The last image and its stamp: the same image again (a resend) is answered once only —
    /// a second answer would be taken for the answer to the next image.
    last_frame: Option<(f64, GrayImage)>,
    /// The run's last period, until taken ([`ServoNode::take_period`]).
    period: Option<Period>,
}

impl ServoNode {
    pub fn new(params: ServoParams) -> Self {
        Self {
            run: Run::new(&params.run),
            params,
            target: None,
            teach: false,
            frontend: None,
            found: Correspondences::default(),
            status: Status {
                phase: Phase::WaitingForTarget,
                reason: None,
                reason_kind: None,
                t: None,
                matched: 0,
                triplets: 0,
                outputs: None,
                references: None,
                mode: None,
                belief: None,
                centre_offset_px: None,
                tensor: None,
                v: 0.0,
                omega: 0.0,
            },
            last_frame: None,
            period: None,
        }
    }

    /// The period the last image or stop produced, if it produced one (a replay records it
    /// as the simulator does: `omniservo_record::Sample::of`).
    pub fn take_period(&mut self) -> Option<Period> {
        self.period.take()
    }

    /// The image size the camera model expects.
    pub fn image_size(&self) -> (u32, u32) {
        self.params.camera.size()
    }

    pub fn phase(&self) -> Phase {
        match (&self.target, self.run.phase()) {
            (None, RunPhase::WaitingForStart) => Phase::WaitingForTarget,
            (_, p) => Phase::Run(p),
        }
    }

    pub fn status(&self) -> &Status {
        &self.status
    }

    /// The target image, given up front (from a file).
    pub fn set_target(&mut self, img: GrayImage) {
        self.target = Some(img);
        self.status.phase = self.phase();
    }

    /// "Teach": the next image becomes the target.
    pub fn teach(&mut self) {
        self.teach = true;
    }

    /// Stops for good on a user's request at `stamp`: one zero command, then silence.
    pub fn stop(&mut self, stamp: f64, reason: &str) -> Option<Velocity> {
        self.period = None;
        let period = self
            .run
            .stop(stamp, RunStop::Requested(reason.to_string()))?;
        self.report(&period)
    }

    /// The watchdog at `now` (stamp time: the last image's stamp plus the wall time since
    /// it came, live; the next image's stamp, replayed): the periods a gap in the images left
    /// without one that command something, each stamped when it was due.
    pub fn watchdog(&mut self, now: f64) -> Vec<Period> {
        let mut due = Vec::new();
        while let Some(period) = self.run.watchdog(now) {
            if self.report(&period).is_some() {
                due.push(period);
            }
        }
        self.period = None;
        due
    }

    /// One camera image taken at `stamp` seconds: the command to send, if any.
    pub fn on_image(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        self.period = None;
        if let Some((last, previous)) = &self.last_frame {
            if *last == stamp && previous == img && !self.teach {
                return None;
            }
        }
        let command = self.process(img, stamp);
        self.last_frame = Some((stamp, img.clone()));
        command
    }

    fn process(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        if self.teach {
            self.teach = false;
            self.set_target(img.clone());
            return None;
        }
        if self.run.is_finished() {
            // Its zero command went out when it got there: silence now.
            return None;
        }
        let period = match &mut self.frontend {
            None => self.start(img, stamp)?,
            Some(frontend) => {
                let mut frame = ImageFrame {
                    frontend,
                    image: img,
                    camera: &self.params.camera,
                    centre: centre_sensitive(&self.params.run),
                    found: &mut self.found,
                };
                self.run.frame(stamp, &mut frame)
            }
        };
        self.report(&period)
    }

    /// The first image after a target: the front end matches the two, and the run starts.
    fn start(&mut self, img: &GrayImage, stamp: f64) -> Option<Period> {
        let target = self.target.as_ref()?;
        let params = self.params.frontend.clone();
        match Frontend::new(target, img, &self.params.camera, params) {
            Ok(f) => {
                self.status.matched = f.matched();
                self.frontend = Some(f);
                Some(self.run.start(stamp))
            }
            Err(e) => self.run.stop(stamp, RunStop::Start(e)),
        }
    }

    /// The status after a period, and its command; the period is kept until taken.
    fn report(&mut self, period: &Period) -> Option<Velocity> {
        self.period = Some(period.clone());
        self.status.phase = self.phase();
        let step = period.step.as_ref();
        if period.frame {
            self.status.triplets = step.map_or(self.found.triplets.len(), |s| s.triplets);
        }
        if let Some(t) = period.t {
            self.status.t = Some(t);
        }
        if let Some(s) = step {
            self.status.tensor = s.tensor.map(|t| t.0);
            self.record(s.output);
        }
        // A stop's reason stays on every status after it; a miss's only on its period's.
        let reason = match self.run.stopped() {
            Some(stop) => Some((stop.to_string(), stop.kind())),
            None => period.reason(),
        };
        self.status.reason = reason.as_ref().map(|r| r.0.clone());
        self.status.reason_kind = reason.map(|r| r.1);
        if let Some(c) = period.command {
            self.status.v = c.v;
            self.status.omega = c.omega;
        }
        period.command
    }

    fn record(&mut self, out: Option<ControlOutput>) {
        self.status.outputs = out.and_then(|o| o.outputs());
        self.status.references = out.and_then(|o| o.references());
        self.status.mode = out.map(|o| o.mode.name());
        self.status.centre_offset_px = out.and_then(|o| o.centre_offset_px());
        self.status.belief = out.and_then(|o| o.belief()).map(|b| Belief {
            x: b.x,
            y: b.y,
            phi_deg: b.phi.to_degrees(),
        });
    }
}

/// Whether the robot of `config` fits the projection centre, so each triplet comes with
/// its sensitivities to it.
pub fn centre_sensitive(config: &RunConfig) -> bool {
    matches!(config.servo.law, LawConfig::Robust(p) if p.localizer.estimate_centre)
}
