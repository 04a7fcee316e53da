//! The path-following law: the unicycle's cross-track error and heading error about the
//! taught path brought to zero as a critically damped second-order system in arc length,
//! with the path's curvature fed forward (docs/teach-repeat.md, "Following").

use super::path::PathPoint;
use crate::geometry::Velocity;
use crate::param::ParamError;

/// A turn in place ends this close to the path's heading, radians.
pub const TURNED_RAD: f64 = 0.03;

/// Tuning of the [`Follower`] and of how a repeat ends.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct FollowerParams {
    /// Cruise speed, m/s.
    pub speed: f64,
    /// Distance in which an error decays (the law's time constant in arc length), m.
    pub settle_m: f64,
    /// Turn-rate limit, rad/s.
    pub omega_max: f64,
    /// The turn rate of a turn in place, rad/s: slow enough for the tracker to follow the
    /// image's rotation from one frame to the next (0.4 rad/s is 2.3° a frame at 10 Hz).
    pub turn_omega: f64,
    /// Headings off the path by more than this turn in place first, radians, until they are
    /// within `TURNED_RAD` (0.03 rad) of it.
    pub turn_in_place_rad: f64,
    /// The speed falls linearly to the end of the route over this distance, m.
    pub slow_m: f64,
    /// The slowest approach to the end, m/s.
    pub creep: f64,
}

impl Default for FollowerParams {
    fn default() -> Self {
        Self {
            speed: 0.5,
            settle_m: 0.4,
            omega_max: 1.0,
            turn_omega: 0.4,
            turn_in_place_rad: 45f64.to_radians(),
            slow_m: 0.8,
            creep: 0.02,
        }
    }
}

impl FollowerParams {
    /// Rejects values the follower cannot run with; the error names the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        let checks = [
            ("follower.speed", self.speed),
            ("follower.settle_m", self.settle_m),
            ("follower.omega_max", self.omega_max),
            ("follower.turn_omega", self.turn_omega),
            ("follower.slow_m", self.slow_m),
            ("follower.creep", self.creep),
        ];
        for (name, value) in checks {
            ParamError::check(name, value, positive, "must be finite and > 0")?;
        }
        let angle = |x: f64| x > 0.0 && x < std::f64::consts::PI;
        ParamError::check(
            "follower.turn_in_place_rad",
            self.turn_in_place_rad,
            angle,
            "must be in (0, π)",
        )
    }
}

/// The law; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follower {
    pub params: FollowerParams,
}

impl Follower {
    /// The command at `at` on the path, `to_end` metres before the route's end. With
    /// e the cross-track error and θ the heading error, ė = v sin θ and θ̇ = ω − vκ; the
    /// turn rate ω = v(κ − e/L² − 2 sin θ/L) makes e'' + 2e'/L + e/L² = 0 in arc length.
    pub fn command(&self, at: &PathPoint, to_end: f64) -> Velocity {
        let p = &self.params;
        let w_max = p.omega_max;
        if at.heading_error.abs() > p.turn_in_place_rad {
            return self.turn(at);
        }
        let slow = (to_end / p.slow_m).clamp(0.0, 1.0);
        let mut v = (p.speed * slow).max(p.creep.min(p.speed));
        // The turn rate the curvature and the errors ask for, at most ω_max: slower on a turn
        // tighter than the speed allows.
        let l = p.settle_m;
        let k = at.curvature - at.cross_track / (l * l) - 2.0 * at.heading_error.sin() / l;
        if (v * k).abs() > w_max {
            v = w_max / k.abs();
        }
        Velocity::new(v, v * k)
    }
}

impl Follower {
    /// A turn in place toward the path's heading.
    pub fn turn(&self, at: &PathPoint) -> Velocity {
        let w_max = self.params.turn_omega.min(self.params.omega_max);
        Velocity::new(0.0, (-2.0 * at.heading_error).clamp(-w_max, w_max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose2;
    use crate::robot::Unicycle;
    use crate::route::path::TaughtPath;

    /// Off a straight path by 20 cm and 10°, the robot settles onto it within two settling
    /// distances and a half, without overshooting by more than a centimetre (critical damping).
    #[test]
    fn the_errors_decay_without_overshoot() {
        let line: Vec<Pose2> = (0..=200)
            .map(|k| Pose2::new(0.0, 0.05 * k as f64, 0.0))
            .collect();
        let path = TaughtPath::new(&line).unwrap();
        let f = Follower {
            params: FollowerParams::default(),
        };
        let mut pose = Pose2::from_degrees(0.2, 0.0, 10.0);
        let mut s = 0.0;
        let mut worst_overshoot: f64 = 0.0;
        let dt = 0.01;
        while s < 2.5 {
            let at = path.locate(&pose, s, 1.0);
            s = at.s;
            // Right of the path (x > 0) is a negative cross-track error; overshoot is positive.
            worst_overshoot = worst_overshoot.max(at.cross_track);
            pose = Unicycle::step(&pose, f.command(&at, 8.0), dt);
        }
        let at = path.locate(&pose, s, 1.0);
        assert!(at.cross_track.abs() < 0.01, "{at:?}");
        assert!(worst_overshoot < 0.01, "{worst_overshoot}");
    }

    #[test]
    fn a_robot_facing_away_turns_in_place() {
        let f = Follower {
            params: FollowerParams::default(),
        };
        let at = PathPoint {
            index: 0,
            s: 0.0,
            cross_track: 0.0,
            heading_error: 3.0,
            curvature: 0.0,
        };
        let u = f.command(&at, 5.0);
        assert_eq!(u.v, 0.0);
        assert!(u.omega < 0.0);
    }
}
