//! The servo node's logic, free of any transport: images with their stamps in, velocity
//! commands and a status out. Waiting for a target → pre-motion → step 1 → step 2 → done;
//! any stop (lost images, failed estimation, a stop request) sends one zero command and then
//! nothing. The loop itself — estimation, law, fail-safe, limits — is the method crate's
//! [`Servo`], the same object the simulator runs; this node turns images into its triplets.

use image::GrayImage;
use omniservo::bearing::TripletSensitivity;
use omniservo::control::{LawConfig, Measurement, SafetyState, Servo, ServoConfig};
use omniservo::{BearingTriplet, Camera, ControlOutput, Mode, Velocity};
use omniservo_vision::frontend::{Frontend, FrontendParams};
use serde::Serialize;

/// Everything the node is set up with.
#[derive(Debug, Clone)]
pub struct ServoParams {
    /// The camera model bearings are read through.
    pub camera: Camera,
    /// The robot side of the loop: law (for the paper's, φ1 is what the robot believes of its
    /// initial heading; 0 works, §5.1), estimator, fail-safe, limits and pre-motion.
    pub servo: ServoConfig,
    pub frontend: FrontendParams,
}

/// Where the node is in its task: the paper's law goes through step 1 and step 2 (§3); ours
/// localizes, then aligns, drives and rotates (docs/robust-law.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    WaitingForTarget,
    WaitingForStart,
    Premotion,
    Step1,
    Step2,
    /// The robust law has started but does not know where it is yet.
    Localize,
    Align,
    /// Driving to the target position (or backing onto it).
    Drive,
    Rotate,
    Done,
    Stopped,
}

impl Phase {
    /// Whether the robot is being driven (the image watchdog is armed).
    pub fn is_moving(self) -> bool {
        !matches!(
            self,
            Self::WaitingForTarget | Self::WaitingForStart | Self::Done | Self::Stopped
        )
    }

    /// The phase a law's output puts the node in.
    fn of(out: &ControlOutput) -> Self {
        match out.mode {
            Mode::Decoupling | Mode::Bounded => Self::Step1,
            Mode::Orientation => Self::Step2,
            Mode::Done => Self::Done,
            _ if out.belief().is_none() => Self::Localize,
            Mode::Align => Self::Align,
            Mode::Drive | Mode::Straight => Self::Drive,
            Mode::Rotate => Self::Rotate,
        }
    }
}

/// What the node publishes on its status topic after every image.
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    pub phase: Phase,
    /// Why the node stopped, or why the last image gave nothing.
    pub reason: Option<String>,
    /// The reason's cause as a stable name, for grouping: the servo's ([`omniservo::control::StopReason::kind`],
    /// [`omniservo::control::Miss::kind`]), or `images`, `begin`, `watchdog`, `requested`.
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
    servo: Servo,
    phase: Phase,
    start_stamp: f64,
    control_stamp: f64,
    last_stamp: Option<f64>,
    status: Status,
    /// The last image and its stamp: the same image again (a resend) is answered once only —
    /// a second answer would be taken for the answer to the next image.
    last_frame: Option<(f64, GrayImage)>,
}

impl ServoNode {
    pub fn new(params: ServoParams) -> Self {
        Self {
            servo: Servo::new(&params.servo),
            params,
            target: None,
            teach: false,
            frontend: None,
            phase: Phase::WaitingForTarget,
            start_stamp: 0.0,
            control_stamp: 0.0,
            last_stamp: None,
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
        }
    }

    /// The image size the camera model expects.
    pub fn image_size(&self) -> (u32, u32) {
        self.params.camera.size()
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    pub fn status(&self) -> &Status {
        &self.status
    }

    /// The target image, given up front (from a file).
    pub fn set_target(&mut self, img: GrayImage) {
        self.target = Some(img);
        if self.phase == Phase::WaitingForTarget {
            self.phase = Phase::WaitingForStart;
        }
    }

    /// "Teach": the next image becomes the target.
    pub fn teach(&mut self) {
        self.teach = true;
    }

    /// Stops for good on a user's request: one zero command, then silence.
    pub fn stop(&mut self, reason: &str) -> Option<Velocity> {
        self.stop_for("requested", reason)
    }

    /// Stops for good for a cause of kind `kind` (see [`Status::reason_kind`]).
    pub fn stop_for(&mut self, kind: &'static str, reason: &str) -> Option<Velocity> {
        if matches!(self.phase, Phase::Stopped | Phase::Done) {
            return None;
        }
        self.phase = Phase::Stopped;
        self.status.phase = Phase::Stopped;
        self.status.reason = Some(reason.to_string());
        self.status.reason_kind = Some(kind);
        self.status.v = 0.0;
        self.status.omega = 0.0;
        Some(Velocity::ZERO)
    }

    /// One camera image taken at `stamp` seconds: the command to send, if any.
    pub fn on_image(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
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
        // A stop's reason stays on every status after it (it was cleared by the next image).
        if self.phase != Phase::Stopped {
            self.status.reason = None;
            self.status.reason_kind = None;
        }
        if self.teach {
            self.teach = false;
            self.set_target(img.clone());
            self.status.phase = self.phase;
            return None;
        }
        let command = match self.phase {
            Phase::WaitingForTarget => None,
            Phase::WaitingForStart => self.start(img, stamp),
            Phase::Premotion => self.premotion(img, stamp),
            Phase::Step1
            | Phase::Step2
            | Phase::Localize
            | Phase::Align
            | Phase::Drive
            | Phase::Rotate => self.control(img, stamp),
            // The zero command went out when the node got here: silence now.
            Phase::Done | Phase::Stopped => None,
        };
        self.status.phase = self.phase;
        if let Some(c) = command {
            self.status.v = c.v;
            self.status.omega = c.omega;
        }
        command
    }

    fn start(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        let target = self.target.as_ref()?;
        match Frontend::new(
            target,
            img,
            &self.params.camera,
            self.params.frontend.clone(),
        ) {
            Ok(f) => {
                self.status.matched = f.matched();
                self.frontend = Some(f);
                self.phase = Phase::Premotion;
                self.start_stamp = stamp;
                self.last_stamp = Some(stamp);
                let ahead = self.servo.premotion().command_at(0.0)?;
                Some(self.limited(ahead, stamp))
            }
            Err(e) => self.stop_for(
                "images",
                &format!("matching the initial and target images: {e}"),
            ),
        }
    }

    fn premotion(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        // The features are tracked through the drive, or they are lost by its end.
        let found = match self.triplets(img) {
            Ok(found) => found,
            Err(reason) => return self.stop_for("images", &reason),
        };
        if let Some(ahead) = self.servo.premotion().command_at(stamp - self.start_stamp) {
            return Some(self.limited(ahead, stamp));
        }
        if let Err(e) = self.servo.begin(found.measurement()) {
            return self.stop_for("begin", &format!("initial tensor: {e}"));
        }
        self.phase = match self.params.servo.law {
            LawConfig::Robust(_) => Phase::Localize,
            _ => Phase::Step1,
        };
        self.control_stamp = stamp;
        self.update(&found, stamp)
    }

    fn control(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        match self.triplets(img) {
            Ok(found) => self.update(&found, stamp),
            Err(reason) => self.stop_for("images", &reason),
        }
    }

    /// The servo's command for this frame (the fail-safe and the limits are in it).
    fn update(&mut self, found: &Found, stamp: f64) -> Option<Velocity> {
        let t = stamp - self.control_stamp;
        let dt = self.period(stamp);
        let step = self.servo.step(t, dt, found.measurement());
        self.status.t = Some(t);
        self.status.triplets = step.triplets;
        self.status.tensor = step.tensor.map(|t| t.0);
        self.record(step.output);
        if let SafetyState::Stopped { reason } = step.state {
            return self.stop_for(reason.kind(), &reason.to_string());
        }
        if let SafetyState::Holding { reason, .. } = step.state {
            self.status.reason = Some(reason.to_string());
            self.status.reason_kind = Some(reason.kind());
        }
        if let Some(out) = step.output {
            self.phase = Phase::of(&out);
            if self.phase == Phase::Done {
                return Some(Velocity::ZERO);
            }
        }
        Some(step.command)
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

    /// A command from outside the law (the pre-motion's) through the servo's limits.
    fn limited(&mut self, wanted: Velocity, stamp: f64) -> Velocity {
        let dt = self.period(stamp);
        self.servo.limit(wanted, dt)
    }

    /// Seconds since the previous command, by the image stamps; a repeated or backwards stamp
    /// counts as a nominal period.
    fn period(&mut self, stamp: f64) -> f64 {
        let dt = self.last_stamp.map_or(0.1, |s| stamp - s);
        self.last_stamp = Some(stamp);
        if dt.is_finite() && dt > 0.0 {
            dt
        } else {
            0.1
        }
    }

    /// The tracked correspondences of this image as bearing triplets (with ids).
    /// The frame's correspondences with their ids, and their sensitivities to the centre
    /// when the robust law fits it (empty otherwise).
    fn triplets(&mut self, img: &GrayImage) -> Result<Found, String> {
        let frontend = self.frontend.as_mut().ok_or("no front end")?;
        let found = frontend.push(img).map_err(|e| e.to_string())?;
        let cam = &self.params.camera;
        let centre =
            matches!(self.params.servo.law, LawConfig::Robust(p) if p.localizer.estimate_centre);
        let mut sensitivities = Vec::new();
        let out: Vec<(usize, BearingTriplet)> = found
            .iter()
            .filter_map(|c| {
                let t = c.triplet(cam)?;
                if centre {
                    sensitivities.push(c.sensitivity(cam));
                }
                Some((c.id, t))
            })
            .collect();
        self.status.triplets = out.len();
        Ok(Found {
            triplets: out,
            sensitivities,
        })
    }
}

/// One frame's correspondences, with their sensitivities to the centre or none.
struct Found {
    triplets: Vec<(usize, BearingTriplet)>,
    sensitivities: Vec<TripletSensitivity>,
}

impl Found {
    fn measurement(&self) -> Measurement<'_> {
        if self.sensitivities.is_empty() {
            Measurement::Triplets(&self.triplets)
        } else {
            Measurement::TripletsWithCentre(&self.triplets, &self.sensitivities)
        }
    }
}
