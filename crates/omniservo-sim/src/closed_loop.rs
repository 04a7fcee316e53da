//! The closed loop: the simulated robot measures, the controller commands, the unicycle
//! moves, period after period, from the pre-motion to the stop rule, a failure, or the wall.
//! Only here is the true pose known; the controller is fed what a camera would give it.

use crate::config::{Config, Measure, Phi1Mode, TensorSource};
use crate::failure::RunFailure;
use crate::faults::{Mismatch, Spurious};
use crate::images::ImageSource;
use crate::measure::{
    identified_triplets_into, spurious_triplets, triplet_sensitivities, Eye, MeasurementModel, View,
};
use crate::record::{Phase, Sample};
use crate::recorder::{Keep, Recorder};
use crate::scene::Scene;
use nalgebra::Point2;
use omniservo::bearing::{CentreSensitivity, TripletSensitivity};
use omniservo::control::{Measurement, SafetyState, Servo, ServoStep};
use omniservo::geometry::wrap_angle;
use omniservo::{BearingTriplet, Mode, Pose2, Tensor1D, Unicycle, Velocity};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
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
    pub failure: Option<RunFailure>,
    /// φ1 as the robot estimated it from its first tensor (`sim.phi1 = "estimated"`), radians.
    pub phi1_estimated: Option<f64>,
    /// The projection centre's offset (u, v, pixels) the robust law had fitted at the end.
    pub centre_offset_px: Option<[f64; 2]>,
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
    mismatches: Vec<Option<Mismatch>>,
    spurious: Vec<Spurious>,
    /// The initial and target views' sensitivities to the centre, when the robot fits it
    /// (the robust law with `robust.localizer.estimate_centre`).
    centre: Option<[Vec<Option<CentreSensitivity>>; 2]>,
    /// Rendered pictures and their front end (`measure = "images"`).
    images: Option<ImageSource>,
    /// Buffers kept from period to period (a run allocated five a period).
    buffers: Buffers,
}

/// The current view, the cameras that see it, and its correspondences with their ids.
#[derive(Default)]
struct Buffers {
    current: Option<View>,
    eye: Option<Eye>,
    found: Vec<(usize, BearingTriplet)>,
    /// Parallel to `found` when the robot fits the centre (see [`World::centre_sensitive`]).
    sensitivities: Vec<TripletSensitivity>,
    current_sensitivities: Vec<Option<CentreSensitivity>>,
}

impl World {
    fn new(config: &Config, start: Pose2) -> Self {
        let sim = &config.sim;
        let mut rng = ChaCha8Rng::seed_from_u64(sim.seed);
        let scene = Scene::on_walls(&sim.room, sim.points, &mut rng);
        let camera = sim.camera();
        let mut model = MeasurementModel {
            extraction: sim.faults.believed_camera(&camera),
            camera,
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
        let centre = centre_sensitive(config).then(|| {
            let mut eye = model.eye();
            [&initial, &target].map(|v| {
                let mut out = Vec::new();
                model.sensitivities(&mut eye, v, &mut out);
                out
            })
        });
        Self {
            config: config.clone(),
            scene,
            model,
            start,
            initial,
            target,
            rng,
            mismatches,
            spurious,
            centre,
            images: None,
            buffers: Buffers::default(),
        }
    }

    fn image_record(&self) -> ImageRecord {
        let (initial, target) = match &self.images {
            Some(src) => (
                src.initial.iter().map(|p| Some(*p)).collect(),
                src.target.iter().map(|p| Some(*p)).collect(),
            ),
            None => (self.initial.pixels.clone(), self.target.pixels.clone()),
        };
        let (width, height) = self.model.camera.size();
        ImageRecord {
            width,
            height,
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
            let (found, sensitivities, pixels) = src.observe(pose)?;
            if let Some((t, rec)) = record {
                rec.current.push((t, pixels));
            }
            self.buffers.found = found;
            self.buffers.sensitivities = sensitivities;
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
        if let Some([initial, target]) = &self.centre {
            self.model
                .sensitivities(eye, current, &mut b.current_sensitivities);
            let views = [&initial[..], &b.current_sensitivities[..], &target[..]];
            triplet_sensitivities(views, &b.found, &mut b.sensitivities);
        }
        Ok(())
    }

    /// Whether this period's frame is lost.
    fn frame_dropped(&mut self) -> bool {
        let p = self.config.sim.faults.dropped_frames;
        p > 0.0 && self.rng.random::<f64>() < p
    }

    /// What a camera at `pose` gives the robot: the tensor itself with the oracle, else the
    /// identified triplets (or why there are none); the current view's pixels go to `record`.
    fn measure(&mut self, pose: &Pose2, record: Option<(f64, &mut ImageRecord)>) -> Measured {
        if self.config.sim.tensor == TensorSource::Oracle {
            return Measured::Tensor(Tensor1D::from_poses(&self.start, pose));
        }
        match self.correspondences(pose, record) {
            Ok(()) => Measured::Triplets,
            Err(e) => Measured::Failed(e),
        }
    }

    /// The measurement a [`Measured`] stands for, lending the world's buffers.
    fn measurement<'a>(&'a self, measured: &'a Measured) -> Measurement<'a> {
        match measured {
            Measured::Tensor(t) => Measurement::Tensor(*t),
            Measured::Triplets if self.centre.is_some() => {
                Measurement::TripletsWithCentre(&self.buffers.found, &self.buffers.sensitivities)
            }
            Measured::Triplets => Measurement::Triplets(&self.buffers.found),
            Measured::Failed(e) => Measurement::Failed(e),
        }
    }
}

/// Whether the robot of `config` fits the projection centre, so the camera gives it each
/// bearing's sensitivity to it.
pub(crate) fn centre_sensitive(config: &Config) -> bool {
    config.sim.controller == crate::config::LawKind::Robust
        && config.robust.localizer.estimate_centre
}

/// What one frame measured; the triplets stay in the world's buffer.
enum Measured {
    Tensor(Tensor1D),
    Triplets,
    Failed(String),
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
fn premotion(servo: &Servo, dt: f64, start: Pose2, samples: &mut Recorder) -> Pose2 {
    let (steps, command) = servo.premotion().plan(dt);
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
            Err(e) => return score(config, start, start, samples, Some(RunFailure::Images(e))),
        }
    }
    let mut servo = Servo::new(&config.servo(config.phi1(start)));
    let mut pose = premotion(&servo, config.sim.dt, start, &mut samples);
    let mut image = ImageRecord::default();
    let failure = control(&mut world, &mut servo, &mut pose, &mut samples, &mut image).err();
    let mut result = score(config, start, pose, samples, failure);
    result.phi1_estimated = servo.estimated_phi1();
    result.centre_offset_px = servo.centre_offset_px();
    if keep == Keep::Everything {
        // The initial and target pixels at the end: the front end finds features on the way.
        result.image = ImageRecord {
            current: image.current,
            ..world.image_record()
        };
    }
    result
}

/// The control loop proper; `Err` carries the reason it stopped early.
fn control(
    world: &mut World,
    servo: &mut Servo,
    pose: &mut Pose2,
    samples: &mut Recorder,
    image: &mut ImageRecord,
) -> Result<(), RunFailure> {
    let dt = world.config.sim.dt;
    let every = ((ImageRecord::PERIOD_S / dt).round() as usize).max(1);
    let lag = (world.config.sim.faults.latency_s / dt).round() as usize;
    let first = world.measure(pose, None);
    servo
        .begin(world.measurement(&first))
        .map_err(RunFailure::Begin)?;
    let mut history: VecDeque<Pose2> = VecDeque::with_capacity(lag + 1);
    let horizon = servo.horizon_s() + 1.0;
    let steps = (horizon / dt).ceil() as usize;
    for k in 0..=steps {
        let t = k as f64 * dt;
        history.push_back(*pose);
        if history.len() > lag + 1 {
            history.pop_front();
        }
        // With latency the image in hand was taken `lag` periods ago.
        let seen = history[0];
        let measured = if world.frame_dropped() {
            None
        } else {
            let due = k % every == 0 && samples.keeps_everything();
            let record = due.then_some((t, &mut *image));
            Some(world.measure(&seen, record))
        };
        let measurement = measured
            .as_ref()
            .map_or(Measurement::Missing, |m| world.measurement(m));
        let step = servo.step(t, dt, measurement);
        samples.push(sample(t, *pose, &step));
        if let SafetyState::Stopped { reason } = step.state {
            return Err(RunFailure::Stopped(reason));
        }
        if step.output.is_some_and(|o| o.mode == Mode::Done) {
            return Ok(());
        }
        *pose = Unicycle::step(pose, step.command, dt);
        if !pose.is_finite() {
            return Err(RunFailure::NonFiniteState);
        }
        if !world.config.sim.room.contains(pose.x, pose.y) {
            return Err(RunFailure::LeftRoom { t_s: t });
        }
    }
    Err(RunFailure::NeverDone)
}

/// The record of one control period: what the servo commanded, from which tensor, in which
/// state, with the pose only the simulator knows.
fn sample(t: f64, pose: Pose2, step: &ServoStep) -> Sample {
    let nan2 = [f64::NAN; 2];
    let out = step.output;
    let phase = match (out, &step.state) {
        (Some(o), _) => Phase::Control(o.mode),
        (None, SafetyState::Stopped { .. }) => Phase::Stopped,
        (None, _) => Phase::Hold,
    };
    let miss = match &step.state {
        SafetyState::Nominal => None,
        SafetyState::Holding { reason, .. } => Some(reason.to_string()),
        SafetyState::Stopped { reason } => Some(reason.to_string()),
    };
    Sample {
        t,
        pose,
        command: step.command,
        outputs: out.and_then(|o| o.outputs()).unwrap_or(nan2),
        references: out.and_then(|o| o.references()).unwrap_or(nan2),
        det: out.and_then(|o| o.det()).unwrap_or(f64::NAN),
        phase,
        tensor: step.tensor.unwrap_or(Tensor1D([f64::NAN; 8])),
        triplets: step.triplets,
        safety: step.state.label(),
        miss,
        belief: out.and_then(|o| o.belief()),
    }
}

fn score(
    config: &Config,
    start: Pose2,
    final_pose: Pose2,
    samples: Recorder,
    failure: Option<RunFailure>,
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
        phi1_estimated: None,
        centre_offset_px: None,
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
