//! The closed loop: the simulated robot measures, the controller commands, the unicycle
//! moves, period after period, from the pre-motion to the stop rule, a failure, or the wall.
//! Only here is the true pose known; the controller is fed what a camera would give it.

use crate::config::{Config, Measure, TensorSource};
use crate::failure::RunFailure;
use crate::faults::{Mismatch, Spurious};
use crate::images::ImageSource;
use crate::measure::{
    identified_triplets_into, spurious_triplets, triplet_sensitivities, Eye, MeasurementModel, View,
};
use crate::record::Sample;
use crate::recorder::{Keep, Recorder};
use crate::scene::Scene;
use nalgebra::Point2;
use omniservo::bearing::{CentreSensitivity, TripletSensitivity};
use omniservo::control::Measurement;
use omniservo::observation::FrontendError;
use omniservo::run::{FrameSource, Phase as RunPhase, Run, RunStop};
use omniservo::{BearingTriplet, Pose2, Tensor1D, Unicycle, Velocity};
use omniservo_record::{ImageRecord, Outcome, RunResult};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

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
        let scene = Scene::of_kind(sim.scene, &sim.room, sim.points, &mut rng);
        let camera = config.camera();
        let mut model = MeasurementModel {
            extraction: sim.faults.believed_camera(&camera),
            camera,
            dropout: 0.0,
            camera_height: sim.camera_height,
            noise_px: sim.noise_px,
            noise_memory: sim.noise_memory(),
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
    ) -> Result<(), FrontendError> {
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
            Measured::Failed(e) => Measurement::Failed(*e),
        }
    }
}

/// Whether the robot of `config` fits the projection centre, so the camera gives it each
/// bearing's sensitivity to it.
pub(crate) fn centre_sensitive(config: &Config) -> bool {
    config.robot.law.localizes() && config.robot.robust.localizer.estimate_centre
}

/// What one frame measured; the triplets stay in the world's buffer.
enum Measured {
    Tensor(Tensor1D),
    Triplets,
    Failed(FrontendError),
}

/// One frame of the simulated camera at `pose`, measured only if the run asks.
struct SimFrame<'a> {
    world: &'a mut World,
    pose: Pose2,
    /// Where the current view's pixels go, when this period's are recorded.
    record: Option<(f64, &'a mut ImageRecord)>,
    measured: Option<Measured>,
}

impl FrameSource for SimFrame<'_> {
    fn track(&mut self) -> Result<(), FrontendError> {
        match &mut self.world.images {
            Some(src) => src.follow(&self.pose),
            // Projected points have nothing to follow.
            None => Ok(()),
        }
    }

    fn measure(&mut self) -> Measurement<'_> {
        let measured = self.world.measure(&self.pose, self.record.take());
        let measured = self.measured.insert(measured);
        self.world.measurement(measured)
    }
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

/// Runs the closed loop from `start`: the robot's [`Run`] (pre-motion, then the configured
/// law behind the fail-safe and the command limits) fed a frame at every control period,
/// until its stop rule fires or the run stops.
pub fn run(config: &Config, start: Pose2) -> RunResult {
    run_keeping(config, start, Keep::Everything)
}

/// [`run`] keeping only what `keep` says: with [`Keep::Scores`], `samples` holds the last
/// sample alone and `image` nothing (a sweep's rows need no more).
pub fn run_keeping(config: &Config, start: Pose2, keep: Keep) -> RunResult {
    let mut samples = Recorder::new(keep, config.robot.paper.tau);
    let mut world = World::new(config, start);
    if config.sim.measure == Measure::Images {
        match ImageSource::new(config, start) {
            Ok(src) => world.images = Some(src),
            Err(e) => return score(config, start, start, samples, Some(RunFailure::Images(e))),
        }
    }
    let mut run = Run::new(&config.run(config.phi1(start)));
    let mut pose = start;
    let mut image = ImageRecord::default();
    let failure = drive(&mut world, &mut run, &mut pose, &mut samples, &mut image).err();
    let mut result = score(config, start, pose, samples, failure);
    result.phi1_estimated = run.servo().estimated_phi1();
    result.centre_offset_px = run.servo().centre_offset_px();
    if keep == Keep::Everything {
        // The initial and target pixels at the end: the front end finds features on the way.
        result.image = ImageRecord {
            current: image.current,
            ..world.image_record()
        };
    }
    result
}

/// The loop: a frame every period (or its loss), the run's command applied to the exact
/// unicycle. Stamps put control's start at 0, so a sample's time is the law's; `Err`
/// carries the reason the run ended early.
fn drive(
    world: &mut World,
    run: &mut Run,
    pose: &mut Pose2,
    samples: &mut Recorder,
    image: &mut ImageRecord,
) -> Result<(), RunFailure> {
    let dt = world.config.sim.dt;
    let premotion = run.config().servo.premotion.periods(dt);
    let stamp = |k: usize| (k as f64 - premotion as f64) * dt;
    let every = ((ImageRecord::PERIOD_S / dt).round() as usize).max(1);
    let lag = (world.config.sim.faults.latency_s / dt).round() as usize;
    let control = (((run.servo().horizon_s() + 1.0) / dt).ceil()) as usize;
    let mut history: VecDeque<Pose2> = VecDeque::with_capacity(lag + 1);
    history.push_back(*pose);
    let mut period = run.start(stamp(0));
    for k in 1..=premotion + control {
        samples.push(Sample::of(&period, period.stamp, *pose));
        *pose = Unicycle::step(pose, period.command.unwrap_or(Velocity::ZERO), dt);
        if !pose.is_finite() {
            return Err(RunFailure::NonFiniteState);
        }
        if !world.config.sim.room.contains(pose.x, pose.y) {
            return Err(RunFailure::LeftRoom { t_s: period.stamp });
        }
        history.push_back(*pose);
        if history.len() > lag + 1 {
            history.pop_front();
        }
        period = if world.frame_dropped() {
            run.missing(stamp(k))
        } else {
            // With latency the image in hand was taken `lag` periods ago.
            let due = k >= premotion
                && (k - premotion).is_multiple_of(every)
                && samples.keeps_everything();
            let mut frame = SimFrame {
                pose: history[0],
                record: due.then_some((stamp(k), &mut *image)),
                world: &mut *world,
                measured: None,
            };
            run.frame(stamp(k), &mut frame)
        };
        match run.phase() {
            RunPhase::Done => {
                samples.push(Sample::of(&period, period.stamp, *pose));
                return Ok(());
            }
            RunPhase::Stopped => {
                samples.push(Sample::of(&period, period.stamp, *pose));
                return Err(failure(run.stopped()));
            }
            _ => {}
        }
    }
    samples.push(Sample::of(&period, period.stamp, *pose));
    Err(RunFailure::NeverDone)
}

/// The simulator's name for why the robot's run stopped.
fn failure(stop: Option<&RunStop>) -> RunFailure {
    match stop {
        Some(RunStop::Start(why)) => RunFailure::Images(*why),
        Some(RunStop::Begin(e)) => RunFailure::Begin(e.clone()),
        Some(RunStop::FailSafe(r)) => RunFailure::Stopped(r.clone()),
        Some(RunStop::Requested(why)) => RunFailure::Node {
            kind: "requested",
            reason: why.clone(),
        },
        None => RunFailure::NeverDone,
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
        phi1: config.phi1_mode(),
        final_pose,
        switch_time: record.switch_time,
        tracking_mse: record.tracking_mse,
        outcome: Outcome::Failed,
        failure,
        phi1_estimated: None,
        centre_offset_px: None,
        samples: record.samples,
        motion: record.motion,
        image: ImageRecord::default(),
    };
    let ok = config.sim.success;
    let (position_m, heading_deg) = (result.position_error(), result.heading_error_deg());
    if result.failure.is_none() {
        if position_m <= ok.position_m && heading_deg <= ok.heading_deg {
            result.outcome = Outcome::Reached;
        } else {
            result.failure = Some(RunFailure::OutsideTolerance {
                position_m,
                heading_deg,
                step2: record.step2,
                belief: result.samples.last().and_then(|s| s.belief),
            });
        }
    }
    result
}
