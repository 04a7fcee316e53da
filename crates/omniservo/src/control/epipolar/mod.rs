//! The `epipolar` peer: epipole-based visual servoing for a nonholonomic robot with a
//! central camera, in two steps after Mariottini, Prattichizzo and Oriolo ("Image-based
//! visual servoing for nonholonomic mobile robots with central catadioptric camera", ICRA
//! 2006; T-RO 23(1), 2007 for perspective cameras): the epipoles align the robot with the
//! target's axis, then the feature points translate it along the axis onto the target, the
//! epipoles being undefined there. The laws of each step are ours, derived from the epipoles'
//! kinematics in docs/peers.md: the papers' full text was not to hand.

mod epipoles;
mod params;
mod translation;

pub use epipoles::{EpipoleTracker, Epipoles};
pub use params::EpipolarParams;
pub use translation::AxisFit;

use super::straight_start::{StartStep, StraightStart};
use super::{
    ControlError, ControlOutput, Controller, Diagnostics, LocalizeError, Mode, Observation,
};
use crate::bearing::geometry_from_drive;
use crate::geometry::{wrap_angle, Pose2, Velocity};
use crate::localize::motion_geometry;
use std::f64::consts::PI;

/// Which end of the target's axis the robot aligns on: behind the target facing it, or in
/// front with its back to it (then it translates backwards).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Side {
    /// The target epipole's goal: π behind, 0 in front.
    target: f64,
    /// The current epipole's goal: 0 behind (the target ahead), π in front.
    current: f64,
    /// The speed's sign toward the target.
    drive: f64,
}

impl Side {
    const BEHIND: Self = Self {
        target: PI,
        current: 0.0,
        drive: 1.0,
    };
    const FRONT: Self = Self {
        target: 0.0,
        current: PI,
        drive: -1.0,
    };

    /// The nearer end for epipoles `e`.
    fn nearer(e: &Epipoles) -> Self {
        if e.target.cos() < 0.0 {
            Self::BEHIND
        } else {
            Self::FRONT
        }
    }

    /// (a, c): the target epipole's error and the current epipole's, radians.
    fn errors(&self, e: &Epipoles) -> (f64, f64) {
        (
            wrap_angle(e.target - self.target),
            wrap_angle(e.current - self.current),
        )
    }
}

/// The two-step epipolar law; see the module documentation.
#[derive(Debug, Clone)]
pub struct EpipolarLaw {
    params: EpipolarParams,
    premotion_m: f64,
    tracker: Option<EpipoleTracker>,
    side: Side,
    mode: Mode,
    /// The last translation fit, the next one's start.
    axis: AxisFit,
    /// Consecutive frames that found the robot aligned (or the baseline short).
    aligned_frames: usize,
    /// While the straight start drives on.
    start: Option<StraightStart>,
    /// The command the robot was last sent (through its limits).
    sent: Velocity,
}

/// Frames in a row that must find the robot aligned before it translates: one noisy
/// decomposition is not an alignment.
const ALIGNED_FRAMES: usize = 10;

impl EpipolarLaw {
    pub fn new(params: EpipolarParams) -> Self {
        Self {
            params,
            premotion_m: 0.1,
            tracker: None,
            side: Side::BEHIND,
            mode: Mode::Alignment,
            axis: AxisFit::ZERO,
            aligned_frames: 0,
            start: None,
            sent: Velocity::ZERO,
        }
    }

    pub fn params(&self) -> &EpipolarParams {
        &self.params
    }

    /// The straight drive before `begin`, metres: what tells the tensor's root at the start.
    pub fn set_premotion_m(&mut self, m: f64) {
        self.premotion_m = m;
    }

    /// The alignment step's command for epipole errors (a, c): the current epipole is
    /// steered to c_d = −k_axis·a (clamped), which makes ȧ = u sin c / ρ drive a to zero
    /// faster than the distance shrinks; ω makes c follow c_d, the feed-forward ȧ left out
    /// (it needs the unknown ρ: the linearization is approximate); the speed falls with the
    /// heading's error from c_d.
    fn align(&self, a: f64, c: f64) -> Velocity {
        let p = &self.params;
        let max = p.max_offset_deg.to_radians();
        let desired = (-p.k_axis * a).clamp(-max, max);
        let error = wrap_angle(c - desired);
        let u = p.v_max * error.cos().max(0.0);
        let omega = (p.k_heading * error).clamp(-p.omega_max, p.omega_max);
        Velocity::new(self.side.drive * u, omega)
    }

    /// The translation step's command from the features' fit.
    fn translate(&self, fit: &AxisFit) -> Velocity {
        let p = &self.params;
        Velocity::new(
            (p.k_translation * fit.to_go).clamp(-p.v_max, p.v_max),
            (-p.k_rotation * fit.heading).clamp(-p.omega_max, p.omega_max),
        )
    }

    fn aligned(&self, a: f64, c: f64, baseline: f64) -> bool {
        let p = &self.params;
        let on_axis = a.abs() < p.axis_tolerance_deg.to_radians()
            && c.abs() < p.heading_tolerance_deg.to_radians();
        on_axis || baseline < p.short_baseline
    }

    fn arrived(&self, fit: &AxisFit) -> bool {
        fit.to_go.abs() < self.params.arrival_to_go
            && fit.heading.abs() < self.params.arrival_heading_deg.to_radians()
    }

    fn output(
        command: Velocity,
        mode: Mode,
        epipoles: Option<Epipoles>,
        fit: Option<AxisFit>,
    ) -> ControlOutput {
        ControlOutput {
            command,
            mode,
            diagnostics: Diagnostics::Epipolar {
                epipoles: epipoles.map(|e| [e.current, e.target]),
                axis: fit.map(|f| [f.heading, f.to_go]),
            },
        }
    }

    fn alignment(&mut self, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        let tracker = self.tracker.as_mut().ok_or(ControlError::NotStarted)?;
        let pose = tracker.locate(frame).ok_or(ControlError::NoEpipoles)?;
        let e = Epipoles::of_pose(&pose);
        let (a, c) = self.side.errors(&e);
        self.aligned_frames = match self.aligned(a, c, pose.distance_to_origin()) {
            true => self.aligned_frames + 1,
            false => 0,
        };
        if self.aligned_frames >= ALIGNED_FRAMES {
            self.mode = Mode::Translation;
            self.axis = AxisFit {
                heading: pose.phi,
                to_go: -pose.y,
                offset: pose.x,
            };
            return self.translation(frame, Some(e));
        }
        Ok(Self::output(
            self.align(a, c),
            Mode::Alignment,
            Some(e),
            None,
        ))
    }

    fn translation(
        &mut self,
        frame: &Observation<'_>,
        epipoles: Option<Epipoles>,
    ) -> Result<ControlOutput, ControlError> {
        let tracker = self.tracker.as_ref().ok_or(ControlError::NotStarted)?;
        let fit = AxisFit::fit(frame.triplets, tracker.initial(), self.axis)
            .ok_or(ControlError::NoAxisFit)?;
        self.axis = fit;
        if self.arrived(&fit) {
            self.mode = Mode::Done;
            return Ok(Self::output(
                Velocity::ZERO,
                Mode::Done,
                epipoles,
                Some(fit),
            ));
        }
        Ok(Self::output(
            self.translate(&fit),
            Mode::Translation,
            epipoles,
            Some(fit),
        ))
    }
}

impl EpipolarLaw {
    /// The start's geometry after the straight `drive` (metres, initial camera's frame), as
    /// the paper's law estimates φ1 (docs/method.md): the tensor's root that the drive
    /// explains, or the scene it triangulates where the centres are collinear; then the
    /// nearer end of the target's axis.
    fn start_on(&mut self, frame: &Observation<'_>, drive: Pose2) -> Result<(), ControlError> {
        let (start, current) = match motion_geometry(frame, drive) {
            Ok(g) => (g.initial, g.current),
            Err(e) => {
                geometry_from_drive(frame.triplets, drive).ok_or(ControlError::Localize(e))?
            }
        };
        let tracker = EpipoleTracker::new(start, current)
            .ok_or(ControlError::Localize(LocalizeError::NoGeometry))?;
        self.side = Side::nearer(&Epipoles::of_pose(&current));
        self.tracker = Some(tracker);
        self.start = None;
        Ok(())
    }

    /// The straight start, dead-reckoned from the commands sent: on at the robust law's
    /// speed to the robust law's baseline, then the start's geometry on that frame.
    fn drive_on(
        &mut self,
        t: f64,
        frame: &Observation<'_>,
    ) -> Result<Option<ControlOutput>, ControlError> {
        let Some(start) = &mut self.start else {
            return Ok(None);
        };
        match start.step(t, self.sent) {
            StartStep::Reached(drive) => {
                self.start_on(frame, drive)?;
                Ok(None)
            }
            StartStep::Driving(command) => {
                Ok(Some(Self::output(command, Mode::Alignment, None, None)))
            }
        }
    }
}

impl Controller for EpipolarLaw {
    /// On the first frame after the pre-motion when it was as long as the robust law's
    /// start, else after driving on straight to it: under 1 px of noise the initial camera
    /// that a 10 cm drive gives, which every later frame is matched against, is far off.
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        self.mode = Mode::Alignment;
        self.aligned_frames = 0;
        self.tracker = None;
        self.start = StraightStart::after(self.premotion_m);
        match self.start {
            Some(_) => Ok(()),
            None => self.start_on(initial, StraightStart::premotion(self.premotion_m)),
        }
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        if let Some(out) = self.drive_on(t, frame)? {
            return Ok(out);
        }
        match self.mode {
            Mode::Done => Ok(Self::output(Velocity::ZERO, Mode::Done, None, None)),
            Mode::Translation => self.translation(frame, None),
            _ => self.alignment(frame),
        }
    }

    fn applied(&mut self, command: Velocity) {
        self.sent = command;
    }

    fn horizon_s(&self) -> f64 {
        self.params.max_seconds
    }

    /// The alignment step reads the tensor's decomposition; the translation step only the
    /// bearings.
    fn wants_tensor(&self) -> bool {
        self.mode == Mode::Alignment
    }
}

#[cfg(test)]
mod tests;
