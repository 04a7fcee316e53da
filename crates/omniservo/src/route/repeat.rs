//! The robot side of a repeat, from "a frame arrived with these bearings" to "this command
//! goes to the wheels": the one object the simulator, the node and a replay run.

use super::{Follower, LegMap, PathPoint, RouteError, RouteGeometry, TaughtPath};
use crate::bearing::{Bearing, Loss, Resector};
use crate::geometry::{wrap_angle, Pose2, Velocity};
use crate::param::ParamError;
use crate::robot::Unicycle;
use nalgebra::Point2;

/// Which way the route is driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Direction {
    /// From the first key image to the last, as taught.
    Forward,
    /// From the last key image back to the first, through the same key images.
    Reverse,
}

/// Tuning of a [`Repeat`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct RepeatParams {
    pub follower: super::FollowerParams,
    /// Fewest mapped features a frame must see for its pose to be resected.
    pub min_points: usize,
    /// Scale of the Cauchy loss on bearing residuals in the resection, radians.
    pub cauchy_rad: f64,
    /// A resected pose farther than this from the predicted one is not believed, m.
    pub max_jump_m: f64,
    /// Longest time without a resected pose before the robot stops, s: the fail-safe's hold,
    /// during which it drives on its odometry.
    pub lost_after_s: f64,
    /// Farthest believed distance from the taught path before the robot stops, m.
    pub max_cross_track_m: f64,
    /// Where the approach to the last key image ends, m short of it.
    pub end_tolerance_m: f64,
    /// The final turn to the key image's heading ends within this, radians.
    pub align_tolerance_rad: f64,
    /// Arrived at the end farther than this beside the path, the robot backs up and
    /// approaches again, m: a robot that joined close to the end has had too little path to
    /// settle onto it.
    pub end_offset_m: f64,
    /// How far before the end a new approach starts, m: the follower's errors decay as
    /// (1 + s/L)·e^(−s/L) over arc length s (L its settling distance), 0.04 at 2 m.
    pub reapproach_m: f64,
    /// New approaches at most; then the robot aligns where it is.
    pub max_reapproaches: usize,
}

impl Default for RepeatParams {
    fn default() -> Self {
        Self {
            follower: super::FollowerParams::default(),
            min_points: 6,
            cauchy_rad: 0.01,
            max_jump_m: 0.3,
            lost_after_s: 1.0,
            max_cross_track_m: 0.5,
            end_tolerance_m: 0.002,
            align_tolerance_rad: 0.0005,
            end_offset_m: 0.01,
            reapproach_m: 2.0,
            max_reapproaches: 3,
        }
    }
}

impl RepeatParams {
    /// Rejects values a repeat cannot run with; the error names the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.follower.validate()?;
        let positive = |x: f64| x > 0.0;
        ParamError::check(
            "min_points",
            self.min_points as f64,
            |n| n >= 3.0,
            "must be ≥ 3",
        )?;
        let checks = [
            ("cauchy_rad", self.cauchy_rad),
            ("max_jump_m", self.max_jump_m),
            ("lost_after_s", self.lost_after_s),
            ("max_cross_track_m", self.max_cross_track_m),
            ("end_tolerance_m", self.end_tolerance_m),
            ("align_tolerance_rad", self.align_tolerance_rad),
            ("end_offset_m", self.end_offset_m),
            ("reapproach_m", self.reapproach_m),
        ];
        for (name, value) in checks {
            ParamError::check(name, value, positive, "must be finite and > 0")?;
        }
        Ok(())
    }
}

/// Where a repeat is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum RepeatPhase {
    /// Along the taught path, leg after leg.
    Following,
    /// Arrived beside the end: backing up along the path for a new approach.
    Reapproaching,
    /// Stopped on the last key image's position, turning to its heading.
    Aligning,
    Done,
    Stopped,
}

impl RepeatPhase {
    pub fn name(self) -> &'static str {
        match self {
            Self::Following => "following",
            Self::Reapproaching => "reapproaching",
            Self::Aligning => "aligning",
            Self::Done => "done",
            Self::Stopped => "stopped",
        }
    }
}

/// Why a repeat stopped short of its end.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum RepeatStop {
    #[error("lost the route: no pose for {seconds:.1} s (the last frame matched {points} mapped features; at least {min} needed)")]
    Lost {
        seconds: f64,
        points: usize,
        min: usize,
    },
    #[error("off the route: believed {metres:.2} m from the taught path (at most {max:.2})")]
    OffRoute { metres: f64, max: f64 },
}

impl RepeatStop {
    /// A short name for records.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Lost { .. } => "lost",
            Self::OffRoute { .. } => "off_route",
        }
    }
}

/// A robot that joined the route may stray this much farther from it than where it joined
/// before it reaches it, m.
const JOIN_MARGIN_M: f64 = 0.3;
/// Closer than this to the path, a joining robot is on it, m.
const ON_ROUTE_M: f64 = 0.05;

/// One leg in the order of travel: the key image it starts from (whose features the
/// front end tracks), the one it ends at, its map, and where on the path it ends.
#[derive(Debug, Clone, PartialEq)]
struct Leg {
    entry_key: usize,
    map: LegMap,
    s_exit: f64,
}

/// What one period gives: the command, and what the robot believes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepeatStep {
    pub command: Velocity,
    pub phase: RepeatPhase,
    /// The leg (in the order of travel) and the key image the front end tracks from.
    pub leg: usize,
    pub entry_key: usize,
    pub belief: Pose2,
    /// The belief relative to the taught path.
    pub at: PathPoint,
    /// Mapped features this frame's resection used; `None` when it gave no pose.
    pub resected: Option<usize>,
    pub stop: Option<RepeatStop>,
}

/// A repeat; see the module documentation.
#[derive(Debug, Clone)]
pub struct Repeat {
    params: RepeatParams,
    direction: Direction,
    follower: Follower,
    path: TaughtPath,
    legs: Vec<Leg>,
    /// The last key image: its position in the order of travel, and its own heading.
    end: Pose2,
    leg: usize,
    belief: Pose2,
    s: f64,
    phase: RepeatPhase,
    sent: Velocity,
    last_t: Option<f64>,
    /// Turning in place toward the path ([`super::FollowerParams::turn_in_place_rad`]).
    turning: bool,
    /// New approaches to the end so far ([`RepeatParams::end_offset_m`]).
    reapproaches: usize,
    /// The heading error of the last aligning period: a turn that crossed the key image's
    /// heading ends there.
    align_error: Option<f64>,
    /// Joined from off the route and not yet on it: the off-route limit is the join's
    /// distance (and a margin) until the robot is within [`ON_ROUTE_M`].
    joining: Option<f64>,
    blind_s: f64,
    stop: Option<RepeatStop>,
    resector: Resector,
    points: Vec<Point2<f64>>,
    bearings: Vec<Bearing>,
}

impl Repeat {
    /// A repeat of `route` in `direction`, the robot believed at `start` (the route's frame).
    pub fn new(
        route: &RouteGeometry,
        direction: Direction,
        start: Pose2,
        params: RepeatParams,
    ) -> Result<Self, RouteError> {
        params.validate()?;
        let n = route.keys.len();
        let s_key = route.key_distances();
        let length = route.path.length();
        let (path, legs, end) = match direction {
            Direction::Forward => {
                let legs = (0..n - 1)
                    .map(|k| Leg {
                        entry_key: k,
                        map: route.maps[k].clone(),
                        s_exit: s_key[k + 1],
                    })
                    .collect();
                (route.path.clone(), legs, route.keys[n - 1])
            }
            Direction::Reverse => {
                let legs = (0..n - 1)
                    .rev()
                    .map(|k| Leg {
                        entry_key: k + 1,
                        map: route.maps[k].clone(),
                        s_exit: length - s_key[k],
                    })
                    .collect();
                (route.path.reversed(), legs, route.keys[0])
            }
        };
        if !start.is_finite() {
            return Err(RouteError::Path("the start belief is not finite".into()));
        }
        let s = path.locate(&start, 0.0, 2.0).s;
        Ok(Self {
            follower: Follower {
                params: params.follower,
            },
            params,
            direction,
            path,
            legs,
            end,
            leg: 0,
            belief: start,
            s,
            phase: RepeatPhase::Following,
            sent: Velocity::ZERO,
            last_t: None,
            turning: false,
            reapproaches: 0,
            align_error: None,
            joining: None,
            blind_s: 0.0,
            stop: None,
            resector: Resector::default(),
            points: Vec::new(),
            bearings: Vec::new(),
        })
    }

    /// The key image the front end should track from now.
    pub fn entry_key(&self) -> usize {
        self.legs[self.leg].entry_key
    }

    pub fn phase(&self) -> RepeatPhase {
        self.phase
    }

    pub fn is_finished(&self) -> bool {
        matches!(self.phase, RepeatPhase::Done | RepeatPhase::Stopped)
    }

    /// Joins the route from off it: the robot believed at `belief` (found from the key
    /// images), on leg `leg` in the order of travel, the route's leg `route_leg`.
    pub fn join(&mut self, belief: Pose2, route_leg: usize) {
        let n = self.legs.len();
        self.leg = match self.direction {
            Direction::Forward => route_leg.min(n - 1),
            Direction::Reverse => (n - 1).saturating_sub(route_leg),
        };
        let exit = self.legs[self.leg].s_exit;
        self.belief = belief;
        self.s = self.path.locate(&belief, exit, exit + 2.0).s;
        let off = self.path.locate(&belief, self.s, 1.0).cross_track.abs();
        self.joining = Some(off + JOIN_MARGIN_M);
        self.blind_s = 0.0;
        self.turning = false;
    }

    /// Joined from off the route and not yet on it.
    pub fn is_joining(&self) -> bool {
        self.joining.is_some()
    }

    /// The route's leg (route order) whose key images' stretch of the path holds `pose`,
    /// searched over the whole path.
    pub fn leg_of(&self, pose: &Pose2) -> usize {
        let length = self.path.length();
        let s = self.path.locate(pose, length / 2.0, length).s;
        let j = (self.legs.iter().position(|l| s < l.s_exit)).unwrap_or(self.legs.len() - 1);
        match self.direction {
            Direction::Forward => j,
            Direction::Reverse => self.legs.len() - 1 - j,
        }
    }

    /// Where the robot believes it is, the route's frame.
    pub fn belief(&self) -> Pose2 {
        self.belief
    }

    /// The path in the order of travel.
    pub fn path(&self) -> &TaughtPath {
        &self.path
    }

    /// A frame at `t` with the bearings of the current leg's features it sees (by feature
    /// id, as in the entry key image's list).
    pub fn frame(&mut self, t: f64, seen: &[(usize, Bearing)]) -> RepeatStep {
        self.predict(t);
        let resected = self.resect(seen);
        self.period(t, resected, seen.len())
    }

    /// A period at `t` without a frame: the belief moves by the commands alone.
    pub fn missed(&mut self, t: f64) -> RepeatStep {
        self.predict(t);
        self.period(t, None, 0)
    }

    fn predict(&mut self, t: f64) {
        let dt = self.last_t.map_or(0.0, |last| (t - last).max(0.0));
        self.last_t = Some(t);
        self.belief = Unicycle::step(&self.belief, self.sent, dt);
        self.blind_s += dt;
    }

    /// The pose resected from the seen features with a point, if enough are and it lies
    /// near the prediction; returns how many it used.
    fn resect(&mut self, seen: &[(usize, Bearing)]) -> Option<usize> {
        let map = &self.legs[self.leg].map;
        self.points.clear();
        self.bearings.clear();
        for (id, b) in seen {
            if let Some(Some(p)) = map.points.get(*id) {
                self.points.push(*p);
                self.bearings.push(*b);
            }
        }
        if self.points.len() < self.params.min_points {
            return None;
        }
        let loss = Loss::Cauchy {
            scale: self.params.cauchy_rad,
        };
        let pose = self
            .resector
            .resect(&self.points, &self.bearings, self.belief, loss)?;
        let kept = (self.resector.residuals().iter())
            .filter(|r| r.abs() < 3.0 * self.params.cauchy_rad)
            .count();
        let near = (pose.position() - self.belief.position()).norm() < self.params.max_jump_m;
        if kept < self.params.min_points || !near {
            return None;
        }
        self.belief = pose;
        self.blind_s = 0.0;
        Some(kept)
    }

    fn period(&mut self, _t: f64, resected: Option<usize>, points: usize) -> RepeatStep {
        let at = self.path.locate(&self.belief, self.s, 1.5);
        self.s = at.s;
        if !self.is_finished() {
            self.check(&at, points);
        }
        while self.leg + 1 < self.legs.len() && at.s >= self.legs[self.leg].s_exit {
            self.leg += 1;
        }
        let command = match self.phase {
            RepeatPhase::Following => self.follow(&at),
            RepeatPhase::Reapproaching => self.back_up(&at),
            RepeatPhase::Aligning => self.align(),
            RepeatPhase::Done | RepeatPhase::Stopped => Velocity::ZERO,
        };
        self.sent = command;
        RepeatStep {
            command,
            phase: self.phase,
            leg: self.leg,
            entry_key: self.entry_key(),
            belief: self.belief,
            at,
            resected,
            stop: self.stop,
        }
    }

    /// The fail-safe: stops a robot that has had no pose for too long, or believes itself
    /// too far off the path.
    fn check(&mut self, at: &PathPoint, points: usize) {
        if at.cross_track.abs() < ON_ROUTE_M {
            self.joining = None;
        }
        let p = &self.params;
        let stop = if self.blind_s > p.lost_after_s {
            Some(RepeatStop::Lost {
                seconds: self.blind_s,
                points,
                min: p.min_points,
            })
        } else if at.cross_track.abs() > self.joining.unwrap_or(0.0).max(p.max_cross_track_m) {
            Some(RepeatStop::OffRoute {
                metres: at.cross_track.abs(),
                max: self.joining.unwrap_or(0.0).max(p.max_cross_track_m),
            })
        } else {
            None
        };
        if stop.is_some() {
            self.stop = stop;
            self.phase = RepeatPhase::Stopped;
        }
    }

    /// Along the path; on the last leg, up to the last key image's position.
    fn follow(&mut self, at: &PathPoint) -> Velocity {
        let off = at.heading_error.abs();
        self.turning = off > self.params.follower.turn_in_place_rad
            || (self.turning && off > super::follower::TURNED_RAD);
        if self.turning {
            return self.follower.turn(at);
        }
        let last = self.leg + 1 == self.legs.len();
        if !last {
            return self.follower.command(at, f64::INFINITY);
        }
        let to_end = self.to_end();
        if to_end <= self.params.end_tolerance_m {
            let p = &self.params;
            if at.cross_track.abs() > p.end_offset_m && self.reapproaches < p.max_reapproaches {
                self.reapproaches += 1;
                self.phase = RepeatPhase::Reapproaching;
                return self.back_up(at);
            }
            self.phase = RepeatPhase::Aligning;
            return self.align();
        }
        self.follower.command(at, to_end)
    }

    /// Distance left to the end as the path arrives at it (its last pose in the order of
    /// travel), along that pose's heading, m.
    fn to_end(&self) -> f64 {
        let arrival = *self.path.poses().last().unwrap_or(&self.end);
        -arrival.to_local(&self.belief.position()).y
    }

    /// Backwards at half the cruise speed, heading kept along the path, until the end is
    /// [`RepeatParams::reapproach_m`] ahead; then a new approach.
    fn back_up(&mut self, at: &PathPoint) -> Velocity {
        if self.to_end() >= self.params.reapproach_m {
            self.phase = RepeatPhase::Following;
            return self.follow(at);
        }
        let f = &self.params.follower;
        let w_max = f.turn_omega.min(f.omega_max);
        Velocity::new(
            -0.5 * f.speed,
            (-2.0 * at.heading_error).clamp(-w_max, w_max),
        )
    }

    /// Turns in place to the last key image's heading, at least 0.01 rad/s (a base turns no
    /// slower): within the tolerance, or across the heading since the last period (then at
    /// most one such step off), it is done. Without the second rule the least turn, 1 mrad a
    /// period at 10 Hz, stepped over a tolerance of ±0.5 mrad back and forth for a minute.
    fn align(&mut self) -> Velocity {
        let err = wrap_angle(self.end.phi - self.belief.phi);
        let crossed = self.align_error.is_some_and(|last| last * err < 0.0);
        self.align_error = Some(err);
        if err.abs() < self.params.align_tolerance_rad || crossed {
            self.phase = RepeatPhase::Done;
            return Velocity::ZERO;
        }
        let f = &self.params.follower;
        let w_max = f.turn_omega.min(f.omega_max);
        let omega = (1.5 * err).clamp(-w_max, w_max);
        Velocity::new(0.0, omega.signum() * omega.abs().max(0.01))
    }
}
