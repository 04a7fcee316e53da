//! The taught path as the robot repeats it: the poses of the taught drive, dense, in the
//! route's frame, with their arc length and curvature (docs/teach-repeat.md, "Following").

use super::RouteError;
use crate::geometry::{wrap_angle, Pose2};
use nalgebra::Point2;

/// Curvature is the heading's change over this arc length either side, metres: a finite
/// difference over the taught poses that a few centimetres of jitter do not upset.
const CURVATURE_SPAN_M: f64 = 0.15;

/// The taught drive's poses, each with its distance along the route and the path's
/// curvature there (rad/m, positive turning counter-clockwise). The robot drove forwards
/// along it: its heading is the direction of travel.
#[derive(Debug, Clone, PartialEq)]
pub struct TaughtPath {
    poses: Vec<Pose2>,
    s: Vec<f64>,
    curvature: Vec<f64>,
}

/// Where a pose is relative to the path: the nearest point's index and arc length, the
/// signed distance from it (positive to the left of the direction of travel), the heading
/// off the path's, and the path's curvature there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    pub index: usize,
    pub s: f64,
    pub cross_track: f64,
    pub heading_error: f64,
    pub curvature: f64,
}

impl TaughtPath {
    /// A path through `poses`; poses closer than a millimetre to the last one kept are
    /// dropped (a robot standing still).
    pub fn new(poses: &[Pose2]) -> Result<Self, RouteError> {
        if let Some(k) = poses.iter().position(|p| !p.is_finite()) {
            return Err(RouteError::Path(format!("pose {k} is not finite")));
        }
        let mut kept: Vec<Pose2> = Vec::with_capacity(poses.len());
        let mut s = Vec::with_capacity(poses.len());
        for p in poses {
            match kept.last() {
                None => s.push(0.0),
                Some(last) => {
                    let d = (p.position() - last.position()).norm();
                    if d < 1e-3 {
                        continue;
                    }
                    s.push(s.last().unwrap_or(&0.0) + d);
                }
            }
            kept.push(*p);
        }
        if kept.len() < 2 {
            return Err(RouteError::Path("fewer than two distinct poses".into()));
        }
        let curvature = curvatures(&kept, &s);
        Ok(Self {
            poses: kept,
            s,
            curvature,
        })
    }

    pub fn poses(&self) -> &[Pose2] {
        &self.poses
    }

    pub fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// The arc length of pose `index`.
    pub fn s(&self, index: usize) -> f64 {
        self.s[index.min(self.s.len() - 1)]
    }

    /// The same path driven the other way, still forwards: poses in reverse order, each
    /// turned by π; arc length from the old end.
    pub fn reversed(&self) -> Self {
        let poses: Vec<Pose2> = (self.poses.iter().rev())
            .map(|p| Pose2::new(p.x, p.y, wrap_angle(p.phi + std::f64::consts::PI)))
            .collect();
        let s: Vec<f64> = self.s.iter().rev().map(|s| self.length() - s).collect();
        let curvature = curvatures(&poses, &s);
        Self {
            poses,
            s,
            curvature,
        }
    }

    /// The index of the pose nearest to arc length `s`.
    pub fn index_at(&self, s: f64) -> usize {
        self.s.partition_point(|&x| x < s).min(self.poses.len() - 1)
    }

    /// Where `pose` is, searching the path's segments from `window_m` behind to `window_m`
    /// ahead of arc length `near` (the last place found: the path may pass near itself).
    pub fn locate(&self, pose: &Pose2, near: f64, window_m: f64) -> PathPoint {
        let (lo, hi) = (
            self.index_at(near - window_m).saturating_sub(1),
            self.index_at(near + window_m),
        );
        let p = pose.position();
        let mut best = (f64::INFINITY, lo, 0.0);
        for i in lo..hi.max(lo + 1).min(self.poses.len() - 1) {
            let (a, b) = (self.poses[i].position(), self.poses[i + 1].position());
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let d = (p - (a + ab * t)).norm_squared();
            if d < best.0 {
                best = (d, i, t);
            }
        }
        self.point_on(pose, best.1, best.2)
    }

    fn point_on(&self, pose: &Pose2, i: usize, t: f64) -> PathPoint {
        let (a, b) = (&self.poses[i], &self.poses[i + 1]);
        let q: Point2<f64> = a.position() + (b.position() - a.position()) * t;
        let heading = a.phi + t * wrap_angle(b.phi - a.phi);
        let path = Pose2::new(q.x, q.y, heading);
        // Left of travel is minus the robot's right axis.
        let cross_track = -(pose.position() - q).dot(&path.right_axis());
        PathPoint {
            index: if t < 0.5 { i } else { i + 1 },
            s: self.s[i] + t * (self.s[i + 1] - self.s[i]),
            cross_track,
            heading_error: wrap_angle(pose.phi - heading),
            curvature: self.curvature[i] + t * (self.curvature[i + 1] - self.curvature[i]),
        }
    }
}

/// dφ/ds at every pose: the heading's change between the poses about
/// [`CURVATURE_SPAN_M`] behind and ahead, over the arc length between them.
fn curvatures(poses: &[Pose2], s: &[f64]) -> Vec<f64> {
    let n = poses.len();
    (0..n)
        .map(|i| {
            let back = s[..i].partition_point(|&x| x < s[i] - CURVATURE_SPAN_M);
            let ahead = (i + s[i..].partition_point(|&x| x <= s[i] + CURVATURE_SPAN_M))
                .min(n - 1)
                .max(i);
            let ds = s[ahead] - s[back];
            if ds <= 0.0 {
                return 0.0;
            }
            wrap_angle(poses[ahead].phi - poses[back].phi) / ds
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quarter circle of radius r turning left, from the origin heading along +y.
    fn arc(r: f64, n: usize) -> Vec<Pose2> {
        (0..=n)
            .map(|k| {
                let a = std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
                // Centre at (−r, 0); forward (−sin φ, cos φ).
                Pose2::new(-r + r * a.cos(), r * a.sin(), a)
            })
            .collect()
    }

    #[test]
    fn an_arc_has_its_length_and_curvature() {
        let path = TaughtPath::new(&arc(2.0, 400)).unwrap();
        assert!((path.length() - std::f64::consts::PI).abs() < 1e-4);
        let mid = path.locate(&path.poses()[200], 1.5, 1.0);
        assert!((mid.curvature - 0.5).abs() < 1e-3, "{}", mid.curvature);
        assert!(mid.cross_track.abs() < 1e-9 && mid.heading_error.abs() < 1e-9);
    }

    /// A pose off the path to the left of travel has a positive cross-track error; the
    /// reversed path sees it on its right.
    #[test]
    fn cross_track_is_signed_left_of_travel() {
        let straight: Vec<Pose2> = (0..=10).map(|k| Pose2::new(0.0, k as f64, 0.0)).collect();
        let path = TaughtPath::new(&straight).unwrap();
        // Heading along +y, left is −x.
        let p = path.locate(&Pose2::new(-0.3, 4.2, 0.1), 4.0, 2.0);
        assert!((p.cross_track - 0.3).abs() < 1e-12 && (p.s - 4.2).abs() < 1e-12);
        assert!((p.heading_error - 0.1).abs() < 1e-12);
        let back = path.reversed();
        let q = back.locate(&Pose2::new(-0.3, 4.2, std::f64::consts::PI), 5.8, 2.0);
        assert!((q.cross_track + 0.3).abs() < 1e-12 && (q.s - 5.8).abs() < 1e-12);
        assert!(q.heading_error.abs() < 1e-12);
        // The reversed arc turns the other way.
        let arc = TaughtPath::new(&arc(2.0, 400)).unwrap().reversed();
        let m = arc.locate(&arc.poses()[200], 1.5, 1.0);
        assert!((m.curvature + 0.5).abs() < 1e-3, "{}", m.curvature);
    }

    #[test]
    fn bad_paths_are_refused() {
        assert!(TaughtPath::new(&[Pose2::ORIGIN]).is_err());
        assert!(TaughtPath::new(&[Pose2::ORIGIN, Pose2::new(0.0, 0.0, 1.0)]).is_err());
        assert!(TaughtPath::new(&[Pose2::ORIGIN, Pose2::new(f64::NAN, 1.0, 0.0)]).is_err());
    }
}
