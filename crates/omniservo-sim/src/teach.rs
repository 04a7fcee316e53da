//! `omniservo teach` in the simulator: an operator drives the robot along waypoints with
//! smooth turns (pure pursuit), the camera's frames are rendered and handed with the
//! odometry to the route's [`Teacher`] — the object the node runs on a real drive.

use crate::world::World;
use omniservo::geometry::wrap_angle;
use omniservo::{Pose2, Unicycle, Velocity};
use omniservo_calib::CameraConfig;
use omniservo_route::{Route, TeachError, TeachParams, Teacher};
use omniservo_vision::{RenderedScene, Renderer};

/// How the simulated operator drives and the camera records.
#[derive(Debug, Clone, PartialEq)]
pub struct TeachSetup {
    pub camera: CameraConfig,
    pub camera_height: f64,
    /// Cruise speed, m/s.
    pub speed: f64,
    /// Camera period, s.
    pub dt: f64,
    /// The operator steers to the point this far ahead on the waypoints' polyline, m: turns
    /// come out smooth, about this radius at 90°.
    pub lookahead_m: f64,
    /// Antialiasing rays per pixel and axis (docs/method.md, "Rendering").
    pub samples: u32,
    pub params: TeachParams,
}

impl Default for TeachSetup {
    fn default() -> Self {
        Self {
            camera: CameraConfig::default(),
            camera_height: 1.0,
            speed: 0.5,
            dt: 0.1,
            lookahead_m: 0.8,
            samples: 3,
            params: TeachParams::default(),
        }
    }
}

/// Why a drive could not be taught.
#[derive(Debug, thiserror::Error)]
pub enum TeachRunError {
    #[error("waypoints: {0}")]
    Waypoints(String),
    #[error("the operator's path runs into a wall or box at ({x:.2}, {y:.2})")]
    Collision { x: f64, y: f64 },
    #[error(transparent)]
    Teach(#[from] TeachError),
}

/// The waypoints' polyline with arc length.
struct Polyline {
    points: Vec<nalgebra::Point2<f64>>,
    s: Vec<f64>,
}

impl Polyline {
    fn new(points: &[(f64, f64)]) -> Result<Self, TeachRunError> {
        let bad = |m: &str| TeachRunError::Waypoints(m.into());
        if points.len() < 2 {
            return Err(bad("at least two are needed"));
        }
        if points.iter().any(|(x, y)| !x.is_finite() || !y.is_finite()) {
            return Err(bad("every x and y must be a finite number"));
        }
        let points: Vec<_> = points
            .iter()
            .map(|&(x, y)| nalgebra::Point2::new(x, y))
            .collect();
        let mut s = vec![0.0];
        for w in points.windows(2) {
            let d = (w[1] - w[0]).norm();
            if d < 0.05 {
                return Err(bad("two consecutive waypoints are closer than 5 cm"));
            }
            s.push(s.last().unwrap_or(&0.0) + d);
        }
        Ok(Self { points, s })
    }

    fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    fn at(&self, s: f64) -> nalgebra::Point2<f64> {
        let s = s.clamp(0.0, self.length());
        let i = self
            .s
            .partition_point(|&x| x <= s)
            .clamp(1, self.points.len() - 1);
        let t = (s - self.s[i - 1]) / (self.s[i] - self.s[i - 1]);
        self.points[i - 1] + (self.points[i] - self.points[i - 1]) * t
    }

    /// The arc length of the point nearest to `p` within 2 m ahead of `near` (the polyline
    /// may pass near itself).
    fn project(&self, p: &nalgebra::Point2<f64>, near: f64) -> f64 {
        let mut best = (f64::INFINITY, near);
        for i in 0..self.points.len() - 1 {
            if self.s[i + 1] < near - 0.5 || self.s[i] > near + 2.0 {
                continue;
            }
            let (a, b) = (self.points[i], self.points[i + 1]);
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            let d = (p - (a + ab * t)).norm();
            if d < best.0 {
                best = (d, self.s[i] + t * ab.norm());
            }
        }
        best.1.max(near)
    }
}

/// The operator's command: pure pursuit of the point `lookahead` ahead, slowing to a stop
/// on the last waypoint.
fn operator(line: &Polyline, pose: &Pose2, s: f64, setup: &TeachSetup) -> Velocity {
    let goal = line.at(s + setup.lookahead_m);
    let local = pose.to_local(&goal);
    let alpha = (-local.x).atan2(local.y);
    let remaining = line.length() - s;
    let v = setup.speed * (remaining / 0.5).clamp(0.1, 1.0);
    let l = local.norm().max(0.05);
    Velocity::new(v, 2.0 * v * alpha.sin() / l)
}

/// Drives the waypoints in `world`, rendering every frame, and teaches the route.
pub fn teach(
    world: &World,
    waypoints: &[(f64, f64)],
    setup: &TeachSetup,
) -> Result<Route, TeachRunError> {
    let line = Polyline::new(waypoints)?;
    let mut renderer = Renderer::new(RenderedScene {
        room: world.room.clone(),
        camera: setup.camera.camera(),
        camera_height: setup.camera_height,
    });
    renderer.samples = setup.samples;
    let (a, b) = (line.points[0], line.points[1]);
    let mut pose = Pose2::new(a.x, a.y, (-(b.x - a.x)).atan2(b.y - a.y));
    let mut teacher = Teacher::new(setup.camera.clone(), setup.params);
    let mut taught = Vec::new();
    let mut s = 0.0;
    let max_steps = (3.0 * line.length() / (setup.speed * setup.dt)) as usize + 100;
    for k in 0..max_steps {
        let t = k as f64 * setup.dt;
        if !world.room.is_free(pose.x, pose.y, 0.2) {
            return Err(TeachRunError::Collision {
                x: pose.x,
                y: pose.y,
            });
        }
        teacher.frame(t, &renderer.render(&pose), pose)?;
        taught.push((t, pose));
        s = line.project(&pose.position(), s);
        let end = line.points[line.points.len() - 1];
        // Past the last waypoint, once on the last stretch.
        let past = {
            let n = line.points.len();
            let last = line.points[n - 2];
            s >= line.s[n - 2] && (pose.position() - end).dot(&(end - last)) >= 0.0
        };
        if line.length() - s < 0.005 || past {
            break;
        }
        let u = operator(&line, &pose, s, setup);
        pose = Unicycle::step(&pose, u, setup.dt);
        pose.phi = wrap_angle(pose.phi);
    }
    let mut route = teacher.finish(&world.spec.name, setup.dt, setup.speed)?;
    route.taught = Some(taught);
    Ok(route)
}
