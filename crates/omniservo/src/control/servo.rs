//! The robot side of the loop as one object: the tensor's estimation with its warm start and
//! its memory of wrong correspondences, the law (the paper's or ours), the fail-safe and the
//! command limits. The simulator, the ROS 2 node and any replay are shells around it: they
//! supply each frame's identified bearing triplets and apply the command it returns.

use super::{
    CommandLimiter, ControlError, ControlOutput, Controller, EpipolarLaw, EpipolarParams, FailSafe,
    HomographyLaw, HomographyParams, LawParams, Miss, NoTensor, Observation, RobustLaw,
    RobustLawParams, SafetyState, ServoConfig, TwoStepLaw,
};
use crate::bearing::{geometry_from_drive, BearingTriplet, TripletSensitivity};
use crate::geometry::{Pose2, Velocity};
use crate::localize::motion_geometry;
use crate::observation::FrontendError;
use crate::tensor::{msac_from, Estimator, InlierMemory, RobustParams, Tensor1D, WarmStart};

/// Which law drives the robot, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawConfig {
    /// The paper's two-step sliding-mode law (§3), told φ1 in its parameters.
    Paper(LawParams),
    /// The paper's law with φ1 estimated, as the paper does, from the images: the initial
    /// camera's heading in the decomposition of the first tensor after the pre-motion (the
    /// geometry its bearings see in front and whose motion is the straight drive).
    PaperEstimatedPhi1(LawParams),
    /// Ours: localize from the images, align, drive, rotate (docs/robust-law.md).
    Robust(RobustLawParams),
    /// The `epipolar` peer (docs/peers.md).
    Epipolar(EpipolarParams),
    /// The `homography` peer (docs/peers.md).
    Homography(HomographyParams),
}

/// The straight drive before control (docs/method.md, "Pre-motion"): identical initial and
/// current views make the tensor degenerate. It lasts `distance / speed` seconds of the
/// frames' stamps, through the command limits, on every shell.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Premotion {
    /// Metres driven straight ahead.
    pub distance: f64,
    /// m/s.
    pub speed: f64,
    /// Whether the front end follows the frames of the drive (a tracker sees the motion it
    /// must keep its features through); the law reads none of them.
    pub track: bool,
}

impl Default for Premotion {
    fn default() -> Self {
        Self {
            distance: 0.1,
            speed: 0.1,
            track: true,
        }
    }
}

impl Premotion {
    /// Stamps closer than this to the drive's end count as at it (ROS stamps are whole
    /// nanoseconds; a simulator's sums of periods carry rounding), seconds.
    const STAMP_TOLERANCE_S: f64 = 1e-6;

    /// How long the drive lasts, seconds.
    pub fn duration_s(&self) -> f64 {
        self.distance / self.speed
    }

    /// Whether the drive is over `elapsed` seconds after its first frame (a stamp that is
    /// not a number ends it: it cannot be timed).
    pub fn is_over(&self, elapsed: f64) -> bool {
        elapsed.is_nan() || elapsed >= self.duration_s() - Self::STAMP_TOLERANCE_S
    }

    /// How many frames a camera with period `dt` sees before the drive is over: the first
    /// control frame is this many periods after the first.
    pub fn periods(&self, dt: f64) -> usize {
        (0..).find(|&k| self.is_over(k as f64 * dt)).unwrap_or(0)
    }
}

/// What the camera gave for one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measurement<'a> {
    /// Bearing triplets, each with the id of its feature (stable over the run).
    Triplets(&'a [(usize, BearingTriplet)]),
    /// The same, with each triplet's sensitivity to the projection centre (parallel): the
    /// robust law then fits the centre's offset
    /// ([`super::LocalizerParams::estimate_centre`]).
    TripletsWithCentre(&'a [(usize, BearingTriplet)], &'a [TripletSensitivity]),
    /// The tensor itself, unnormalized (the simulator's oracle from the true poses, eq. (3)).
    Tensor(Tensor1D),
    /// The frame came, but the front end failed on it.
    Failed(FrontendError),
    /// No frame arrived this period.
    Missing,
}

/// What the servo did with one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoStep {
    /// The command to send, within the limits.
    pub command: Velocity,
    /// The law's output, when it produced one (not when the fail-safe held or stopped).
    pub output: Option<ControlOutput>,
    pub state: SafetyState,
    /// The normalized tensor of the frame, when it was estimated and normalized.
    pub tensor: Option<Tensor1D>,
    /// How many triplets the law was given (MSAC's inliers with `msac`).
    pub triplets: usize,
}

/// The law a servo runs: one of the two, without dynamic dispatch (boxed: both are large).
#[derive(Debug, Clone)]
enum Law {
    Paper(Box<TwoStepLaw>),
    Robust(Box<RobustLaw>),
    Epipolar(Box<EpipolarLaw>),
    Homography(Box<HomographyLaw>),
}

impl Controller for Law {
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        match self {
            Self::Paper(l) => l.begin(initial),
            Self::Robust(l) => l.begin(initial),
            Self::Epipolar(l) => l.begin(initial),
            Self::Homography(l) => l.begin(initial),
        }
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        match self {
            Self::Paper(l) => l.update(t, frame),
            Self::Robust(l) => l.update(t, frame),
            Self::Epipolar(l) => l.update(t, frame),
            Self::Homography(l) => l.update(t, frame),
        }
    }

    fn horizon_s(&self) -> f64 {
        match self {
            Self::Paper(l) => l.horizon_s(),
            Self::Robust(l) => l.horizon_s(),
            Self::Epipolar(l) => l.horizon_s(),
            Self::Homography(l) => l.horizon_s(),
        }
    }

    fn wants_tensor(&self) -> bool {
        match self {
            Self::Paper(l) => l.wants_tensor(),
            Self::Robust(l) => l.wants_tensor(),
            Self::Epipolar(l) => l.wants_tensor(),
            Self::Homography(l) => l.wants_tensor(),
        }
    }

    fn applied(&mut self, command: Velocity) {
        match self {
            Self::Paper(l) => l.applied(command),
            Self::Robust(l) => l.applied(command),
            Self::Epipolar(l) => l.applied(command),
            Self::Homography(l) => l.applied(command),
        }
    }
}

/// One frame's measurement, owned; its triplets' buffer goes back to the servo afterwards.
struct Frame {
    tensor: Result<Tensor1D, NoTensor>,
    raw: Option<Tensor1D>,
    triplets: Vec<BearingTriplet>,
    /// Their feature ids, parallel to `triplets`.
    features: Vec<usize>,
    /// Parallel to `triplets`, or empty.
    sensitivities: Vec<TripletSensitivity>,
}

impl Frame {
    fn observation(&self) -> Observation<'_> {
        Observation {
            tensor: self.tensor.as_ref().copied(),
            raw: self.raw,
            triplets: &self.triplets,
            features: &self.features,
            sensitivities: &self.sensitivities,
        }
    }

    fn without_triplets(tensor: Result<Tensor1D, NoTensor>, raw: Option<Tensor1D>) -> Self {
        Self {
            tensor,
            raw,
            triplets: Vec::new(),
            features: Vec::new(),
            sensitivities: Vec::new(),
        }
    }
}

/// The robot side of the loop; see the module documentation.
#[derive(Debug, Clone)]
pub struct Servo {
    config: ServoConfig,
    law: FailSafe<Law>,
    /// φ1 as estimated at `begin`, with [`LawConfig::PaperEstimatedPhi1`].
    phi1: Option<f64>,
    limiter: CommandLimiter,
    /// The last estimate (unnormalized), MSAC's warm start.
    previous: Option<Tensor1D>,
    /// The last system's eigenbasis, the least-squares estimators' warm start.
    warm: WarmStart,
    /// Which features MSAC keeps finding wrong.
    memory: InlierMemory,
    /// Frames measured so far: MSAC's seed moves with it.
    frames: u64,
    /// The triplets', ids' and sensitivities' buffers, kept from frame to frame.
    spare: (Vec<BearingTriplet>, Vec<usize>, Vec<TripletSensitivity>),
}

impl Servo {
    pub fn new(config: &ServoConfig) -> Self {
        let law = match config.law {
            LawConfig::Paper(p) | LawConfig::PaperEstimatedPhi1(p) => {
                Law::Paper(Box::new(TwoStepLaw::new(p)))
            }
            LawConfig::Robust(p) => {
                let mut p = p;
                p.premotion_m = config.premotion.distance;
                p.arrival_view_deg = config.failsafe.arrival_view_deg;
                Law::Robust(Box::new(RobustLaw::new(p)))
            }
            LawConfig::Epipolar(p) => Law::Epipolar(Box::new(EpipolarLaw::new(p))),
            LawConfig::Homography(p) => Law::Homography(Box::new(HomographyLaw::new(p))),
        };
        Self {
            law: FailSafe::new(law, config.failsafe),
            config: *config,
            phi1: None,
            limiter: CommandLimiter::new(config.limits),
            previous: None,
            warm: WarmStart::default(),
            memory: InlierMemory::new(),
            frames: 0,
            spare: (Vec::new(), Vec::new(), Vec::new()),
        }
    }

    /// The longest the law may take once started, seconds.
    pub fn horizon_s(&self) -> f64 {
        self.law.inner().horizon_s()
    }

    /// Starts control on the first frame after the pre-motion (T^ini for the paper's law),
    /// which drove `driven_m` metres straight ahead.
    pub fn begin(
        &mut self,
        measurement: Measurement<'_>,
        driven_m: f64,
    ) -> Result<(), ControlError> {
        let frame = self.measure(measurement, true);
        let result = match &frame {
            Some(f) => self.start(&f.observation(), driven_m),
            None => Err(ControlError::Estimate(NoTensor::NoFrame)),
        };
        self.recycle(frame);
        result
    }

    /// The projection centre's offset (u, v, pixels) the robust law reads bearings with, when
    /// it fits one (`None` for the paper's law).
    pub fn centre_offset_px(&self) -> Option<[f64; 2]> {
        match self.law.inner() {
            Law::Robust(law) => law.centre_offset_px(),
            Law::Paper(_) | Law::Epipolar(_) | Law::Homography(_) => None,
        }
    }

    /// φ1 as the servo estimated it from the images, once started with
    /// [`LawConfig::PaperEstimatedPhi1`], radians.
    pub fn estimated_phi1(&self) -> Option<f64> {
        self.phi1
    }

    fn start(&mut self, first: &Observation<'_>, driven_m: f64) -> Result<(), ControlError> {
        match self.law.inner_mut() {
            Law::Robust(law) => law.set_premotion_m(driven_m),
            Law::Epipolar(law) => law.set_premotion_m(driven_m),
            Law::Homography(law) => law.set_premotion_m(driven_m),
            Law::Paper(_) => {}
        }
        if let LawConfig::PaperEstimatedPhi1(p) = self.config.law {
            let drive = Pose2::new(0.0, driven_m, 0.0);
            // Where the decomposition has no geometry (a drive along the line to the target:
            // collinear centres), the scene triangulated from the drive has.
            let phi1 = match motion_geometry(first, drive) {
                Ok(g) => g.initial.phi,
                Err(e) => geometry_from_drive(first.triplets, drive)
                    .map(|(initial, _)| initial.phi)
                    .ok_or(ControlError::Localize(e))?,
            };
            self.phi1 = Some(phi1);
            let law = TwoStepLaw::new(LawParams { phi1, ..p });
            self.law = FailSafe::new(Law::Paper(Box::new(law)), self.config.failsafe);
        }
        self.law.begin(first)
    }

    /// The command for the frame taken `t` seconds after [`Servo::begin`], `dt` seconds
    /// after the previous command, through the fail-safe and the limits.
    pub fn step(&mut self, t: f64, dt: f64, measurement: Measurement<'_>) -> ServoStep {
        let wanted = self.law.inner().wants_tensor();
        let frame = self.measure(measurement, wanted);
        let observation = frame.as_ref().map(Frame::observation);
        let triplets = observation.map_or(0, |o| o.triplets.len());
        let (command, output, state) = self
            .law
            .update(t, observation.as_ref().ok_or(Miss::NoFrame));
        let command = self.limiter.apply(command, dt);
        self.law.inner_mut().applied(command);
        let step = ServoStep {
            command,
            output,
            state,
            tensor: observation.and_then(|o| o.tensor.ok()),
            triplets,
        };
        self.recycle(frame);
        step
    }

    /// A command from outside the law (the pre-motion's) through the same limits.
    pub fn limit(&mut self, wanted: Velocity, dt: f64) -> Velocity {
        self.limiter.apply(wanted, dt)
    }

    fn recycle(&mut self, frame: Option<Frame>) {
        if let Some(f) = frame {
            self.spare = (f.triplets, f.features, f.sensitivities);
        }
    }

    /// The frame a measurement makes: its triplets and, when `wanted`, the estimated tensor.
    fn measure(&mut self, measurement: Measurement<'_>, wanted: bool) -> Option<Frame> {
        let (found, sensitivities) = match measurement {
            Measurement::Missing => return None,
            Measurement::Tensor(t) => {
                self.frames += 1;
                let tensor = t.normalized().map_err(NoTensor::from);
                return Some(Frame::without_triplets(tensor, Some(t)));
            }
            Measurement::Failed(why) => {
                self.frames += 1;
                let fault = NoTensor::Frontend(why);
                return Some(Frame::without_triplets(Err(fault), None));
            }
            Measurement::Triplets(found) => (found, &[][..]),
            Measurement::TripletsWithCentre(found, s) => (found, s),
        };
        self.frames += 1;
        let (mut triplets, mut features, mut kept_sensitivities) = std::mem::take(&mut self.spare);
        triplets.clear();
        features.clear();
        kept_sensitivities.clear();
        let sensitive = sensitivities.len() == found.len();
        let frame = |tensor, raw, places: Option<&[usize]>| {
            let mut keep = |i: usize| {
                let (id, t) = found[i];
                triplets.push(t);
                features.push(id);
                if sensitive {
                    kept_sensitivities.push(sensitivities[i]);
                }
            };
            match places {
                Some(places) => places.iter().for_each(|&i| keep(i)),
                None => {
                    // Every triplet, in bulk (a loop period's most common case).
                    triplets.extend(found.iter().map(|&(_, t)| t));
                    features.extend(found.iter().map(|&(id, _)| id));
                    if sensitive {
                        kept_sensitivities.extend_from_slice(sensitivities);
                    }
                }
            }
            Frame {
                tensor,
                raw,
                triplets,
                features,
                sensitivities: kept_sensitivities,
            }
        };
        if !wanted {
            return Some(frame(Err(NoTensor::NotAsked), None, None));
        }
        let pending = || Err(NoTensor::NotAsked);
        let (mut f, estimate) = match self.config.estimator {
            Estimator::Msac => {
                let mut places = Vec::new();
                let estimate = self.msac(found, &mut places);
                (frame(pending(), None, Some(&places)), estimate)
            }
            e => {
                let f = frame(pending(), None, None);
                let estimate = e.estimate_warm(&f.triplets, &mut self.warm);
                (f, estimate)
            }
        };
        f.raw = estimate.as_ref().ok().map(|est| est.tensor);
        let tensor = estimate.and_then(|est| {
            self.previous = Some(est.tensor);
            est.tensor.normalized()
        });
        f.tensor = tensor.map_err(NoTensor::from);
        Some(f)
    }

    /// MSAC warm-started from the last estimate, over the features not known to be wrong;
    /// the inliers' places in `found` go to `places` (all of the candidates' when it fails).
    fn msac(
        &mut self,
        found: &[(usize, BearingTriplet)],
        places: &mut Vec<usize>,
    ) -> Result<crate::tensor::Estimate, crate::tensor::TensorError> {
        let chosen: Vec<usize> = (0..found.len())
            .filter(|&i| !self.memory.excluded(found[i].0))
            .collect();
        let (ids, candidates): (Vec<usize>, Vec<BearingTriplet>) =
            chosen.iter().map(|&i| found[i]).unzip();
        let params = RobustParams {
            seed: self.config.msac.seed ^ self.frames.wrapping_mul(0x9E37_79B9),
            ..self.config.msac
        };
        match msac_from(&candidates, &params, self.previous.as_ref()) {
            Ok(r) => {
                let mut inlier = vec![false; candidates.len()];
                r.inliers.iter().for_each(|&i| inlier[i] = true);
                self.memory.record(&ids, &inlier);
                places.extend(r.inliers.iter().map(|&i| chosen[i]));
                Ok(r.estimate)
            }
            Err(e) => {
                *places = chosen;
                Err(e)
            }
        }
    }
}
