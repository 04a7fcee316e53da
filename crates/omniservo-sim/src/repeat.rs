//! `omniservo repeat` in the simulator: the robot placed in a world (the taught one, or one
//! changed since), its camera rendered every period and handed to the route's
//! [`RouteRun`] — the object the node runs — and the result scored against the true taught
//! trajectory, which only the simulator knows.

use crate::images::Appearance;
use crate::world::World;
use omniservo::geometry::wrap_angle;
use omniservo::route::{Direction, RepeatParams, RepeatPhase, TaughtPath};
use omniservo::{Pose2, Unicycle};
use omniservo_route::{Route, RouteRun};
use omniservo_vision::{RenderedScene, Renderer};
use serde::Serialize;

/// How a repeat is run.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatSetup {
    pub direction: Direction,
    /// The true start; `None`: where the route starts in the order of travel.
    pub start: Option<Pose2>,
    pub camera_height: f64,
    pub dt: f64,
    /// Gaussian sensor noise (gray levels) and brightness gain of the repeat's images.
    pub image_noise: f64,
    pub illumination: f64,
    pub seed: u64,
    pub samples: u32,
    pub params: RepeatParams,
}

impl Default for RepeatSetup {
    fn default() -> Self {
        Self {
            direction: Direction::Forward,
            start: None,
            camera_height: 1.0,
            dt: 0.1,
            image_noise: 0.0,
            illumination: 1.0,
            seed: 1,
            samples: 3,
            params: RepeatParams::default(),
        }
    }
}

/// One period of a repeat: the true pose, the command, the key image tracked from, phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RepeatRow {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub phi: f64,
    pub v: f64,
    pub omega: f64,
    pub key_image: usize,
    pub phase: &'static str,
    /// The true and believed distance from the taught path, m.
    pub cross_track_m: f64,
    pub believed_cross_track_m: f64,
    /// Features tracked and used by the resection.
    pub tracked: usize,
    pub resected: Option<usize>,
}

/// What a repeat did (the JSON of `omniservo repeat --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RepeatResult {
    pub outcome: &'static str,
    pub failure_kind: Option<&'static str>,
    pub reason: Option<String>,
    pub direction: Direction,
    /// What the errors are measured against: `taught` (the true taught trajectory,
    /// taught.csv) or `odometry` (a route taught on a robot, which has none).
    pub scored_against: &'static str,
    pub cross_track_rmse_m: f64,
    pub cross_track_max_m: f64,
    pub final_position_error_m: f64,
    pub final_heading_error_deg: f64,
    pub key_images_passed: usize,
    /// Where a start off the route joined it: the key image found, the features explained,
    /// and the true distance from the joined pose's belief, m.
    pub joined_key: Option<usize>,
    pub joined_features: Option<usize>,
    pub join_error_m: Option<f64>,
    pub distance_m: f64,
    pub duration_s: f64,
    #[serde(skip)]
    pub rows: Vec<RepeatRow>,
}

/// Why a repeat could not start.
#[derive(Debug, thiserror::Error)]
pub enum RepeatRunError {
    #[error(transparent)]
    Route(#[from] omniservo::route::RouteError),
    #[error("the start ({x:.2}, {y:.2}) is inside a wall or box, or outside the world")]
    Start { x: f64, y: f64 },
}

/// The true pose of the robot when key image `k` was taken.
fn true_key_pose(route: &Route, taught: &[(f64, Pose2)], k: usize) -> Pose2 {
    let t = route.file.key_images[k].t;
    let i = taught
        .partition_point(|(tt, _)| *tt < t - 1e-9)
        .min(taught.len() - 1);
    taught[i].1
}

/// The stamp a camera driver gives the frame taken at `t`: whole nanoseconds, read back as
/// seconds plus nanoseconds (ROS's `builtin_interfaces/Time`, `omniservo_ros::msgs::Time`).
/// `ros-sim` stamps its frames so; with the same stamps the simulator and the node compute
/// the same commands to the last bit (tests/lockstep.rs), where a sum of periods (4.699…9
/// against 4.7) sent the tracker's guesses a bit apart.
fn camera_stamp(t: f64) -> f64 {
    let ns = (t * 1e9).round() as i64;
    ns.div_euclid(1_000_000_000) as f64 + ns.rem_euclid(1_000_000_000) as f64 * 1e-9
}

/// Runs a repeat of `route` in `world`.
pub fn repeat(
    route: &Route,
    world: &World,
    setup: &RepeatSetup,
) -> Result<RepeatResult, RepeatRunError> {
    // A route taught on a robot has no true trajectory: its odometry stands in (a simulated
    // robot's odometry is exact).
    let (taught, scored_against) = match &route.taught {
        Some(t) => (t.clone(), "taught"),
        None => (route.odometry.clone(), "odometry"),
    };
    let truth_path = {
        let poses: Vec<Pose2> = taught.iter().map(|(_, p)| *p).collect();
        let p = TaughtPath::new(&poses)?;
        match setup.direction {
            Direction::Forward => p,
            Direction::Reverse => p.reversed(),
        }
    };
    let camera = route.file.camera.camera();
    let mut renderer = Renderer::new(RenderedScene {
        room: world.room.clone(),
        camera: camera.clone(),
        camera_height: setup.camera_height,
    });
    renderer.samples = setup.samples;
    let mut appearance = Appearance::with(setup.image_noise, setup.seed, setup.illumination);
    let believed = RouteRun::start_of(route, setup.direction);
    let mut pose = setup.start.unwrap_or(believed);
    let start = pose;
    if !world.room.is_free(pose.x, pose.y, 0.0) {
        return Err(RepeatRunError::Start {
            x: pose.x,
            y: pose.y,
        });
    }
    let n = route.file.key_images.len();
    let end_key = match setup.direction {
        Direction::Forward => n - 1,
        Direction::Reverse => 0,
    };
    let goal = true_key_pose(route, &taught, end_key);
    let mut run = RouteRun::new(
        route.clone(),
        setup.direction,
        camera,
        believed,
        setup.params,
    )?;
    let max_t = 2.0 * route.file.length_m / setup.params.follower.speed + 60.0;
    let (mut rows, mut s, mut distance) = (Vec::new(), 0.0, 0.0);
    let (mut sq, mut worst, mut counted) = (0.0, 0.0f64, 0usize);
    // Key images passed: legs advanced (two close key images may pass in one period).
    let (mut passed, mut last_leg) = (0usize, None::<usize>);
    // Key images passed once a joining robot is on the route.
    let mut on_route_passed = 0usize;
    let mut failure: Option<(&'static str, String)> = None;
    let mut t = 0.0;
    // A start off the route joins it from the first image; its errors count from the first
    // key image it passes once on the route (within 5 cm of it, as it believes).
    let joining = setup.start.is_some();
    let mut joined = None;
    while t <= max_t {
        let image = appearance.apply(renderer.render(&pose));
        if joining && joined.is_none() {
            match run.join(&image) {
                Ok(j) => joined = Some(j),
                Err(e) => {
                    failure = Some(("not_found", e.to_string()));
                    break;
                }
            }
        }
        let step = match run.frame(camera_stamp(t), &image) {
            Ok(step) => step,
            Err(e) => {
                failure = Some(("frontend", e.to_string()));
                break;
            }
        };
        if let Some(before) = last_leg.filter(|l| *l != step.leg) {
            passed += step.leg - before;
            on_route_passed += usize::from(!run.repeat().is_joining());
        }
        last_leg = Some(step.leg);
        let truth = if t == 0.0 {
            // Anywhere on the route: a start off it may be beside any stretch.
            let length = truth_path.length();
            truth_path.locate(&pose, length / 2.0, length)
        } else {
            truth_path.locate(&pose, s, 1.5)
        };
        s = truth.s;
        if !joining || on_route_passed > 0 {
            sq += truth.cross_track.powi(2);
            worst = worst.max(truth.cross_track.abs());
            counted += 1;
        }
        rows.push(RepeatRow {
            t: camera_stamp(t),
            x: pose.x,
            y: pose.y,
            phi: pose.phi,
            v: step.command.v,
            omega: step.command.omega,
            key_image: step.entry_key,
            phase: step.phase.name(),
            cross_track_m: truth.cross_track,
            believed_cross_track_m: step.at.cross_track,
            tracked: run.tracked(),
            resected: step.resected,
        });
        if let Some(stop) = step.stop {
            failure = Some((stop.kind(), stop.to_string()));
            break;
        }
        if step.phase == RepeatPhase::Done {
            break;
        }
        let next = Unicycle::step(&pose, step.command, setup.dt);
        distance += (next.position() - pose.position()).norm();
        pose = Pose2::new(next.x, next.y, wrap_angle(next.phi));
        if !world.room.is_free(pose.x, pose.y, 0.2) {
            failure = Some((
                "collision",
                format!("ran into a wall or box at ({:.2}, {:.2})", pose.x, pose.y),
            ));
            break;
        }
        t += setup.dt;
    }
    let done = failure.is_none() && run.repeat().phase() == RepeatPhase::Done;
    if failure.is_none() && !done {
        failure = Some(("timeout", format!("not at the end after {max_t:.0} s")));
    }
    Ok(RepeatResult {
        outcome: if done { "reached" } else { "failed" },
        failure_kind: failure.as_ref().map(|f| f.0),
        reason: failure.map(|f| f.1),
        direction: setup.direction,
        scored_against,
        cross_track_rmse_m: (sq / counted.max(1) as f64).sqrt(),
        cross_track_max_m: worst,
        final_position_error_m: (pose.position() - goal.position()).norm(),
        final_heading_error_deg: wrap_angle(pose.phi - goal.phi).to_degrees(),
        key_images_passed: passed + usize::from(done),
        joined_key: joined.map(|j| j.key),
        joined_features: joined.map(|j| j.inliers),
        join_error_m: joined.map(|j| (j.pose.position() - start.position()).norm()),
        distance_m: distance,
        duration_s: t,
        rows,
    })
}
