//! The `homography` peer: homography-based control for a nonholonomic robot after
//! López-Nicolás, Gans, Bhattacharya, Sagüés, Guerrero and Hutchinson ("Homography-based
//! control scheme for mobile robots with nonholonomic and field-of-view constraints", IEEE
//! T-SMC-B 40(4), 2010): the points it assumes on one plane (the dominant one) give the
//! homography between the current and target views each frame, and the robot follows the
//! shortest path its scheme takes where the field of view constrains nothing — turn to the
//! target, straight to it, turn to its heading. In 1D the homography lacks the vertical
//! that fixes its scale in 3D, so the plane comes from the start's known drive (see
//! [`crate::bearing::homography`]); docs/peers.md gives every choice.

mod params;

pub use params::HomographyParams;

use super::straight_start::{StartStep, StraightStart};
use super::{ControlError, ControlOutput, Controller, Diagnostics, Mode, Observation};
use crate::bearing::{BearingPair, BearingTriplet, Homography1D, Plane, PlaneInThreeViews};
use crate::geometry::{wrap_angle, Pose2, Velocity};
use crate::localize::{key, Key};
use crate::observation::feature_of;
use rustc_hash::FxHashSet;

/// Fewest of the plane's points a frame must keep, and its homography explain: three fit
/// any homography exactly, and a fourth is the first check.
const MIN_FRAME_POINTS: usize = 4;

/// The plane the law assumes: in the target's frame, with the features that lie on it.
#[derive(Debug, Clone)]
struct PlaneTrack {
    plane: Plane,
    keys: FxHashSet<Key>,
}

/// The homography law; see the module documentation.
#[derive(Debug, Clone)]
pub struct HomographyLaw {
    params: HomographyParams,
    premotion_m: f64,
    start: Option<StraightStart>,
    track: Option<PlaneTrack>,
    mode: Mode,
    /// Since when the pose has been within ten position tolerances of the target.
    near_since: Option<f64>,
    /// The command the robot was last sent (through its limits).
    sent: Velocity,
    /// Frames seen: the robust fit's seed moves with it.
    frames: u64,
}

/// The bearing of the target position from `pose`: 0 dead ahead, positive to the right.
fn target_bearing(pose: &Pose2) -> f64 {
    let t = pose.target_in_frame();
    t.x.atan2(t.y)
}

impl HomographyLaw {
    pub fn new(params: HomographyParams) -> Self {
        Self {
            params,
            premotion_m: 0.1,
            start: None,
            track: None,
            mode: Mode::Align,
            near_since: None,
            sent: Velocity::ZERO,
            frames: 0,
        }
    }

    pub fn params(&self) -> &HomographyParams {
        &self.params
    }

    /// The straight drive before `begin`, metres: the known motion the plane comes from.
    pub fn set_premotion_m(&mut self, m: f64) {
        self.premotion_m = m;
    }

    /// The plane in the target's frame from the frame after the straight `drive`: the
    /// dominant plane of the three views, each of its points fitting both the drive (a
    /// known motion) and the initial view's homography to the target image.
    fn plane_of(&self, frame: &Observation<'_>, drive: &Pose2) -> Result<PlaneTrack, ControlError> {
        let p = &self.params;
        let ts = frame.triplets;
        let moved: Vec<BearingPair> = ts.iter().map(|t| (t.initial, t.current)).collect();
        let to_target: Vec<BearingPair> = ts.iter().map(|t| (t.initial, t.target)).collect();
        let no_plane = |found: usize| ControlError::NoPlane {
            found,
            need: p.min_plane_points,
        };
        let (fit, on) = PlaneInThreeViews::fit_robust(&moved, &to_target, drive, p.gate_rad, 0)
            .ok_or(no_plane(0))?;
        let found = on.iter().filter(|o| **o).count();
        if found < p.min_plane_points {
            return Err(no_plane(found));
        }
        let plane = fit.plane.seen_from(&fit.target).ok_or(no_plane(found))?;
        let keys = (0..ts.len())
            .filter(|&i| on[i])
            .map(|i| key(feature_of(frame.features, ts.len(), i), &ts[i]))
            .collect();
        Ok(PlaneTrack { plane, keys })
    }

    /// The current camera in the target's frame, metres, from this frame's homography of
    /// the plane's points, and how many it explains.
    fn locate(&mut self, frame: &Observation<'_>) -> Result<(Pose2, usize), ControlError> {
        let track = self.track.as_ref().ok_or(ControlError::NotStarted)?;
        let ts: &[BearingTriplet] = frame.triplets;
        let pairs: Vec<BearingPair> = (0..ts.len())
            .filter(|&i| {
                let k = key(feature_of(frame.features, ts.len(), i), &ts[i]);
                track.keys.contains(&k)
            })
            .map(|i| (ts[i].target, ts[i].current))
            .collect();
        let none = ControlError::NoHomography { found: pairs.len() };
        if pairs.len() < MIN_FRAME_POINTS {
            return Err(none);
        }
        self.frames += 1;
        let (h, seen) =
            Homography1D::fit_robust(&pairs, self.params.gate_rad, self.frames).ok_or(none)?;
        let found = seen.iter().filter(|s| **s).count();
        let pose = h.pose(&track.plane).filter(|_| found >= MIN_FRAME_POINTS);
        pose.map(|p| (p, found))
            .ok_or(ControlError::NoHomography { found })
    }

    /// The next mode on the pose at time `t`: turn to the target, drive, turn to its
    /// heading, done.
    fn next_mode(&mut self, t: f64, pose: &Pose2, alpha: f64) -> Mode {
        let p = &self.params;
        let rho = pose.distance_to_origin();
        let near = rho < 10.0 * p.position_tolerance_m;
        let since = match near {
            true => *self.near_since.get_or_insert(t),
            false => {
                self.near_since = None;
                t
            }
        };
        let arrived = rho < p.position_tolerance_m || t - since > p.settle_s;
        let heading_ok = wrap_angle(pose.phi).abs() < p.heading_tolerance_deg.to_radians();
        match self.mode {
            Mode::Align | Mode::Drive if arrived => Mode::Rotate,
            Mode::Align if alpha.abs() < p.drive_deg.to_radians() => Mode::Drive,
            Mode::Drive if alpha.abs() > p.align_deg.to_radians() => Mode::Align,
            Mode::Rotate if heading_ok => Mode::Done,
            m => m,
        }
    }

    /// The mode's command on the pose.
    fn command(&self, pose: &Pose2, alpha: f64) -> Velocity {
        let p = &self.params;
        let turn = |w: f64| w.clamp(-p.omega_max, p.omega_max);
        let rho = pose.distance_to_origin();
        match self.mode {
            Mode::Align => Velocity::new(0.0, turn(-p.k_alpha * alpha)),
            Mode::Drive => {
                let v = p.v_max * (rho / p.slow_radius_m).min(1.0) * alpha.cos().max(0.0);
                Velocity::new(v, turn(-p.k_alpha * alpha))
            }
            Mode::Rotate => Velocity::new(0.0, turn(-p.k_phi * wrap_angle(pose.phi))),
            _ => Velocity::ZERO,
        }
    }

    fn output(
        command: Velocity,
        mode: Mode,
        belief: Option<Pose2>,
        points: usize,
    ) -> ControlOutput {
        ControlOutput {
            command,
            mode,
            diagnostics: Diagnostics::Homography {
                belief,
                plane_points: points,
            },
        }
    }

    /// The straight start, then the plane on the frame that ends it.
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
                self.track = Some(self.plane_of(frame, &drive)?);
                self.start = None;
                Ok(None)
            }
            StartStep::Driving(command) => Ok(Some(Self::output(command, Mode::Align, None, 0))),
        }
    }
}

impl Controller for HomographyLaw {
    /// On the first frame after the pre-motion when it was as long as the robust law's
    /// start, else after driving on straight to it: the plane comes from that drive.
    fn begin(&mut self, initial: &Observation<'_>) -> Result<(), ControlError> {
        self.mode = Mode::Align;
        self.near_since = None;
        self.track = None;
        self.frames = 0;
        self.start = StraightStart::after(self.premotion_m);
        if self.start.is_none() {
            let drive = StraightStart::premotion(self.premotion_m);
            self.track = Some(self.plane_of(initial, &drive)?);
        }
        Ok(())
    }

    fn update(&mut self, t: f64, frame: &Observation<'_>) -> Result<ControlOutput, ControlError> {
        if let Some(out) = self.drive_on(t, frame)? {
            return Ok(out);
        }
        if self.mode == Mode::Done {
            return Ok(Self::output(Velocity::ZERO, Mode::Done, None, 0));
        }
        let (pose, points) = self.locate(frame)?;
        let alpha = target_bearing(&pose);
        self.mode = match t > self.params.max_seconds {
            true => Mode::Done,
            false => self.next_mode(t, &pose, alpha),
        };
        let command = self.command(&pose, alpha);
        Ok(Self::output(command, self.mode, Some(pose), points))
    }

    fn applied(&mut self, command: Velocity) {
        self.sent = command;
    }

    fn horizon_s(&self) -> f64 {
        self.params.max_seconds
    }

    /// The law reads the bearings only.
    fn wants_tensor(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests;
