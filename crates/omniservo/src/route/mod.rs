//! Teach and repeat: a route taught once as key images with the odometry between them, and
//! repeated through them (docs/teach-repeat.md). Each leg between two key images is the
//! paper's three views — the key image behind, the current view, the key image ahead — with
//! the taught odometry between the two key images fixing the scale: the leg's features are
//! triangulated from the key images ([`LegMap`]), every frame's pose is resected from them,
//! and a path-following law ([`Follower`]) keeps the robot on the taught path. At the route's
//! end the robot stops on the last key image's position and turns to its heading.

mod follower;
mod map;
mod path;
mod repeat;

pub use follower::{Follower, FollowerParams};
pub use map::LegMap;
pub use path::{PathPoint, TaughtPath};
pub use repeat::{Direction, Repeat, RepeatParams, RepeatPhase, RepeatStep, RepeatStop};

use crate::geometry::Pose2;

/// Why a route cannot be repeated as given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RouteError {
    #[error("taught path: {0}")]
    Path(String),
    #[error("{keys} key images and {maps} leg maps: a route needs two key images or more and one map between each two")]
    Shape { keys: usize, maps: usize },
    #[error("key image {0}: its pose is not finite")]
    KeyPose(usize),
    #[error(transparent)]
    Param(#[from] crate::param::ParamError),
}

/// What a route gives the robot: the key images' odometry poses (the route's frame), the
/// taught path, and the map of each leg (leg k between key images k and k + 1).
#[derive(Debug, Clone, PartialEq)]
pub struct RouteGeometry {
    pub keys: Vec<Pose2>,
    pub path: TaughtPath,
    pub maps: Vec<LegMap>,
}

impl RouteGeometry {
    pub fn new(keys: Vec<Pose2>, path: TaughtPath, maps: Vec<LegMap>) -> Result<Self, RouteError> {
        if keys.len() < 2 || maps.len() + 1 != keys.len() {
            return Err(RouteError::Shape {
                keys: keys.len(),
                maps: maps.len(),
            });
        }
        if let Some(k) = keys.iter().position(|p| !p.is_finite()) {
            return Err(RouteError::KeyPose(k));
        }
        Ok(Self { keys, path, maps })
    }

    /// Each key image's distance along the taught path, metres.
    pub fn key_distances(&self) -> Vec<f64> {
        let mut near = 0.0;
        self.keys
            .iter()
            .map(|k| {
                near = self.path.locate(k, near, 5.0).s;
                near
            })
            .collect()
    }
}
