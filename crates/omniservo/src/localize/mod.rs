//! Where the robot is, from images alone: the initial camera's pose from the tensor's
//! decomposition (a constant of the run, averaged over well-conditioned frames), the scene
//! triangulated from the initial and target rays, and the current pose resected from the
//! current bearings, fused with the robot's own commands.
//!
//! Why resection and not the tensor near the target: where the current and target centres
//! meet, the tensor degenerates (docs/method.md, "Degeneracy") but the resection does not. And
//! since every triangulated point lies exactly on its target ray, the resected pose is zero
//! where the current bearings match the target image, whatever the depths. Under noise in
//! the target image the fixed point is a least-squares fit weighted by the map's depths:
//! the accuracy floor's best-fit pose when they are right, off from it by the noise times
//! their relative errors — which is why the depths come from a bundle adjustment.

mod error;
mod map;
pub(crate) mod motion_check;
mod records;

use crate::bearing::{bearing_residual, Bearing, BearingTriplet, TripletSensitivity};
use crate::bearing::{ray_direction, refine_three_view, triangulate, Loss, Resector};
use crate::geometry::{wrap_angle, Pose2, Velocity};
use crate::observation::Observation;
use crate::param::ParamError;
use crate::robot::Unicycle;
use crate::tensor::{score_cheirality, TensorGeometry};
pub use error::LocalizeError;
use map::Map;
pub(crate) use map::{key, Key};
use nalgebra::{Matrix2, Point2, Vector2};
use records::{per_frames, Records};

/// Tuning of the [`Localizer`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct LocalizerParams {
    /// Weight of each resected pose against the pose predicted from the commands.
    pub gain: f64,
    /// A frame that follows a resection by less than this (seconds) is not resected, unless
    /// the one before it was not either: the belief then moves by the commands alone. So
    /// every other frame is resected at 20 Hz and 100 Hz, every frame at 10 Hz and slower
    /// (0: every frame), for half the work and almost the same accuracy
    /// (docs/decisions/2026-12-16-localizer-rate.md).
    pub resect_period_s: f64,
    /// Scale of the Cauchy loss on bearing residuals, radians.
    pub cauchy_rad: f64,
    /// Frames whose current camera is closer than this (units of the initial distance) to
    /// the initial or target camera do not update the initial pose: the tensor degenerates.
    pub min_separation: f64,
    /// Fit the projection centre's offset in the map's adjustments and read every bearing
    /// with it, where the frames carry their sensitivities to it
    /// ([`Observation::sensitivities`]).
    pub estimate_centre: bool,
    /// The largest offset believed, pixels: past it the fit is a wrong geometry's (a wrong
    /// first tensor under noise can fit 25 px), and the map is adjusted without it.
    pub max_centre_offset_px: f64,
}

impl Default for LocalizerParams {
    fn default() -> Self {
        Self {
            gain: 0.05,
            resect_period_s: 0.1,
            cauchy_rad: 0.01,
            min_separation: 0.15,
            estimate_centre: true,
            max_centre_offset_px: 15.0,
        }
    }
}

impl LocalizerParams {
    /// Rejects values the localizer cannot run with; the error names the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        let gain = |x: f64| x > 0.0 && x <= 1.0;
        ParamError::check("localizer.gain", self.gain, gain, "must be in (0, 1]")?;
        let period = |x: f64| (0.0..=1.0).contains(&x);
        let reason = "must be in [0, 1] s";
        ParamError::check(
            "localizer.resect_period_s",
            self.resect_period_s,
            period,
            reason,
        )?;
        // Below a hundredth of a milliradian every residual is an outlier.
        let scale = |x: f64| (1e-5..=1.0).contains(&x);
        let reason = "must be in [1e-5, 1] rad";
        ParamError::check("localizer.cauchy_rad", self.cauchy_rad, scale, reason)?;
        let separation = |x: f64| (0.0..1.0).contains(&x);
        let reason = "must be in [0, 1) initial distances";
        ParamError::check(
            "localizer.min_separation",
            self.min_separation,
            separation,
            reason,
        )?;
        let offset = |x: f64| x > 0.0 && x.is_finite();
        let reason = "must be > 0 px";
        ParamError::check(
            "localizer.max_centre_offset_px",
            self.max_centre_offset_px,
            offset,
            reason,
        )
    }

    /// The map's limit on the centre's offset, when it fits one.
    fn centre_limit(&self) -> Option<f64> {
        self.estimate_centre.then_some(self.max_centre_offset_px)
    }
}

/// |sin| of the angle between the initial and target rays below which a point is not
/// triangulated (rays closer than ~1.7° to parallel).
const MIN_RAY_ANGLE: f64 = 0.03;

/// The initial pose as an information-weighted mean of its two free parameters (direction
/// β from the target, heading φ1): a constant of the run, seen better from some places than
/// others (three collinear centres leave one combination almost free).
#[derive(Debug, Clone, Copy)]
struct InitialMean {
    information: Matrix2<f64>,
    weighted: Vector2<f64>,
}

impl InitialMean {
    /// Information of the decomposition's first guess (about one radian).
    const PRIOR: f64 = 1.0;

    fn new(guess: &Pose2) -> Self {
        let information = Matrix2::identity() * Self::PRIOR;
        Self {
            information,
            weighted: information * Vector2::new(guess.y.atan2(guess.x), guess.phi),
        }
    }

    /// (β, φ1) of `p`, unwrapped to lie within π of the mean's own (unwrapped) parameters —
    /// not of a pose rebuilt from them, whose β may come back on the other side of ±π.
    fn params(p: &Pose2, near: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            near.x + wrap_angle(p.y.atan2(p.x) - near.x),
            near.y + wrap_angle(p.phi - near.y),
        )
    }

    fn mean_params(&self) -> Vector2<f64> {
        self.information
            .cholesky()
            .map_or(Vector2::zeros(), |c| c.solve(&self.weighted))
    }

    /// Adds a pose with its information; an information matrix that is not positive
    /// definite (a refinement that did not converge, or lost precision in the Schur
    /// complement) would throw the mean anywhere, and is refused.
    fn add(&mut self, p: &Pose2, information: &Matrix2<f64>) {
        if !information.iter().all(|x| x.is_finite()) || information.cholesky().is_none() {
            return;
        }
        let near = self.mean_params();
        self.information += information;
        self.weighted += information * Self::params(p, &near);
    }

    fn mean(&self) -> Pose2 {
        let x = self.mean_params();
        let (s, c) = x[0].sin_cos();
        Pose2::new(c, s, wrap_angle(x[1]))
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct ScalarMean {
    w: f64,
    sum: f64,
}

impl ScalarMean {
    fn add(&mut self, v: f64, w: f64) {
        self.w += w;
        self.sum += w * v;
    }
    fn mean(&self) -> f64 {
        self.sum / self.w
    }
}

/// The robot's belief about its pose in the target frame (see the module doc).
#[derive(Debug, Clone)]
pub struct Localizer {
    params: LocalizerParams,
    initial: InitialMean,
    /// The current pose in units of the initial distance.
    pose: Pose2,
    /// Metres per unit, from the pre-motion and then from the commands driven.
    scale: ScalarMean,
    /// The robot's dead-reckoned pose in the initial camera's frame, metres.
    odometry: Pose2,
    /// Seconds since the initial pose was last refined.
    since_refined: f64,
    /// Seconds and frames since the last frame resected (see
    /// [`LocalizerParams::resect_period_s`]); a resection stands for the frames skipped.
    since_resected: (f64, u32),
    /// Each correspondence's running mean |resection residual|, keyed by its initial and
    /// target bearings (both frozen for a feature's whole life): a wrong correspondence stays
    /// wrong, and once the tensor is no longer estimated this is what catches it. Left-out
    /// ones are still scored (see [`Localizer::review`]), so a good one can come back.
    records: Records,
    map: Map,
    /// Buffers reused from frame to frame.
    split: Split,
    resected: Resected,
}

/// A frame's correspondences: the ids of all, the used ones with their ids, and the
/// left-out ones.
#[derive(Debug, Clone, Default)]
struct Split {
    all: Vec<usize>,
    /// As measured, and read with the centre's offset (the same when there is none).
    kept: Vec<BearingTriplet>,
    read: Vec<BearingTriplet>,
    /// The kept ones' sensitivities to the centre (empty when the frame has none).
    sensitivities: Vec<TripletSensitivity>,
    ids: Vec<usize>,
    /// The kept ones' feature ids (empty when the frame has none).
    features: Vec<usize>,
    excluded: Vec<(usize, BearingTriplet)>,
    /// The kept ones with a record (see [`Localizer::update`]), as measured and read.
    vetted: Vec<BearingTriplet>,
    vetted_read: Vec<BearingTriplet>,
    vetted_sensitivities: Vec<TripletSensitivity>,
    vetted_features: Vec<usize>,
}

/// What a resection was given: the ids of the correspondences with a point, the points and
/// their current bearings.
#[derive(Debug, Clone, Default)]
struct Resected {
    used: Vec<usize>,
    points: Vec<Point2<f64>>,
    bearings: Vec<Bearing>,
    resector: Resector,
}

fn pose_gap(a: &Pose2, b: &Pose2) -> f64 {
    (a.position() - b.position()).norm() + wrap_angle(a.phi - b.phi).abs()
}

/// The cheirality winners among a tensor's geometries (all of them without bearings), from
/// MSAC's tensor as it is (no algebraic refit: docs/decisions/2026-12-14-robust-map.md).
fn plausible(frame: &Observation<'_>) -> Vec<TensorGeometry> {
    let Some(tensor) = frame.any_tensor() else {
        return Vec::new();
    };
    let all = tensor.decompose();
    if frame.triplets.is_empty() {
        return all;
    }
    let scores: Vec<usize> = all
        .iter()
        .map(|g| score_cheirality(g, frame.triplets))
        .collect();
    let best = scores.iter().copied().max().unwrap_or(0);
    all.into_iter()
        .zip(scores)
        .filter(|&(_, s)| s == best && s > 0)
        .map(|(g, _)| g)
        .collect()
}

/// Of the geometries of a first frame's tensor that its bearings see in front (cheirality),
/// the one whose current camera sits where the drive `odometry` (metres, in the initial
/// camera's frame) put it, in units of the initial distance. `Err` when none fits, or when the
/// best disagrees with the motion by more than `MOTION_GATE` (the tensor's wrong root).
pub fn motion_geometry(
    frame: &Observation<'_>,
    odometry: Pose2,
) -> Result<TensorGeometry, LocalizeError> {
    if frame.any_tensor().is_none() {
        return Err(LocalizeError::NoInitialTensor(frame.tensor.err().cloned()));
    }
    let driven = odometry.position().coords;
    let prior = |g: &TensorGeometry| {
        let d = g.initial.to_local(&g.current.position());
        let along = d.dot(&driven) / (d.norm() * driven.norm()).max(f64::MIN_POSITIVE);
        wrap_angle(g.current.phi - g.initial.phi - odometry.phi).abs() + (1.0 - along)
    };
    let g = plausible(frame)
        .into_iter()
        .min_by(|a, b| prior(a).total_cmp(&prior(b)))
        .ok_or(LocalizeError::NoGeometry)?;
    if prior(&g) > MOTION_GATE {
        return Err(LocalizeError::WrongRoot);
    }
    Ok(g)
}

/// The initial pose is a constant: refining it against a frame at most this often (seconds)
/// loses nothing (consecutive frames say nearly the same) and saves most of the work.
const REFINE_PERIOD_S: f64 = 0.25;

/// Largest disagreement (radians of heading change plus 1 − cos of the angle between the
/// directions of motion) between the first geometry and the straight motion that led to it:
/// past it the geometry is the tensor's wrong root or the noise's, and the start waits for a
/// longer baseline.
const MOTION_GATE: f64 = 0.4;

/// Largest jump (units of the initial distance, plus radians) between the predicted pose
/// and a frame's refined one that is believed.
const GATE: f64 = 0.3;

/// Fewest mapped points a frame's resection is believed from. A pose has three unknowns: from
/// three bearings it is exactly determined, and one wrong bearing (a slipped track) moves it
/// with nothing to show; two to spare let the residuals show it. With fewer the frame is a
/// miss and the prediction stands (a fisheye turning fast in a re-approach kept 3 triplets,
/// whose poses were 5–30 cm off).
const MIN_RESECTION_POINTS: usize = 5;

impl Localizer {
    /// Starts from the first frame after the pre-motion, which took the robot to `odometry`
    /// (metres, in the initial camera's frame): of the tensor's geometries, the one whose
    /// current camera sits where the motion says, refined against the bearings.
    pub fn begin(
        params: LocalizerParams,
        frame: &Observation<'_>,
        odometry: Pose2,
    ) -> Result<Self, LocalizeError> {
        let mut g = motion_geometry(frame, odometry)?;
        let driven = odometry.position().coords;
        let mut initial = InitialMean::new(&g.initial);
        let cauchy = params.cauchy_rad;
        if let Some(r) = refine_three_view(&g.initial, &g.current, frame.triplets, cauchy)
            .filter(|r| pose_gap(&r.initial, &g.initial) + pose_gap(&r.current, &g.current) < GATE)
        {
            initial.add(&r.initial, &r.information);
            g.current = r.current;
        }
        let baseline = (g.current.position() - initial.mean().position()).norm();
        let premotion_m = driven.norm();
        if !(premotion_m > 0.0 && baseline > 0.0) {
            return Err(LocalizeError::NoBaseline);
        }
        let mut scale = ScalarMean::default();
        scale.add(premotion_m / baseline, premotion_m * premotion_m);
        let mut me = Self {
            params,
            initial,
            pose: g.current,
            scale,
            odometry,
            since_refined: 0.0,
            // The first update comes 0 s after the first frame and is resected all the same.
            since_resected: (f64::INFINITY, 0),
            records: Records::new(frame.triplets, frame.features),
            split: Split::default(),
            resected: Resected::default(),
            map: Map::new(
                frame.triplets,
                frame.features,
                frame.sensitivities,
                params.centre_limit(),
            ),
        };
        let mut ids = Vec::new();
        me.records.ids_of(frame.triplets, frame.features, &mut ids);
        if let Some(p) = me.resect(frame.triplets, &ids, g.current, 1) {
            me.pose = p;
        }
        Ok(me)
    }

    /// The believed pose in metres.
    pub fn pose_m(&self) -> Pose2 {
        let k = self.scale.mean();
        Pose2::new(self.pose.x * k, self.pose.y * k, self.pose.phi)
    }

    /// The initial pose in units: the map's once adjusted, the running mean before.
    fn initial_pose(&self) -> Pose2 {
        self.map.initial().unwrap_or_else(|| self.initial.mean())
    }

    /// The dead reckoning from the commands since the start, metres, in the initial camera's
    /// frame (what a new start from a later frame is given, see [`Localizer::begin`]).
    pub fn odometry_m(&self) -> Pose2 {
        self.odometry
    }

    /// The believed initial pose in metres.
    pub fn initial_m(&self) -> Pose2 {
        let (p, k) = (self.initial_pose(), self.scale.mean());
        Pose2::new(p.x * k, p.y * k, p.phi)
    }

    /// Moves the belief by the command sent over the last `dt` seconds, then corrects it
    /// with this frame. `Err` when the frame could not be used (the prediction stands).
    pub fn update(
        &mut self,
        frame: &Observation<'_>,
        sent: Velocity,
        dt: f64,
    ) -> Result<(), LocalizeError> {
        self.since_resected.0 += dt;
        self.since_resected.1 = self.since_resected.1.saturating_add(1);
        if self.between_resections(frame, dt) {
            self.predict(sent, dt);
            self.since_refined += dt;
            self.learn_scale();
            return Ok(());
        }
        let frames = std::mem::take(&mut self.since_resected).1;
        let limit = self.records.exclusion_limit();
        let mut split = std::mem::take(&mut self.split);
        self.split_frame(frame, limit, &mut split);
        let kept = Observation {
            triplets: &split.read,
            features: &split.features,
            sensitivities: &split.sensitivities,
            ..*frame
        };
        let mut predicted = self.predict(sent, dt);
        let measured = if kept.triplets.is_empty() {
            self.closest_geometry(&kept, &predicted).map(|g| g.current)
        } else {
            self.since_refined += dt;
            if self.since_refined >= REFINE_PERIOD_S {
                self.since_refined = 0.0;
                self.refine_map(frame, &mut split, &mut predicted);
            }
            self.resect(&split.read, &split.ids, predicted, frames)
        };
        let measured = measured.filter(|m| pose_gap(m, &predicted) < GATE);
        let Some(measured) = measured else {
            self.split = split;
            return Err(LocalizeError::NoPose);
        };
        self.review(&split.excluded, &measured, Records::smoothing(frames));
        self.split = split;
        let a = per_frames(self.params.gain, frames);
        self.pose = Pose2::new(
            predicted.x + a * (measured.x - predicted.x),
            predicted.y + a * (measured.y - predicted.y),
            wrap_angle(predicted.phi + a * wrap_angle(measured.phi - predicted.phi)),
        );
        self.learn_scale();
        Ok(())
    }

    /// Whether this frame is skipped (see [`LocalizerParams::resect_period_s`]): it has
    /// bearings, it follows a resected frame by less than the period, no refinement is due.
    fn between_resections(&self, frame: &Observation<'_>, dt: f64) -> bool {
        let (seconds, frames) = self.since_resected;
        // A hair under the period, so that periods summing to it to rounding reach it.
        let soon = seconds + 1e-9 < self.params.resect_period_s;
        let refining = self.since_refined + dt >= REFINE_PERIOD_S;
        !frame.triplets.is_empty() && frames == 1 && soon && !refining
    }

    /// Splits a frame's correspondences into those used (as measured, read with the
    /// centre's offset, and their sensitivities) and those left out for their records
    /// (read with the offset).
    fn split_frame(&mut self, frame: &Observation<'_>, limit: f64, split: &mut Split) {
        let centre = self.map.centre();
        let sensitive = frame.sensitivities.len() == frame.triplets.len();
        split.kept.clear();
        split.read.clear();
        split.sensitivities.clear();
        split.ids.clear();
        split.features.clear();
        split.excluded.clear();
        self.records
            .ids_of(frame.triplets, frame.features, &mut split.all);
        for (i, (t, &id)) in frame.triplets.iter().zip(&split.all).enumerate() {
            let s = sensitive.then(|| frame.sensitivities[i]);
            let read = s.map_or(*t, |s| s.shift(t, &centre));
            if self.records.trusted_under(id, limit) {
                split.kept.push(*t);
                split.read.push(read);
                split.sensitivities.extend(s);
                split.ids.push(id);
                split.features.extend(frame.feature(i));
            } else {
                split.excluded.push((id, read));
            }
        }
    }

    /// Refines the initial pose and offers the frame to the map (only correspondences with
    /// a record: a new one has yet to prove itself), which may re-adjust and move the
    /// belief (`predicted`) with it.
    fn refine_map(&mut self, frame: &Observation<'_>, split: &mut Split, predicted: &mut Pose2) {
        let sensitive = !split.sensitivities.is_empty();
        split.vetted.clear();
        split.vetted_read.clear();
        split.vetted_sensitivities.clear();
        split.vetted_features.clear();
        for (i, &id) in split.ids.iter().enumerate() {
            if self.records.has_record(id) {
                split.vetted.push(split.kept[i]);
                split.vetted_read.push(split.read[i]);
                split.vetted_features.extend(split.features.get(i));
                if sensitive {
                    split.vetted_sensitivities.push(split.sensitivities[i]);
                }
            }
        }
        if self.map.initial().is_none() {
            let vetted = Observation {
                triplets: &split.vetted_read,
                features: &split.vetted_features,
                sensitivities: &[],
                ..*frame
            };
            self.learn_initial(&vetted, predicted);
        }
        if self.map.offer(
            predicted,
            &split.vetted,
            &split.vetted_features,
            &split.vetted_sensitivities,
        ) {
            self.map.adjust(self.initial.mean(), self.params.cauchy_rad);
            if let Some(p) = self.map.jumped() {
                *predicted = p;
                self.pose = p;
            }
        }
    }

    /// The centre's offset the bearings are read with, pixels (zero unless it is fitted).
    pub fn centre_offset_px(&self) -> nalgebra::Vector2<f64> {
        self.map.centre()
    }

    /// Moves the belief and the dead reckoning by the command sent over `dt`; the new belief.
    fn predict(&mut self, sent: Velocity, dt: f64) -> Pose2 {
        self.odometry = Unicycle::step(&self.odometry, sent, dt);
        let k = self.scale.mean();
        self.pose = Unicycle::step(&self.pose, Velocity::new(sent.v / k, sent.omega), dt);
        self.pose
    }

    fn closest_geometry(&self, frame: &Observation<'_>, near: &Pose2) -> Option<TensorGeometry> {
        let initial = self.initial.mean();
        plausible(frame).into_iter().min_by(|a, b| {
            let cost =
                |g: &TensorGeometry| pose_gap(&g.initial, &initial) + pose_gap(&g.current, near);
            cost(a).total_cmp(&cost(b))
        })
    }

    /// Refines the initial pose against this frame's bearings and adds it to the mean, with
    /// the information the frame carries about it.
    fn learn_initial(&mut self, frame: &Observation<'_>, predicted: &Pose2) {
        let mean = self.initial.mean();
        let cauchy = self.params.cauchy_rad;
        let Some(r) = refine_three_view(&mean, predicted, frame.triplets, cauchy) else {
            return;
        };
        let separation = r
            .current
            .distance_to_origin()
            .min((r.current.position() - r.initial.position()).norm());
        let jump = pose_gap(&r.current, predicted) + pose_gap(&r.initial, &mean);
        if separation < self.params.min_separation || jump > GATE {
            return;
        }
        self.initial.add(&r.initial, &r.information);
    }

    /// Metres per unit from the distance driven (dead reckoning) over the believed one.
    fn learn_scale(&mut self) {
        let driven = self.odometry.position().coords.norm();
        let believed = (self.pose.position() - self.initial_pose().position()).norm();
        if driven > 0.5 && believed > self.params.min_separation {
            self.scale.add(driven / believed, driven * driven);
        }
    }

    /// A feature's point: on its target ray, where the initial ray meets it, never where the
    /// current views at the believed poses put it (docs/decisions/2026-12-14-robust-map.md).
    fn point(&mut self, id: usize, t: &BearingTriplet, initial: &Pose2) -> Option<Point2<f64>> {
        if let Some(slot) = self.records.slot(id, &self.map) {
            if self.map.contradicts(slot) {
                return None;
            }
            if let Some(p) = self.map.point_at(slot) {
                return Some(p);
            }
        }
        self.records.fallback(id, t, initial, || {
            let (depth, _) = ray_depth(t.target, (initial, t.initial))?;
            Some(Point2::from(
                ray_direction(&Pose2::ORIGIN, t.target) * depth,
            ))
        })
    }

    /// Whether the correspondence (of feature `feature`, for frames with ids) is used: not
    /// left out for its record of residuals.
    pub fn is_trusted(&self, feature: Option<usize>, t: &BearingTriplet) -> bool {
        let limit = self.records.current_limit();
        self.records
            .find(map::key(feature, t))
            .is_none_or(|id| self.records.trusted_under(id, limit))
    }

    /// Keeps the residual memory of the left-out correspondences current at the measured pose,
    /// so that one that was wrong only while the belief was (early, far off) comes back.
    fn review(&mut self, excluded: &[(usize, BearingTriplet)], pose: &Pose2, smoothing: f64) {
        let initial = self.initial_pose();
        for (id, t) in excluded {
            let Some(p) = self.point(*id, t, &initial) else {
                continue;
            };
            let res = bearing_residual(t.current, pose.to_local(&p));
            if res.is_finite() {
                self.records.review(*id, res, smoothing);
            }
        }
    }

    /// The current pose from the current bearings of the features' points (`ids` their
    /// records); each used correspondence's residual goes into its record, standing for
    /// `frames` frames.
    fn resect(
        &mut self,
        triplets: &[BearingTriplet],
        ids: &[usize],
        start: Pose2,
        frames: u32,
    ) -> Option<Pose2> {
        let initial = self.initial_pose();
        let Resected {
            mut used,
            mut points,
            mut bearings,
            mut resector,
        } = std::mem::take(&mut self.resected);
        used.clear();
        points.clear();
        bearings.clear();
        for (t, &id) in triplets.iter().zip(ids) {
            if let Some(p) = self.point(id, t, &initial) {
                used.push(id);
                points.push(p);
                bearings.push(t.current);
            }
        }
        let loss = Loss::Cauchy {
            scale: self.params.cauchy_rad,
        };
        let pose = (points.len() >= MIN_RESECTION_POINTS)
            .then(|| resector.resect(&points, &bearings, start, loss))
            .flatten();
        if pose.is_some() {
            let smoothing = Records::smoothing(frames);
            for (&id, res) in used.iter().zip(resector.residuals()) {
                if res.is_finite() {
                    self.records.record(id, *res, smoothing);
                }
            }
        }
        self.resected = Resected {
            used,
            points,
            bearings,
            resector,
        };
        pose
    }
}

fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Depth along the target ray `target` where the ray of another camera meets it, and the
/// |sine| of the angle between the rays; `None` if they meet behind either camera or are
/// closer to parallel than [`MIN_RAY_ANGLE`].
fn ray_depth(
    target: crate::bearing::Bearing,
    other: (&Pose2, crate::bearing::Bearing),
) -> Option<(f64, f64)> {
    let p = triangulate((&Pose2::ORIGIN, target), other)?;
    let sin = cross(
        ray_direction(&Pose2::ORIGIN, target),
        ray_direction(other.0, other.1),
    )
    .abs();
    (p.depths[0] > 0.0 && p.depths[1] > 0.0 && sin > MIN_RAY_ANGLE).then_some((p.depths[0], sin))
}
