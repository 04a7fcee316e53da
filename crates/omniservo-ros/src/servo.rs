//! The servo node's logic, free of any transport: images with their stamps in, velocity
//! commands and a status out. Waiting for a target → pre-motion → step 1 → step 2 → done,
//! behind the fail-safe and the command limits; any stop (lost images, failed estimation, a
//! stop request) sends one zero command and then nothing.

use image::GrayImage;
use omniservo::control::{
    CommandLimiter, FailSafe, FailSafeParams, Miss, Observation, SafetyState,
};
use omniservo::tensor::{msac_from, InlierMemory};
use omniservo::{
    Bearing, BearingTriplet, ControlOutput, LawParams, Mode, RobustParams, Tensor1D, TwoStepLaw,
    UnifiedCamera, Velocity,
};
use omniservo_vision::frontend::{Frontend, FrontendParams};
use serde::Serialize;

/// Everything the node is set up with.
#[derive(Debug, Clone)]
pub struct ServoParams {
    /// The camera model bearings are read through.
    pub camera: UnifiedCamera,
    /// The paper's law (φ1 is what the robot believes of its initial heading; 0 works, §5.1).
    pub law: LawParams,
    pub failsafe: FailSafeParams,
    pub msac: RobustParams,
    pub frontend: FrontendParams,
    /// Straight drive before control, metres, and its speed, m/s.
    pub premotion_m: f64,
    pub premotion_speed: f64,
}

/// Where the node is in its task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    WaitingForTarget,
    WaitingForStart,
    Premotion,
    Step1,
    Step2,
    Done,
    Stopped,
}

/// What the node publishes on its status topic after every image.
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    pub phase: Phase,
    /// Why the node stopped, or why the last image gave nothing.
    pub reason: Option<String>,
    /// Control time, seconds since step 1 began (image stamps).
    pub t: Option<f64>,
    pub matched: usize,
    pub triplets: usize,
    pub outputs: Option<[f64; 2]>,
    pub references: Option<[f64; 2]>,
    pub mode: Option<&'static str>,
    pub v: f64,
    pub omega: f64,
}

/// The node; see the module documentation.
pub struct ServoNode {
    params: ServoParams,
    target: Option<GrayImage>,
    teach: bool,
    frontend: Option<Frontend>,
    law: FailSafe<TwoStepLaw>,
    limiter: CommandLimiter,
    phase: Phase,
    start_stamp: f64,
    control_stamp: f64,
    last_stamp: Option<f64>,
    previous: Option<Tensor1D>,
    memory: InlierMemory,
    frame: u64,
    status: Status,
    /// The last image and its stamp: the same image again (a resend) is answered once only —
    /// a second answer would be taken for the answer to the next image.
    last_frame: Option<(f64, GrayImage)>,
}

impl ServoNode {
    pub fn new(params: ServoParams) -> Self {
        let law = FailSafe::new(TwoStepLaw::new(params.law), params.failsafe);
        Self {
            limiter: CommandLimiter::new(params.law.saturation),
            params,
            target: None,
            teach: false,
            frontend: None,
            law,
            phase: Phase::WaitingForTarget,
            start_stamp: 0.0,
            control_stamp: 0.0,
            last_stamp: None,
            previous: None,
            memory: InlierMemory::new(),
            frame: 0,
            status: Status {
                phase: Phase::WaitingForTarget,
                reason: None,
                t: None,
                matched: 0,
                triplets: 0,
                outputs: None,
                references: None,
                mode: None,
                v: 0.0,
                omega: 0.0,
            },
            last_frame: None,
        }
    }

    /// The image size the camera model expects.
    pub fn image_size(&self) -> (u32, u32) {
        (self.params.camera.width, self.params.camera.height)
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

    /// Stops for good: one zero command, then silence.
    pub fn stop(&mut self, reason: &str) -> Option<Velocity> {
        if matches!(self.phase, Phase::Stopped | Phase::Done) {
            return None;
        }
        self.phase = Phase::Stopped;
        self.status.phase = Phase::Stopped;
        self.status.reason = Some(reason.to_string());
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
        self.frame += 1;
        self.status.reason = None;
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
            Phase::Step1 | Phase::Step2 => self.control(img, stamp),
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
                Some(self.limited(Velocity::new(self.params.premotion_speed, 0.0), stamp))
            }
            Err(e) => self.stop(&format!("matching the initial and target images: {e}")),
        }
    }

    fn premotion(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        let (distance, speed) = (self.params.premotion_m, self.params.premotion_speed);
        if stamp - self.start_stamp < distance / speed.max(1e-6) {
            if let Err(reason) = self.triplets(img) {
                return self.stop(&reason);
            }
            return Some(self.limited(Velocity::new(speed, 0.0), stamp));
        }
        let (found, estimate) = match self.triplets(img) {
            Ok(t) => {
                let e = self.estimate(&t);
                (t, e)
            }
            Err(reason) => return self.stop(&reason),
        };
        let triplets: Vec<BearingTriplet> = found.iter().map(|f| f.1).collect();
        let tensor = match estimate {
            Ok(t) => t,
            Err(e) => return self.stop(&format!("initial tensor: {e}")),
        };
        let obs = Observation {
            tensor: Ok(tensor),
            raw: None,
            triplets: &triplets,
        };
        if let Err(e) = self.law.begin(&obs) {
            return self.stop(&format!("initial tensor: {e}"));
        }
        self.phase = Phase::Step1;
        self.control_stamp = stamp;
        self.update(&triplets, Ok(tensor), stamp)
    }

    fn control(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        match self.triplets(img) {
            Ok(found) => {
                let est = self.estimate(&found);
                let triplets: Vec<BearingTriplet> = found.iter().map(|f| f.1).collect();
                self.update(&triplets, est, stamp)
            }
            Err(reason) => self.stop(&reason),
        }
    }

    /// The law's command for this frame through the fail-safe and the limits.
    fn update(
        &mut self,
        triplets: &[BearingTriplet],
        tensor: Result<Tensor1D, String>,
        stamp: f64,
    ) -> Option<Velocity> {
        let t = stamp - self.control_stamp;
        let obs = tensor.as_ref().map(|&tensor| Observation {
            tensor: Ok(tensor),
            raw: None,
            triplets,
        });
        let frame = match &obs {
            Ok(o) => Ok(o),
            Err(e) => Err(Miss::Estimate(e.to_string())),
        };
        let (wanted, out, state) = self.law.update(t, frame);
        self.status.t = Some(t);
        self.record(out);
        if let SafetyState::Stopped { reason } = state {
            return self.stop(&reason);
        }
        if let SafetyState::Holding { reason, .. } = state {
            self.status.reason = Some(reason);
        }
        match out.map(|o| o.mode) {
            Some(Mode::Done) => {
                self.phase = Phase::Done;
                return Some(Velocity::ZERO);
            }
            Some(Mode::Orientation) => self.phase = Phase::Step2,
            _ => {}
        }
        Some(self.limited(wanted, stamp))
    }

    fn record(&mut self, out: Option<ControlOutput>) {
        self.status.outputs = out.map(|o| o.outputs);
        self.status.references = out.map(|o| o.references);
        self.status.mode = out.map(|o| o.mode.name());
    }

    fn limited(&mut self, wanted: Velocity, stamp: f64) -> Velocity {
        let dt = self.last_stamp.map_or(0.1, |s| stamp - s);
        self.last_stamp = Some(stamp);
        // A repeated or backwards stamp: limit as over a nominal period.
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.1 };
        self.limiter.apply(wanted, dt)
    }

    /// The tracked correspondences of this image as bearing triplets (with ids).
    fn triplets(&mut self, img: &GrayImage) -> Result<Vec<(usize, BearingTriplet)>, String> {
        let frontend = self.frontend.as_mut().ok_or("no front end")?;
        let found = frontend.push(img).map_err(|e| e.to_string())?;
        let cam = &self.params.camera;
        let b = |p| Bearing::from_pixel(cam, p);
        let out: Vec<(usize, BearingTriplet)> = found
            .iter()
            .filter_map(|c| {
                Some((
                    c.id,
                    BearingTriplet::new(b(&c.initial)?, b(&c.current)?, b(&c.target)?),
                ))
            })
            .collect();
        self.status.triplets = out.len();
        Ok(out)
    }

    /// MSAC with a warm start and a memory of wrong correspondences, as in the simulator.
    fn estimate(&mut self, found: &[(usize, BearingTriplet)]) -> Result<Tensor1D, String> {
        let (ids, trip): (Vec<usize>, Vec<BearingTriplet>) = found
            .iter()
            .filter(|(id, _)| !self.memory.excluded(*id))
            .copied()
            .unzip();
        let params = RobustParams {
            seed: self.params.msac.seed ^ self.frame.wrapping_mul(0x9E37_79B9),
            ..self.params.msac
        };
        let r = msac_from(&trip, &params, self.previous.as_ref()).map_err(|e| e.to_string())?;
        let mut inlier = vec![false; trip.len()];
        r.inliers.iter().for_each(|&i| inlier[i] = true);
        self.memory.record(&ids, &inlier);
        self.status.triplets = r.inliers.len();
        self.previous = Some(r.estimate.tensor);
        r.estimate.tensor.normalized().map_err(|e| e.to_string())
    }
}
