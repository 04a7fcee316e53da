//! The closed loop: the simulated robot measures, the controller commands, the unicycle
//! moves, period after period, from the pre-motion to the stop rule, a failure, or the wall.
//! Only here is the true pose known; the controller is fed what a camera would give it.

use crate::config::{Config, LawKind, Measure, Phi1Mode, TensorSource};
use crate::faults::{Mismatch, Spurious};
use crate::images::ImageSource;
use crate::measure::{identified_triplets_into, spurious_triplets, Eye, MeasurementModel, View};
use crate::record::{Phase, Sample};
use crate::recorder::{Keep, Recorder};
use crate::scene::Scene;
use nalgebra::Point2;
use omniservo::control::{CommandLimiter, FailSafe, Miss, Observation, RobustLaw, SafetyState};
use omniservo::geometry::wrap_angle;
use omniservo::tensor::{msac_from, InlierMemory};
use omniservo::{
    BearingTriplet, ControlOutput, Controller, Estimator, Mode, Pose2, RobustParams, Tensor1D,
    TwoStepLaw, Unicycle, Velocity,
};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::borrow::Cow;
use std::collections::VecDeque;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// The stop rule fired with the robot within the success tolerances of the target.
    Reached,
    /// Outside the tolerances, or the loop stopped on an error (see `RunResult::failure`).
    Failed,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Self::Reached => "reached",
            Self::Failed => "failed",
        }
    }
}

/// The record and score of one closed-loop run.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub start: Pose2,
    pub phi1: Phi1Mode,
    pub final_pose: Pose2,
    /// Control time of the switch to the bounded law (20), if it happened.
    pub switch_time: Option<f64>,
    /// Mean over step 1 of (e1² + e2²)/2, the outputs' squared tracking error.
    pub tracking_mse: f64,
    pub outcome: Outcome,
    /// Why the loop stopped early, if it did.
    pub failure: Option<String>,
    pub samples: Vec<Sample>,
    /// Feature pixels of the three images over the run (empty tracks with the oracle).
    pub image: ImageRecord,
}

/// Where the features were in the images: the frozen initial and target views, and the
/// current view every [`ImageRecord::PERIOD_S`] seconds of control.
#[derive(Debug, Clone, Default)]
pub struct ImageRecord {
    pub width: u32,
    pub height: u32,
    pub initial: Vec<Option<Point2<f64>>>,
    pub target: Vec<Option<Point2<f64>>>,
    pub current: Vec<(f64, Vec<Option<Point2<f64>>>)>,
}

impl ImageRecord {
    /// Sampling period of the current-view record, seconds.
    pub const PERIOD_S: f64 = 0.5;
}

impl RunResult {
    pub fn position_error(&self) -> f64 {
        self.final_pose.distance_to_origin()
    }

    pub fn heading_error_deg(&self) -> f64 {
        wrap_angle(self.final_pose.phi).to_degrees().abs()
    }
}

/// The loop's fixed world: scene, measurement model and the frozen initial and target views.
struct World {
    config: Config,
    scene: Scene,
    model: MeasurementModel,
    start: Pose2,
    initial: View,
    target: View,
    rng: ChaCha8Rng,
    frame: u64,
    mismatches: Vec<Option<Mismatch>>,
    spurious: Vec<Spurious>,
    /// The last estimate (unnormalized), the robust estimator's warm start.
    previous: Option<Tensor1D>,
    /// Which features the robust estimator keeps finding wrong.
    memory: InlierMemory,
    /// Rendered pictures and their front end (`measure = "images"`).
    images: Option<ImageSource>,
    /// Buffers kept from period to period (a run allocated five a period).
    buffers: Buffers,
}

/// The current view, the cameras that see it, its correspondences with their ids,
/// and the triplets of a frame handed back by [`World::recycle`].
#[derive(Default)]
struct Buffers {
    current: Option<View>,
    eye: Option<Eye>,
    found: Vec<(usize, BearingTriplet)>,
    triplets: Vec<BearingTriplet>,
}

impl World {
    fn new(config: &Config, start: Pose2) -> Self {
        let sim = &config.sim;
        let mut rng = ChaCha8Rng::seed_from_u64(sim.seed);
        let scene = Scene::on_walls(&sim.room, sim.points, &mut rng);
        let camera = sim.camera();
        let mut model = MeasurementModel {
            camera,
            extraction: sim.faults.believed_camera(&camera),
            dropout: 0.0,
            camera_height: sim.camera_height,
            noise_px: sim.noise_px,
        };
        // Image noise is drawn once for the target and initial images and then frozen.
        let target = model.observe(&Pose2::ORIGIN, &scene, &mut rng);
        let initial = model.observe(&start, &scene, &mut rng);
        model.dropout = sim.faults.dropout;
        // Their own stream, so that a run with mismatches sees the same noise as without.
        let mut fault_rng = ChaCha8Rng::seed_from_u64(sim.seed ^ 0x6d69_736d_6174_6368);
        let mismatches = sim.faults.draw_mismatches(sim.points, &mut fault_rng);
        let spurious = sim.faults.draw_spurious(sim.points, &mut fault_rng);
        Self {
            config: config.clone(),
            scene,
            model,
            start,
            initial,
            target,
            rng,
            frame: 0,
            mismatches,
            spurious,
            previous: None,
            memory: InlierMemory::new(),
            images: None,
            buffers: Buffers::default(),
        }
    }

    /// Takes back a frame's buffer once the period is over.
    fn recycle(&mut self, frame: Frame) {
        self.buffers.triplets = frame.triplets;
    }

    fn image_record(&self) -> ImageRecord {
        let (initial, target) = match &self.images {
            Some(src) => (
                src.initial.iter().map(|p| Some(*p)).collect(),
                src.target.iter().map(|p| Some(*p)).collect(),
            ),
            None => (self.initial.pixels.clone(), self.target.pixels.clone()),
        };
        ImageRecord {
            width: self.model.camera.width,
            height: self.model.camera.height,
            initial,
            target,
            current: Vec::new(),
        }
    }

    /// This period's correspondences with their ids, into `self.buffers.found`: tracked in
    /// rendered images, or from the projected points (with the configured faults).
    fn correspondences(
        &mut self,
        pose: &Pose2,
        record: Option<(f64, &mut ImageRecord)>,
    ) -> Result<(), String> {
        if let Some(src) = &mut self.images {
            let (found, pixels) = src.observe(pose)?;
            if let Some((t, rec)) = record {
                rec.current.push((t, pixels));
            }
            self.buffers.found = found;
            return Ok(());
        }
        let b = &mut self.buffers;
        let current = b.current.get_or_insert_with(|| View {
            pixels: Vec::new(),
            bearings: Vec::new(),
        });
        let eye = b.eye.get_or_insert_with(|| self.model.eye());
        self.model
            .observe_into(eye, pose, &self.scene, &mut self.rng, current);
        if let Some((t, rec)) = record {
            rec.current.push((t, current.pixels.clone()));
        }
        b.found.clear();
        identified_triplets_into(
            &self.initial,
            current,
            &self.target,
            &self.mismatches,
            &mut b.found,
        );
        b.found.extend(spurious_triplets(current, &self.spurious));
        Ok(())
    }

    /// Whether this period's frame is lost.
    fn frame_dropped(&mut self) -> bool {
        let p = self.config.sim.faults.dropped_frames;
        p > 0.0 && self.rng.random::<f64>() < p
    }

    /// The frame a camera at `pose` gives: the normalized tensor (or why there is none) and
    /// the triplets behind it; the current view's pixels go to `record` when given.
    fn frame_at(
        &mut self,
        pose: &Pose2,
        record: Option<(f64, &mut ImageRecord)>,
        wanted: bool,
    ) -> Frame {
        self.frame += 1;
        let sim = &self.config.sim;
        if sim.tensor == TensorSource::Oracle {
            let t = Tensor1D::from_poses(&self.start, pose);
            return Frame {
                tensor: t.normalized().map_err(|e| e.to_string().into()),
                raw: Some(t),
                triplets: Vec::new(),
            };
        }
        match self.correspondences(pose, record) {
            Ok(()) => {}
            Err(e) => {
                return Frame {
                    tensor: Err(e.into()),
                    raw: None,
                    triplets: Vec::new(),
                }
            }
        };
        let sim = &self.config.sim;
        if !wanted {
            let mut triplets = std::mem::take(&mut self.buffers.triplets);
            triplets.clear();
            triplets.extend(self.buffers.found.iter().map(|(_, t)| *t));
            return Frame {
                tensor: Err(Cow::Borrowed("not estimated: the law did not ask for it")),
                raw: None,
                triplets,
            };
        }
        let found = std::mem::take(&mut self.buffers.found);
        let (estimate, triplets) = match sim.estimator {
            Estimator::Msac => {
                let (ids, trip): (Vec<usize>, Vec<_>) = found
                    .into_iter()
                    .filter(|(id, _)| !self.memory.excluded(*id))
                    .unzip();
                let params = RobustParams {
                    seed: sim.msac.seed ^ self.frame.wrapping_mul(0x9E37_79B9),
                    ..sim.msac
                };
                match msac_from(&trip, &params, self.previous.as_ref()) {
                    Ok(r) => {
                        let mut inlier = vec![false; trip.len()];
                        r.inliers.iter().for_each(|&i| inlier[i] = true);
                        self.memory.record(&ids, &inlier);
                        let kept = r.inliers.iter().map(|&i| trip[i]).collect();
                        (Ok(r.estimate), kept)
                    }
                    Err(e) => (Err(e), trip),
                }
            }
            e => {
                let trip: Vec<_> = found.into_iter().map(|(_, t)| t).collect();
                (e.estimate(&trip), trip)
            }
        };
        let raw = estimate.as_ref().ok().map(|est| est.tensor);
        let tensor = estimate.and_then(|est| {
            self.previous = Some(est.tensor);
            est.tensor.normalized()
        });
        Frame {
            tensor: tensor.map_err(|e| e.to_string().into()),
            raw,
            triplets,
        }
    }
}

/// One frame's measurement, owned; [`Frame::observation`] lends it to a controller.
struct Frame {
    /// The error is mostly a fixed text ("not estimated"), so it is not allocated per frame.
    tensor: Result<Tensor1D, Cow<'static, str>>,
    raw: Option<Tensor1D>,
    triplets: Vec<BearingTriplet>,
}

impl Frame {
    fn observation(&self) -> Observation<'_> {
        Observation {
            tensor: self.tensor.as_ref().copied().map_err(|e| e.as_ref()),
            raw: self.raw,
            triplets: &self.triplets,
        }
    }
}

fn premotion_sample(t: f64, pose: Pose2, command: Velocity) -> Sample {
    Sample {
        t,
        pose,
        command,
        outputs: [f64::NAN; 2],
        references: [f64::NAN; 2],
        det: f64::NAN,
        phase: Phase::Premotion,
        tensor: Tensor1D([f64::NAN; 8]),
        triplets: 0,
        safety: "ok",
        miss: None,
        belief: None,
    }
}

/// Drives straight ahead for the pre-motion; returns the pose where control starts.
fn premotion(config: &Config, start: Pose2, samples: &mut Recorder) -> Pose2 {
    let (p, dt) = (config.sim.premotion, config.sim.dt);
    let steps = (p.distance / (p.speed * dt)).round() as usize;
    let command = Velocity::new(p.distance / (steps.max(1) as f64 * dt), 0.0);
    let mut pose = start;
    for k in 0..steps {
        samples.push(premotion_sample(
            (k as f64 - steps as f64) * dt,
            pose,
            command,
        ));
        pose = Unicycle::step(&pose, command, dt);
    }
    pose
}

/// The accuracy floor of a configuration: the best-fit pose to its noisy target image with
/// the scene known (the same image a run with this configuration sees). Its distance from the
/// origin is the floor on the final position error.
pub fn accuracy_floor(config: &Config) -> Option<Pose2> {
    let world = World::new(config, Pose2::ORIGIN);
    let (points, bearings): (Vec<_>, Vec<_>) = world
        .scene
        .points
        .iter()
        .zip(&world.target.bearings)
        .filter_map(|(p, b)| Some((Point2::new(p.x, p.y), (*b)?)))
        .unzip();
    crate::floor::best_fit_pose(&points, &bearings)
}

/// The controller a configuration asks for, set up for a run from `start`.
fn controller(config: &Config, start: Pose2) -> Box<dyn Controller + Send> {
    match config.sim.controller {
        LawKind::Paper => {
            let mut p = config.law;
            p.phi1 = match config.sim.phi1 {
                Phi1Mode::Known => start.phi,
                Phi1Mode::Zero => 0.0,
            } + config.sim.faults.phi1_error_deg.to_radians();
            Box::new(TwoStepLaw::new(p))
        }
        LawKind::Robust => {
            let mut p = config.robust;
            p.premotion_m = config.sim.premotion.distance;
            Box::new(RobustLaw::new(p))
        }
    }
}

/// Runs the closed loop from `start`: pre-motion, then the configured law fed by a frame at
/// every control period (behind the fail-safe and the command limits), until its stop rule
/// fires or the fail-safe stops the robot.
pub fn run(config: &Config, start: Pose2) -> RunResult {
    run_keeping(config, start, Keep::Everything)
}

/// [`run`] keeping only what `keep` says: with [`Keep::Scores`], `samples` holds the last
/// sample alone and `image` nothing (a sweep's rows need no more).
pub fn run_keeping(config: &Config, start: Pose2, keep: Keep) -> RunResult {
    let mut samples = Recorder::new(keep, config.law.tau);
    let mut world = World::new(config, start);
    if config.sim.measure == Measure::Images {
        match ImageSource::new(config, start) {
            Ok(src) => world.images = Some(src),
            Err(e) => return score(config, start, start, samples, Some(e)),
        }
    }
    let mut law = FailSafe::new(controller(config, start), config.failsafe);
    let mut pose = premotion(config, start, &mut samples);
    let mut image = world.image_record();
    let failure = control(&mut world, &mut law, &mut pose, &mut samples, &mut image).err();
    let mut result = score(config, start, pose, samples, failure);
    if keep == Keep::Everything {
        result.image = image;
    }
    result
}

/// The control loop proper; `Err` carries the reason it stopped early.
fn control(
    world: &mut World,
    law: &mut FailSafe<Box<dyn Controller + Send>>,
    pose: &mut Pose2,
    samples: &mut Recorder,
    image: &mut ImageRecord,
) -> Result<(), String> {
    let dt = world.config.sim.dt;
    let every = ((ImageRecord::PERIOD_S / dt).round() as usize).max(1);
    let lag = (world.config.sim.faults.latency_s / dt).round() as usize;
    let first = world.frame_at(pose, None, true);
    law.begin(&first.observation())
        .map_err(|e| format!("initial tensor: {e}"))?;
    let mut limiter = CommandLimiter::new(world.config.law.saturation);
    let mut history: VecDeque<Pose2> = VecDeque::with_capacity(lag + 1);
    let horizon = law.inner().horizon_s() + 1.0;
    let steps = (horizon / dt).ceil() as usize;
    for k in 0..=steps {
        let t = k as f64 * dt;
        history.push_back(*pose);
        if history.len() > lag + 1 {
            history.pop_front();
        }
        // With latency the image in hand was taken `lag` periods ago.
        let seen = history[0];
        let frame = if world.frame_dropped() {
            None
        } else {
            let due = k % every == 0 && samples.keeps_everything();
            let record = due.then_some((t, &mut *image));
            Some(world.frame_at(&seen, record, law.inner().wants_tensor()))
        };
        let observation = frame.as_ref().map(Frame::observation);
        let n = observation.map_or(0, |o| o.triplets.len());
        let (wanted, out, state) = law.update(t, observation.as_ref().ok_or(Miss::NoFrame));
        let miss = match &state {
            SafetyState::Nominal => None,
            SafetyState::Holding { reason, .. } | SafetyState::Stopped { reason } => {
                Some(reason.clone())
            }
        };
        let command = limiter.apply(wanted, dt);
        samples.push(sample(Period {
            t,
            pose: *pose,
            command,
            out,
            tensor: observation.and_then(|o| o.tensor.ok()),
            triplets: n,
            state: &state,
            miss,
        }));
        if let Some(frame) = frame {
            world.recycle(frame);
        }
        if let SafetyState::Stopped { reason } = state {
            return Err(reason);
        }
        if out.is_some_and(|o| o.mode == Mode::Done) {
            return Ok(());
        }
        *pose = Unicycle::step(pose, command, dt);
        if !pose.is_finite() {
            return Err("the robot state became non-finite".into());
        }
        if !world.config.sim.room.contains(pose.x, pose.y) {
            return Err(format!("the robot left the room at t = {t:.2} s"));
        }
    }
    Err("the stop rule never fired".into())
}

/// The record of one period: what was commanded, from which tensor, in which state.
struct Period<'a> {
    t: f64,
    pose: Pose2,
    command: Velocity,
    out: Option<ControlOutput>,
    tensor: Option<Tensor1D>,
    triplets: usize,
    state: &'a SafetyState,
    miss: Option<String>,
}

fn sample(p: Period<'_>) -> Sample {
    let Period {
        t,
        pose,
        command,
        out,
        tensor,
        triplets,
        state,
        miss,
    } = p;
    let nan2 = [f64::NAN; 2];
    let phase = match (out, state) {
        (Some(o), _) => Phase::Control(o.mode),
        (None, SafetyState::Stopped { .. }) => Phase::Stopped,
        (None, _) => Phase::Hold,
    };
    Sample {
        t,
        pose,
        command,
        outputs: out.map_or(nan2, |o| o.outputs),
        references: out.map_or(nan2, |o| o.references),
        det: out.map_or(f64::NAN, |o| o.det),
        phase,
        tensor: tensor.unwrap_or(Tensor1D([f64::NAN; 8])),
        triplets,
        safety: state.label(),
        miss,
        belief: out.and_then(|o| o.belief),
    }
}

fn score(
    config: &Config,
    start: Pose2,
    final_pose: Pose2,
    samples: Recorder,
    failure: Option<String>,
) -> RunResult {
    let record = samples.finish();
    let mut result = RunResult {
        start,
        phi1: config.sim.phi1,
        final_pose,
        switch_time: record.switch_time,
        tracking_mse: record.tracking_mse,
        outcome: Outcome::Failed,
        failure,
        samples: record.samples,
        image: ImageRecord::default(),
    };
    let ok = config.sim.success;
    if result.failure.is_none()
        && result.position_error() <= ok.position_m
        && result.heading_error_deg() <= ok.heading_deg
    {
        result.outcome = Outcome::Reached;
    }
    result
}
