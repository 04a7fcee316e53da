//! Posture stabilization of a unicycle from its pose: the smooth polar-coordinate law of
//! Aicardi, Casalino, Bicchi and Balestrino ("Closed loop steering of unicycle-like vehicles
//! via Lyapunov techniques", IEEE Robotics & Automation Magazine 2(1), 1995), in the form of
//! Siciliano et al., *Robotics: Modelling, Planning and Control* (2009), §11.6.2. The `pbvs`
//! peer law steers by it on the pose the localizer resects (docs/peers.md).

use crate::control::{Mode, ParamError};
use crate::geometry::{wrap_angle, Pose2, Velocity};

/// The law's gains and when it counts the posture reached.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct PostureParams {
    /// k1: speed per metre of distance, 1/s (v = k1 ρ cos γ).
    pub k_rho: f64,
    /// k2: turn rate per radian of γ, the heading's error from the target's direction, 1/s.
    pub k_gamma: f64,
    /// k3: weight of δ, the direction of approach's error, in the turn rate.
    pub k_delta: f64,
    /// The position counts as reached within this distance, metres.
    pub position_tolerance_m: f64,
    /// The heading counts as reached within this, °.
    pub heading_tolerance_deg: f64,
}

impl Default for PostureParams {
    /// Gains for a time constant of 2 s in distance, γ's about three times as fast (the law
    /// converges for any positive gains; docs/peers.md gives these choices); the robust
    /// law's tolerances.
    fn default() -> Self {
        Self {
            k_rho: 0.5,
            k_gamma: 1.5,
            k_delta: 1.5,
            position_tolerance_m: 0.003,
            heading_tolerance_deg: 0.05,
        }
    }
}

impl PostureParams {
    /// Rejects a gain or tolerance that is not positive, naming it.
    pub fn validate(&self) -> Result<(), ParamError> {
        let pos = |x: f64| x > 0.0;
        ParamError::check("k_rho", self.k_rho, pos, "must be > 0 1/s")?;
        ParamError::check("k_gamma", self.k_gamma, pos, "must be > 0 1/s")?;
        ParamError::check("k_delta", self.k_delta, pos, "must be > 0")?;
        let tolerance = self.position_tolerance_m;
        ParamError::check("position_tolerance_m", tolerance, pos, "must be > 0 m")?;
        let heading = self.heading_tolerance_deg;
        ParamError::check("heading_tolerance_deg", heading, pos, "must be > 0°")
    }

    /// Whether `pose` (target frame) is within both tolerances.
    pub fn reached(&self, pose: &Pose2) -> bool {
        self.position_reached(pose) && self.heading_reached(pose)
    }

    fn position_reached(&self, pose: &Pose2) -> bool {
        pose.distance_to_origin() < self.position_tolerance_m
    }

    fn heading_reached(&self, pose: &Pose2) -> bool {
        wrap_angle(pose.phi).abs() < self.heading_tolerance_deg.to_radians()
    }

    /// The next mode after `mode` on the believed `pose`: the posture law until the position
    /// is reached, then a turn in place to the heading ([`Mode::Rotate`]), then done. The
    /// end is our choice, which the paper leaves open: at ρ → 0 the law's γ is undefined, and
    /// a belief that jitters by millimetres (1 px of noise) sends it round in circles there
    /// without ever meeting both tolerances at once (docs/peers.md).
    pub fn next_mode(&self, mode: Mode, pose: &Pose2) -> Mode {
        match mode {
            Mode::Done => Mode::Done,
            Mode::Rotate | Mode::Posture if self.reached(pose) => Mode::Done,
            Mode::Rotate if self.heading_reached(pose) => Mode::Done,
            Mode::Rotate => Mode::Rotate,
            _ if self.position_reached(pose) => Mode::Rotate,
            _ => Mode::Posture,
        }
    }

    /// The command at `pose`, its speed and turn rate clamped to `limits` (m/s, rad/s) with
    /// each kept in sign.
    pub fn command(&self, pose: &Pose2, limits: (f64, f64)) -> Velocity {
        let polar = Polar::of(pose);
        let (v, omega) = polar.law(self);
        Velocity::new(
            v.clamp(-limits.0, limits.0),
            omega.clamp(-limits.1, limits.1),
        )
    }
}

/// The pose in the law's polar coordinates: ρ the distance to the target, γ the heading's
/// angle from the direction to the target, δ = γ + θ that direction's angle from the
/// target's heading (Siciliano et al. (11.88)); γ and δ wrapped to (−π, π].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Polar {
    pub rho: f64,
    pub gamma: f64,
    pub delta: f64,
}

impl Polar {
    /// From a pose in the target frame. The law's frame has X forward and Y to the left of
    /// the target, θ counter-clockwise: X = y, Y = −x, θ = φ in ours (docs/method.md).
    pub fn of(pose: &Pose2) -> Self {
        let (big_x, big_y, theta) = (pose.y, -pose.x, pose.phi);
        let gamma = wrap_angle(big_y.atan2(big_x) - theta + std::f64::consts::PI);
        Self {
            rho: big_x.hypot(big_y),
            gamma,
            delta: wrap_angle(gamma + theta),
        }
    }

    /// (11.91): v = k1 ρ cos γ, ω = k2 γ + k1 (sin γ cos γ / γ)(γ + k3 δ).
    pub fn law(&self, p: &PostureParams) -> (f64, f64) {
        let Self { rho, gamma, delta } = *self;
        // sin γ cos γ / γ → 1 as γ → 0.
        let sinc = if gamma.abs() < 1e-9 {
            1.0
        } else {
            gamma.sin() * gamma.cos() / gamma
        };
        let v = p.k_rho * rho * gamma.cos();
        let omega = p.k_gamma * gamma + p.k_rho * sinc * (gamma + p.k_delta * delta);
        (v, omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Unicycle;

    /// The Lyapunov function of (11.92): V = ½(ρ² + γ² + k3 δ²).
    fn lyapunov(pose: &Pose2, p: &PostureParams) -> f64 {
        let q = Polar::of(pose);
        0.5 * (q.rho * q.rho + q.gamma * q.gamma + p.k_delta * q.delta * q.delta)
    }

    /// Along the unclamped law, V decreases: its change over a short step of the true
    /// kinematics (1) is negative wherever γ and δ are away from their wrap at ±π.
    #[test]
    fn the_lyapunov_function_decreases_along_the_law() {
        let p = PostureParams::default();
        let dt = 1e-5;
        for (x, y, deg) in [(0.0, -8.0, 0.0), (5.0, -5.0, 45.0), (-2.0, 1.0, -60.0)] {
            let pose = Pose2::from_degrees(x, y, deg);
            let u = p.command(&pose, (f64::INFINITY, f64::INFINITY));
            let next = Unicycle::step(&pose, u, dt);
            let dv = (lyapunov(&next, &p) - lyapunov(&pose, &p)) / dt;
            assert!(dv < 0.0, "V̇ = {dv} at ({x}, {y}, {deg}°)");
        }
    }

    /// The polar coordinates against their definition at hand-worked poses: straight behind
    /// the target facing it, γ = δ = 0; abeam to its right facing forward, γ = π/2 (the target to the left).
    #[test]
    fn polar_coordinates_match_their_definition() {
        let behind = Polar::of(&Pose2::new(0.0, -2.0, 0.0));
        assert!((behind.rho - 2.0).abs() < 1e-12);
        assert!(behind.gamma.abs() < 1e-12 && behind.delta.abs() < 1e-12);
        // At x = 2 (the target's right), heading forward: the target lies 90° to the left.
        let abeam = Polar::of(&Pose2::new(2.0, 0.0, 0.0));
        assert!((abeam.gamma - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    /// In closed loop on the exact pose, with the limits of a robot, the law brings the
    /// unicycle to the target posture from Table 1's starts and from any heading.
    #[test]
    fn the_law_reaches_the_posture_from_any_heading() {
        let p = PostureParams::default();
        for (x, y, deg) in [
            (0.0, -8.0, 0.0),
            (5.0, -5.0, 45.0),
            (-4.0, -6.0, 180.0),
            (1.0, -1.0, -120.0),
        ] {
            let mut pose = Pose2::from_degrees(x, y, deg);
            let mut t = 0.0;
            while !p.reached(&pose) && t < 300.0 {
                pose = Unicycle::step(&pose, p.command(&pose, (0.5, 1.0)), 0.01);
                t += 0.01;
            }
            assert!(
                p.reached(&pose),
                "from ({x}, {y}, {deg}°): {pose:?} at {t} s"
            );
        }
    }

    /// The end: the posture law until the position is reached, a turn in place to the
    /// heading, done; done stays done, and a turn in place never goes back to the law.
    #[test]
    fn the_end_turns_in_place_once_the_position_is_reached() {
        let p = PostureParams::default();
        let far = Pose2::from_degrees(0.0, -1.0, 10.0);
        let there_turned = Pose2::from_degrees(0.001, 0.0, 10.0);
        let there = Pose2::from_degrees(0.001, 0.0, 0.01);
        assert_eq!(p.next_mode(Mode::Posture, &far), Mode::Posture);
        assert_eq!(p.next_mode(Mode::Posture, &there_turned), Mode::Rotate);
        assert_eq!(p.next_mode(Mode::Rotate, &far), Mode::Rotate);
        assert_eq!(p.next_mode(Mode::Rotate, &there), Mode::Done);
        assert_eq!(p.next_mode(Mode::Done, &far), Mode::Done);
    }
}
