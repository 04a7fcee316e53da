//! Our law ("robust"): localize from the images (see [`Localizer`]), turn toward the target
//! position, drive to it steering at it, then turn in place to the target heading. It starts
//! from any heading, needs no φ1, and its end point is the image-matching pose.

use super::reapproach::Reapproach;
use super::{
    false_arrival, view_spread, ControlError, ControlOutput, Controller, Diagnostics, Localizer,
    LocalizerParams, Mode, Observation, ParamError,
};
use crate::geometry::{wrap_angle, Pose2, Velocity};
use crate::localize::motion_check::{MotionCheck, OffMotion};

/// Every parameter of the robust law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct RobustLawParams {
    /// Cruise speed, m/s.
    pub v_max: f64,
    /// Largest turn rate, rad/s.
    pub omega_max: f64,
    /// Turn-rate gain on the bearing of the target position, 1/s.
    pub k_alpha: f64,
    /// Turn-rate gain on the heading error in the final rotation, 1/s.
    pub k_phi: f64,
    /// Below this distance the speed falls in proportion, metres. Keep `v_max /
    /// slow_radius_m` under `k_alpha`: inside it the target's bearing changes at
    /// (v/ρ − k_alpha)·α, so a faster approach would pass the target by. (0.4 m ends the
    /// runs 24 % sooner, as accurate under noise, but a miscalibrated centre then costs
    /// more: 105-start grid, 10 px, median 10.6 cm instead of 8.1.)
    pub slow_radius_m: f64,
    /// Turn in place when the target position lies further off the heading than this, °.
    pub align_deg: f64,
    /// ... and drive again once it lies within this, °.
    pub drive_deg: f64,
    /// The position counts as reached within this distance, metres.
    pub position_tolerance_m: f64,
    /// The heading counts as reached within this, °.
    pub heading_tolerance_deg: f64,
    /// After the final rotation, approach again if the believed distance exceeds this, metres.
    pub reapproach_m: f64,
    /// Give up after this long, seconds.
    pub max_seconds: f64,
    /// The distance driven straight before control (the simulator sets it from its
    /// pre-motion; on a robot, whatever it drove): the metric scale.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub premotion_m: f64,
    /// An arrival where the view spreads farther than this from the target image (degrees,
    /// [`super::view_spread`]) is doubted: the law starts afresh from there (the servo sets
    /// it from its fail-safe's `arrival_view_deg`).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub arrival_view_deg: f64,
    pub localizer: LocalizerParams,
}

impl Default for RobustLawParams {
    fn default() -> Self {
        Self {
            v_max: 0.3,
            omega_max: 0.6,
            k_alpha: 1.0,
            k_phi: 2.0,
            slow_radius_m: 1.0,
            align_deg: 45.0,
            drive_deg: 5.0,
            position_tolerance_m: 0.003,
            heading_tolerance_deg: 0.05,
            reapproach_m: 0.008,
            max_seconds: 600.0,
            premotion_m: 0.1,
            arrival_view_deg: super::failsafe::ARRIVAL_VIEW_DEG,
            localizer: LocalizerParams::default(),
        }
    }
}

impl RobustLawParams {
    /// The longest [`Self::max_seconds`] accepted: a day.
    pub const MAX_SECONDS: f64 = 86_400.0;

    /// Rejects values the law cannot run with (a speed, gain or tolerance that is not
    /// positive, hysteresis the wrong way round, …); the error names the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        ParamError::check("v_max", self.v_max, pos, "must be > 0 m/s")?;
        ParamError::check("omega_max", self.omega_max, pos, "must be > 0 rad/s")?;
        ParamError::check("k_alpha", self.k_alpha, pos, "must be > 0 1/s")?;
        ParamError::check("k_phi", self.k_phi, pos, "must be > 0 1/s")?;
        ParamError::check("slow_radius_m", self.slow_radius_m, pos, "must be > 0 m")?;
        let align = |x: f64| x > 0.0 && x <= 180.0;
        ParamError::check("align_deg", self.align_deg, align, "must be in (0, 180]°")?;
        let drive = |x: f64| x > 0.0 && x <= self.align_deg;
        ParamError::check(
            "drive_deg",
            self.drive_deg,
            drive,
            "must be in (0, align_deg]°",
        )?;
        let tolerance = self.position_tolerance_m;
        ParamError::check("position_tolerance_m", tolerance, pos, "must be > 0 m")?;
        let heading = self.heading_tolerance_deg;
        ParamError::check("heading_tolerance_deg", heading, pos, "must be > 0°")?;
        let nonneg = |x: f64| x >= 0.0;
        ParamError::check("reapproach_m", self.reapproach_m, nonneg, "must be >= 0 m")?;
        let seconds = |x: f64| x > 0.0 && x <= Self::MAX_SECONDS;
        let reason = "must be in (0, 86400] s";
        ParamError::check("max_seconds", self.max_seconds, seconds, reason)?;
        self.localizer.validate()
    }
}

/// Final approaches allowed before the law settles for where it is.
const MAX_APPROACHES: usize = 3;

/// When the first frame fits no geometry (too short a baseline, or the pre-motion ran along
/// the line to the target, where the three centres are collinear and the decomposition
/// has a double root), the law drives on along an arc — v m/s, ω rad/s — for at most
/// this far (m) from the start and this far along the arc (a circle of v/ω = 0.67 m never
/// gets 1.5 m farther: bounded by the displacement alone, a robot that sees nothing circled
/// until the time ran out), retrying every frame.
const EXTRA_PREMOTION: (f64, f64, f64) = (0.1, 0.15, 1.5);

/// The law starts only once the robot has driven straight this far (m), at this speed
/// (m/s) past a shorter pre-motion: under 1 px of noise the first tensor from a 10 cm
/// baseline can put the belief metres off (docs/method.md asks ≥ 1 m for the same reason).
const MIN_BASELINE: (f64, f64) = (0.2, 1.0);

/// Within this many position tolerances of the target, the approach gets this long (s) to
/// finish before the law settles where it is and turns to the heading: noise or a biased
/// belief can hold the believed distance just above the tolerance, and creeping on forever
/// would only drift.
const SETTLE: (f64, f64) = (10.0, 15.0);

/// The most an alignment may turn in place (radians): a full turn that never brought the
/// target ahead means the belief turns with the robot (a miscalibrated camera's bearings
/// do), and spinning on would never end; the law turns to the heading instead.
const MAX_ALIGN_TURN: f64 = std::f64::consts::TAU;

/// Frames the heading must stay reached before the final rotation decides between done and
/// another approach: the belief follows the resections at the localizer's gain per frame,
/// and only once turned to the target heading do they stop misleading (a centre or mirror
/// error turns with the camera), so the belief is let catch up (1 − 0.95⁴⁰ = 87 %).
const ROTATE_DWELL_FRAMES: u32 = 40;

/// A second or later re-approach to a target believed nearer than this (metres, at the
/// target heading) is driven by dead reckoning ([`Reapproach`]): the first, by the belief,
/// did not bring the robot there. (Planning the first too costs the 1 px noise study eight
/// runs in 1000 that end just beyond 5 cm instead of just within.)
const PLANNED_REAPPROACH_M: f64 = 0.1;

/// Fresh starts from a later frame (see [`RobustLaw::relocalize`]) before the law gives up.
const MAX_RELOCALIZATIONS: usize = 1;

/// Seconds of frames in a row that fit no pose which the law rides out on dead reckoning
/// while it believes the target nearer than [`PLANNED_REAPPROACH_M`] (over centimetres the
/// commands drift far less than a pose from a handful of bearings): a fisheye turning in
/// place to re-approach can lose most of its tracks for a while. Enough for a half turn at
/// the default turn rate and the short drive after.
const MAX_BLIND_NEAR_S: f64 = 10.0;

/// The robust law's state (see the module doc).
#[derive(Debug, Clone)]
pub struct RobustLaw {
    params: RobustLawParams,
    localizer: Option<Localizer>,
    mode: Mode,
    last: Option<(f64, Velocity)>,
    approaches: usize,
    /// Radians turned in the current alignment (see [`MAX_ALIGN_TURN`]).
    turned: f64,
    /// Since when the approach has been within [`SETTLE`] of the target.
    near_since: Option<f64>,
    /// Frames since the heading was reached in the final rotation (see
    /// [`ROTATE_DWELL_FRAMES`]).
    heading_frames: u32,
    /// The re-approach under way, when it is driven by dead reckoning.
    plan: Option<Reapproach>,
    /// Where the robot went (initial camera's frame, metres) while the localizer could not
    /// start: the straight pre-motion, then the arc.
    odometry: Pose2,
    /// Metres driven along the arc of [`EXTRA_PREMOTION`] so far.
    arc_m: f64,
    /// The last control period seen before the localizer started, seconds.
    period_s: f64,
    /// The command the robot was last sent (through its limits), if the caller says.
    applied: Option<Velocity>,
    motion: MotionCheck,
    relocalizations: usize,
    /// Seconds since the last frame that fit a pose (see [`MAX_BLIND_NEAR_S`]).
    blind_s: f64,
    /// The localizer of an arrival in doubt ([`RobustLaw::doubted_arrival`]), while the
    /// law tries to start afresh: if the frame fits no geometry, the arrival stands.
    doubted: Option<Box<Localizer>>,
}

impl RobustLaw {
    /// The straight drive before `begin`, as the commands sent drove it, metres.
    pub fn set_premotion_m(&mut self, m: f64) {
        self.params.premotion_m = m;
    }

    pub fn new(params: RobustLawParams) -> Self {
        Self {
            params,
            localizer: None,
            mode: Mode::Align,
            last: None,
            approaches: 0,
            turned: 0.0,
            near_since: None,
            heading_frames: 0,
            plan: None,
            odometry: Pose2::ORIGIN,
            arc_m: 0.0,
            period_s: 0.0,
            applied: None,
            motion: MotionCheck::default(),
            relocalizations: 0,
            blind_s: 0.0,
            doubted: None,
        }
    }

    pub fn params(&self) -> &RobustLawParams {
        &self.params
    }

    /// The next mode from the believed pose (metres).
    fn next_mode(&mut self, pose: &Pose2, alpha: f64) -> Mode {
        let p = &self.params;
        if let Some(plan) = &mut self.plan {
            return plan.mode(p.position_tolerance_m).unwrap_or_else(|| {
                self.plan = None;
                Mode::Rotate
            });
        }
        let rho = pose.distance_to_origin();
        let heading_ok = wrap_angle(pose.phi).abs() < p.heading_tolerance_deg.to_radians();
        let behind = wrap_angle(alpha - std::f64::consts::PI).abs();
        match self.mode {
            Mode::Align | Mode::Drive if rho < p.position_tolerance_m => Mode::Rotate,
            Mode::Align if self.turned > MAX_ALIGN_TURN => Mode::Rotate,
            Mode::Straight if pose.target_in_frame().y.abs() < p.position_tolerance_m => {
                Mode::Rotate
            }
            Mode::Align if alpha.abs() < p.drive_deg.to_radians() => Mode::Drive,
            Mode::Drive if alpha.abs() > p.align_deg.to_radians() => Mode::Align,
            Mode::Rotate if heading_ok && self.heading_frames < ROTATE_DWELL_FRAMES => {
                self.heading_frames += 1;
                Mode::Rotate
            }
            Mode::Rotate if heading_ok => {
                self.heading_frames = 0;
                self.approaches += 1;
                if rho <= p.reapproach_m || self.approaches >= MAX_APPROACHES {
                    Mode::Done
                } else if behind < p.align_deg.to_radians()
                    || (alpha.abs() < p.align_deg.to_radians()
                        && pose.target_in_frame().x.abs() < p.reapproach_m)
                {
                    // Overshot or short, the target about on the heading's line: straight
                    // along it rather than turn. Away from the target heading is where a
                    // miscalibrated camera misleads most (the bearings' errors turn with the
                    // robot, and only at the target heading do they cancel).
                    Mode::Straight
                } else if rho < PLANNED_REAPPROACH_M && self.approaches > 1 {
                    self.plan = Some(Reapproach::new(pose.target_in_frame()));
                    Mode::Align
                } else {
                    Mode::Align
                }
            }
            m => m,
        }
    }

    /// Ends an approach that lingers near the target (see [`SETTLE`]).
    fn settle(&mut self, t: f64, pose: &Pose2) {
        let approaching = matches!(self.mode, Mode::Align | Mode::Drive | Mode::Straight);
        let near = pose.distance_to_origin() < SETTLE.0 * self.params.position_tolerance_m;
        if !(approaching && near) {
            self.near_since = None;
            return;
        }
        let since = *self.near_since.get_or_insert(t);
        if t - since > SETTLE.1 {
            self.mode = Mode::Rotate;
            self.near_since = None;
            self.plan = None;
        }
    }

    fn command(&self, pose: &Pose2, alpha: f64) -> Velocity {
        let p = &self.params;
        if let Some(plan) = &self.plan {
            return plan.command(p);
        }
        let rho = pose.distance_to_origin();
        let turn = |w: f64| w.clamp(-p.omega_max, p.omega_max);
        match self.mode {
            Mode::Align => Velocity::new(0.0, turn(-p.k_alpha * alpha)),
            Mode::Drive => {
                let v = p.v_max * (rho / p.slow_radius_m).min(1.0) * alpha.cos().max(0.0);
                Velocity::new(v, turn(-p.k_alpha * alpha))
            }
            Mode::Straight => {
                // The heading kept: only the distance along it is corrected.
                let ahead = pose.target_in_frame().y;
                Velocity::new(p.v_max * (ahead / p.slow_radius_m).clamp(-1.0, 1.0), 0.0)
            }
            Mode::Rotate => Velocity::new(0.0, turn(-p.k_phi * wrap_angle(pose.phi))),
            _ => Velocity::ZERO,
        }
    }
}

/// Why the motion check relocalizes.
fn stalled_reason(stalled: OffMotion) -> String {
    format!(
        "the images stopped following the motion (the belief moved {:.2} m while the robot \
         drove {:.2} m)",
        stalled.believed_m, stalled.driven_m
    )
}

/// The bearing of the target position from `pose`: 0 dead ahead, positive to the right.
fn target_bearing(pose: &Pose2) -> f64 {
    let t = pose.target_in_frame();
    t.x.atan2(t.y)
}

impl Controller for RobustLaw {
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        self.mode = Mode::Align;
        self.last = None;
        self.approaches = 0;
        self.turned = 0.0;
        self.near_since = None;
        self.heading_frames = 0;
        self.plan = None;
        self.period_s = 0.0;
        self.applied = None;
        self.motion = MotionCheck::default();
        self.relocalizations = 0;
        self.blind_s = 0.0;
        self.doubted = None;
        self.odometry = Pose2::new(0.0, self.params.premotion_m, 0.0);
        self.arc_m = 0.0;
        self.localizer = if self.params.premotion_m >= MIN_BASELINE.1 {
            Localizer::begin(self.params.localizer, initial, self.odometry).ok()
        } else {
            None
        };
        Ok(())
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        let (t0, sent) = self.last.unwrap_or((t, Velocity::ZERO));
        if self.localizer.is_none() {
            return self.start_late(t, t - t0, sent, frame);
        }
        let localizer = self.localizer.as_mut().ok_or(ControlError::NotStarted)?;
        let seen = localizer.update(frame, sent, t - t0);
        let pose = localizer.pose_m();
        self.motion.applied(self.applied.unwrap_or(sent), t - t0);
        if let Some(plan) = &mut self.plan {
            plan.applied(self.applied.unwrap_or(sent), t - t0);
        }
        // The motion is counted up to now whatever the frame: on a miss the fail-safe holds
        // `sent`, and the next period starts here.
        self.last = Some((t, sent));
        match seen {
            Ok(()) => self.blind_s = 0.0,
            Err(why) => {
                // The belief moved by the commands; near the target, it stands for a while.
                self.blind_s += t - t0;
                let near = pose.distance_to_origin() < PLANNED_REAPPROACH_M;
                if !(near && self.blind_s <= MAX_BLIND_NEAR_S) {
                    return Err(ControlError::Localize(why));
                }
            }
        }
        if let Err(stalled) = self.motion.observe(t, &pose) {
            return self.relocalize(t, frame, stalled_reason(stalled));
        }
        let alpha = target_bearing(&pose);
        if t > self.params.max_seconds {
            self.mode = Mode::Done;
        }
        self.settle(t, &pose);
        self.turned = match self.mode {
            Mode::Align => self.turned + sent.omega.abs() * (t - t0),
            _ => 0.0,
        };
        let was = self.mode;
        self.mode = self.next_mode(&pose, alpha);
        if self.mode == Mode::Done && was != Mode::Done {
            if self.blind_s > 0.0 {
                // An arrival is judged on a frame that fits (the fail-safe checks its view).
                self.mode = was;
            } else if let Some(why) = self.doubted_arrival(frame) {
                self.doubted = self.localizer.clone().map(Box::new);
                return self.relocalize(t, frame, why);
            }
        }
        let command = self.command(&pose, alpha);
        self.last = Some((t, command));
        Ok(ControlOutput {
            command,
            mode: self.mode,
            diagnostics: Diagnostics::Robust {
                belief: Some(pose),
                outputs: frame.tensor.map(|t| t.outputs()).ok(),
                centre_offset_px: self.centre_offset_px(),
            },
        })
    }

    fn horizon_s(&self) -> f64 {
        self.params.max_seconds
    }

    /// Only to start the localizer, so not while the straight start is still short of
    /// its 1 m baseline (two periods' margin): from then on the bearings suffice.
    fn wants_tensor(&self) -> bool {
        let ahead = 2.0 * MIN_BASELINE.0 * self.period_s;
        self.localizer.is_none() && self.odometry.distance_to_origin() + ahead >= MIN_BASELINE.1
    }

    fn applied(&mut self, command: Velocity) {
        self.applied = Some(command);
    }
}

impl RobustLaw {
    /// The projection centre's offset (u, v, pixels) the localizer reads bearings with,
    /// when it fits one (zero until it believes an offset).
    pub fn centre_offset_px(&self) -> Option<[f64; 2]> {
        let localizer = self.localizer.as_ref()?;
        let c = localizer.centre_offset_px();
        self.params.localizer.estimate_centre.then_some([c.x, c.y])
    }

    /// Why an arrival is doubted, if it is: the spread of the bearing differences between the
    /// current view and the target image ([`view_spread`]) past the limit. Less robust to
    /// wrong matches than the median, it only tries a fresh start, once. Where the robot
    /// really is at the target, the current and target views coincide, no geometry fits, and
    /// the arrival stands (for the fail-safe's median check, robust to wrong matches below
    /// half, to judge); metres away, the whole way driven is a wide baseline and the law
    /// starts again from there.
    fn doubted_arrival(&self, frame: &Observation<'_>) -> Option<String> {
        if self.relocalizations >= MAX_RELOCALIZATIONS {
            return None;
        }
        let limit = self.params.arrival_view_deg;
        false_arrival(view_spread(frame.triplets), frame.triplets.len(), limit)
            .map(|a| a.to_string())
    }

    /// The belief stalled while the robot drove, or raced off ([`MotionCheck`]), or its
    /// arrival is doubted ([`RobustLaw::doubted_arrival`]): the first geometry was wrong.
    /// The robot stops, and the next frame (its tensor asked for) starts the localizer
    /// afresh from the whole way driven, a far wider baseline than the first; a second time,
    /// or a frame that fits no geometry, stops the run with the reason `why`.
    fn relocalize(
        &mut self,
        t: f64,
        frame: &Observation<'_>,
        why: String,
    ) -> Result<ControlOutput, ControlError> {
        if self.relocalizations >= MAX_RELOCALIZATIONS {
            return Err(ControlError::Localize(why));
        }
        let localizer = self.localizer.take().ok_or(ControlError::NotStarted)?;
        self.relocalizations += 1;
        self.odometry = localizer.odometry_m();
        self.arc_m = 0.0;
        self.motion.reset();
        self.plan = None;
        self.mode = Mode::Align;
        self.last = Some((t, Velocity::ZERO));
        Ok(ControlOutput {
            command: Velocity::ZERO,
            mode: self.mode,
            diagnostics: Diagnostics::Robust {
                belief: None,
                outputs: frame.tensor.map(|t| t.outputs()).ok(),
                centre_offset_px: self.centre_offset_px(),
            },
        })
    }

    /// A doubted arrival that no fresh start could replace: the law goes back to where it
    /// was, its final rotation's dwell over, so the next frame decides done or another
    /// approach as before the doubt (this frame's bearings are MSAC's inliers of the fresh
    /// start's tensor; the fail-safe judges an arrival on the next one's, all of them).
    fn arrival_stands(
        &mut self,
        t: f64,
        localizer: Localizer,
        frame: &Observation<'_>,
    ) -> ControlOutput {
        let pose = localizer.pose_m();
        self.localizer = Some(localizer);
        self.mode = Mode::Rotate;
        self.heading_frames = ROTATE_DWELL_FRAMES;
        self.approaches = self.approaches.saturating_sub(1);
        self.last = Some((t, Velocity::ZERO));
        ControlOutput {
            command: Velocity::ZERO,
            mode: Mode::Rotate,
            diagnostics: Diagnostics::Robust {
                belief: Some(pose),
                outputs: frame.tensor.map(|t| t.outputs()).ok(),
                centre_offset_px: self.centre_offset_px(),
            },
        }
    }

    /// Extends the pre-motion until a frame fits a geometry (see [`EXTRA_PREMOTION`]).
    fn start_late(
        &mut self,
        t: f64,
        dt: f64,
        sent: Velocity,
        frame: &Observation<'_>,
    ) -> Result<ControlOutput, ControlError> {
        self.odometry = crate::robot::Unicycle::step(&self.odometry, sent, dt);
        if dt > 0.0 {
            self.period_s = dt;
        }
        let driven = self.odometry.distance_to_origin();
        if driven >= MIN_BASELINE.1 {
            self.arc_m += sent.v.abs() * dt;
        }
        let extra = (driven - self.params.premotion_m.max(MIN_BASELINE.1)).max(self.arc_m);
        let started = if driven < MIN_BASELINE.1 {
            Err(String::new())
        } else {
            Localizer::begin(self.params.localizer, frame, self.odometry)
        };
        if let (Err(_), Some(l)) = (&started, self.doubted.take()) {
            return Ok(self.arrival_stands(t, *l, frame));
        }
        self.doubted = None;
        match started {
            Ok(l) => {
                self.localizer = Some(l);
                self.last = None;
                self.update(t, frame)
            }
            Err(e) if extra >= EXTRA_PREMOTION.2 => Err(ControlError::Localize(e)),
            Err(_) => {
                let command = if driven < MIN_BASELINE.1 {
                    Velocity::new(MIN_BASELINE.0, 0.0)
                } else {
                    Velocity::new(EXTRA_PREMOTION.0, EXTRA_PREMOTION.1)
                };
                self.last = Some((t, command));
                Ok(ControlOutput {
                    command,
                    mode: Mode::Drive,
                    diagnostics: Diagnostics::Robust {
                        belief: None,
                        outputs: frame.tensor.map(|t| t.outputs()).ok(),
                        centre_offset_px: None,
                    },
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame without a tensor or bearings.
    const BLIND: Observation<'static> = Observation {
        tensor: Err(&crate::control::NoTensor::NotAsked),
        raw: None,
        triplets: &[],
        features: &[],
        sensitivities: &[],
    };

    /// The law begun blind after a 10 cm pre-motion.
    fn blind_start() -> RobustLaw {
        let mut law = RobustLaw::new(RobustLawParams {
            premotion_m: 0.1,
            ..RobustLawParams::default()
        });
        law.begin(&BLIND).unwrap();
        law
    }

    /// Exact bearing triplets of 30 points 5–10 m around, seen from `initial`, `current` and
    /// the target (the origin).
    fn exact_triplets(initial: &Pose2, current: &Pose2) -> Vec<crate::BearingTriplet> {
        (0..30)
            .map(|k| {
                let (a, r) = (k as f64 * 2.4, 5.0 + (k % 6) as f64);
                let p = nalgebra::Point2::new(r * a.cos(), r * a.sin() - 2.0);
                crate::BearingTriplet::of_point(initial, current, &p)
            })
            .collect()
    }

    /// Where a 1 m straight pre-motion to `first` began.
    fn initial_of(first: &Pose2) -> Pose2 {
        Pose2::new(
            first.x + first.phi.sin(),
            first.y - first.phi.cos(),
            first.phi,
        )
    }

    /// The law started from the exact frame at `first`, after a 1 m straight pre-motion, and
    /// its first command (at t = 0).
    fn started_at(first: Pose2) -> (RobustLaw, Velocity) {
        let initial = initial_of(&first);
        let trip = exact_triplets(&initial, &first);
        let tensor = crate::Tensor1D::from_poses(&initial, &first);
        let frame = Observation {
            tensor: Ok(tensor.normalized().unwrap()),
            raw: Some(tensor),
            triplets: &trip,
            features: &[],
            sensitivities: &[],
        };
        let mut law = RobustLaw::new(RobustLawParams {
            premotion_m: 1.0,
            ..RobustLawParams::default()
        });
        law.begin(&frame).unwrap();
        let command = law.update(0.0, &frame).unwrap().command;
        (law, command)
    }

    /// Far from the target a frame that fits no pose is an error, and the belief moves by
    /// the command held over each period once: after three in a row it is the start's
    /// moved by the command for three periods, not for the periods' running sum.
    #[test]
    fn far_off_a_miss_is_an_error_and_the_belief_moves_once_per_period() {
        let first = Pose2::from_degrees(0.5, -3.0, 40.0);
        let (mut law, command) = started_at(first);
        let before = law.localizer.as_ref().unwrap().pose_m();
        assert!(
            command.omega.abs() > 0.1,
            "{command:?}: a turn to show the heading"
        );
        for k in 1..=3 {
            let e = law.update(0.1 * k as f64, &BLIND).unwrap_err();
            assert!(matches!(e, ControlError::Localize(_)), "{e}");
        }
        let after = law.localizer.as_ref().unwrap().pose_m();
        let turned = wrap_angle(after.phi - before.phi);
        assert!(
            (turned - 0.3 * command.omega).abs() < 1e-9,
            "turned {turned} rad, the command {} rad over 0.3 s",
            0.3 * command.omega
        );
    }

    /// Exact frames every `dt` from `first` (the robot moving by the law's commands, from
    /// `command`) until the law's final rotation; the time it began.
    fn see_until_rotation(law: &mut RobustLaw, first: Pose2, command: Velocity, dt: f64) -> f64 {
        let (mut pose, mut command, mut t) = (first, command, 0.0);
        loop {
            pose = crate::robot::Unicycle::step(&pose, command, dt);
            t += dt;
            let trip = exact_triplets(&initial_of(&first), &pose);
            let frame = Observation {
                triplets: &trip,
                ..BLIND
            };
            let out = law.update(t, &frame).unwrap();
            command = out.command;
            assert!(t < 60.0, "no final rotation");
            if out.mode == Mode::Rotate {
                return t;
            }
        }
    }

    /// Within centimetres of the target, frames that fit no pose are ridden out on dead
    /// reckoning for [`MAX_BLIND_NEAR_S`]: the law goes on commanding, never arrives
    /// blind, and then gives up with the localizer's reason. Blind from the first frame 3.6 cm
    /// off (the turn and the drive), and blind from the final rotation on (whose dwell, 4 s,
    /// would end in an arrival).
    #[test]
    fn near_the_target_misses_are_ridden_out_for_a_while() {
        let first = Pose2::from_degrees(0.03, -0.02, 0.0);
        for seeing_until_rotation in [false, true] {
            let (mut law, command) = started_at(first);
            let dt = 0.1;
            let blind_from = if seeing_until_rotation {
                see_until_rotation(&mut law, first, command, dt)
            } else {
                0.0
            };
            let failed = (1..400).find_map(|k| {
                let t = blind_from + k as f64 * dt;
                match law.update(t, &BLIND) {
                    Ok(out) => {
                        assert_ne!(out.mode, Mode::Done, "arrived blind at {t} s");
                        assert!(out.command.is_finite());
                        None
                    }
                    Err(e) => Some((t - blind_from, e)),
                }
            });
            let (blind, e) = failed.expect("never gave up");
            assert!(matches!(e, ControlError::Localize(_)), "{e}");
            assert!(
                blind > MAX_BLIND_NEAR_S && blind <= MAX_BLIND_NEAR_S + 2.0 * dt,
                "gave up after {blind} s blind"
            );
        }
    }

    /// Through the straight start the law asks for no tensor until the last two periods
    /// before the baseline is driven, and from then on until the localizer starts.
    #[test]
    fn the_tensor_is_wanted_only_once_the_baseline_is_near() {
        let mut law = blind_start();
        let dt = 0.05;
        let mut wanted_at = None;
        for k in 0..200 {
            if law.wants_tensor() && wanted_at.is_none() {
                wanted_at = Some(law.odometry.distance_to_origin());
            }
            if law.odometry.distance_to_origin() >= MIN_BASELINE.1 {
                assert!(law.wants_tensor(), "not wanted after the baseline");
                break;
            }
            law.update(k as f64 * dt, &BLIND).unwrap();
        }
        let at = wanted_at.expect("never wanted");
        let step = MIN_BASELINE.0 * dt;
        assert!(
            at < MIN_BASELINE.1 && at >= MIN_BASELINE.1 - 2.0 * step - 1e-9,
            "{at}"
        );
    }

    /// A robot that sees nothing drives its straight start and then the arc, and stops
    /// with a reason once the arc is as long as allowed: the arc's circle never takes it
    /// 1.5 m farther from the start, so its displacement alone never stopped it.
    #[test]
    fn a_blind_robot_stops_after_the_longest_arc() {
        let mut law = blind_start();
        let dt = 0.05;
        let stopped =
            (0..4000).find_map(|k| law.update(k as f64 * dt, &BLIND).err().map(|e| (k, e)));
        let (k, e) = stopped.expect("a blind robot never stopped");
        assert!(matches!(e, ControlError::Localize(_)), "{e}");
        // 0.9 m straight at 0.2 m/s, then 1.5 m of arc at 0.1 m/s.
        let t = k as f64 * dt;
        let expected =
            (MIN_BASELINE.1 - 0.1) / MIN_BASELINE.0 + EXTRA_PREMOTION.2 / EXTRA_PREMOTION.0;
        assert!(
            (t - expected).abs() < 0.5,
            "stopped at {t} s, expected {expected} s"
        );
    }
}
