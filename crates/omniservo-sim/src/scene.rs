//! The reference room (docs/method.md, "The reference room"): its extents, and the feature
//! points drawn on its walls.

use nalgebra::Point3;
use rand::Rng;

/// The reference room (docs/method.md): features on the four walls of a rectangle, at heights
/// above the floor drawn uniformly.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Room {
    /// Wall extents in the target frame, metres.
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
    /// Feature heights above the floor, metres.
    pub z_min: f64,
    pub z_max: f64,
}

impl Default for Room {
    fn default() -> Self {
        Self {
            x_min: -12.0,
            x_max: 12.0,
            y_min: -22.0,
            y_max: 8.0,
            z_min: 0.3,
            z_max: 3.5,
        }
    }
}

impl Room {
    /// Whether (x, y) lies on the floor of the room, walls included: a robot outside has left.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (self.x_min..=self.x_max).contains(&x) && (self.y_min..=self.y_max).contains(&y)
    }

    /// Name of the first invalid extent, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        let all = [
            self.x_min, self.x_max, self.y_min, self.y_max, self.z_min, self.z_max,
        ];
        if !all.iter().all(|v| v.is_finite()) {
            return Err("room extents must be finite");
        }
        if self.x_min >= self.x_max || self.y_min >= self.y_max || self.z_min > self.z_max {
            return Err("room extents must satisfy min < max");
        }
        Ok(())
    }
}

/// Where the feature points of a points run lie (rendered images keep the room's textured
/// walls): the peers' conditions — a homography needs a plane, epipoles none (docs/peers.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SceneKind {
    /// On the room's four walls (the reference room; a quarter of the points on each plane).
    #[default]
    Walls,
    /// All on the far wall, ahead of the target (a planar scene).
    Wall,
    /// Anywhere over the room's floor plan, none within 1.5 m of the target: no dominant
    /// plane.
    Scattered,
}

impl SceneKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Walls => "walls",
            Self::Wall => "wall",
            Self::Scattered => "scattered",
        }
    }
}

/// Scattered points keep this far from the target position, metres: a point the robot
/// drives through has a bearing that swings at will.
const SCATTER_CLEARANCE_M: f64 = 1.5;

/// 3D feature points in the target frame (z above the floor), metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub points: Vec<Point3<f64>>,
}

impl Scene {
    /// `n` points of the `kind` in `room`.
    pub fn of_kind<R: Rng>(kind: SceneKind, room: &Room, n: usize, rng: &mut R) -> Self {
        match kind {
            SceneKind::Walls => Self::on_walls(room, n, rng),
            SceneKind::Wall => Self::on_far_wall(room, n, rng),
            SceneKind::Scattered => Self::scattered(room, n, rng),
        }
    }

    /// `n` points on the far wall (y = y_max), uniform along it and in height.
    pub fn on_far_wall<R: Rng>(room: &Room, n: usize, rng: &mut R) -> Self {
        let points = (0..n)
            .map(|_| {
                let x = room.x_min + (room.x_max - room.x_min) * rng.random::<f64>();
                let z = room.z_min + (room.z_max - room.z_min) * rng.random::<f64>();
                Point3::new(x, room.y_max, z)
            })
            .collect();
        Self { points }
    }

    /// `n` points uniform over the floor plan and in height, none within
    /// `SCATTER_CLEARANCE_M` (1.5 m) of the target position.
    pub fn scattered<R: Rng>(room: &Room, n: usize, rng: &mut R) -> Self {
        let mut points = Vec::with_capacity(n);
        while points.len() < n {
            let x = room.x_min + (room.x_max - room.x_min) * rng.random::<f64>();
            let y = room.y_min + (room.y_max - room.y_min) * rng.random::<f64>();
            let z = room.z_min + (room.z_max - room.z_min) * rng.random::<f64>();
            if x.hypot(y) >= SCATTER_CLEARANCE_M {
                points.push(Point3::new(x, y, z));
            }
        }
        Self { points }
    }

    /// `n` points on the room's walls: a wall chosen uniformly, then a position along it.
    pub fn on_walls<R: Rng>(room: &Room, n: usize, rng: &mut R) -> Self {
        let points = (0..n)
            .map(|_| {
                let along = rng.random::<f64>();
                let z = room.z_min + (room.z_max - room.z_min) * rng.random::<f64>();
                let lerp = |a: f64, b: f64| a + (b - a) * along;
                let (x, y) = match rng.random_range(0..4) {
                    0 => (lerp(room.x_min, room.x_max), room.y_min),
                    1 => (lerp(room.x_min, room.x_max), room.y_max),
                    2 => (room.x_min, lerp(room.y_min, room.y_max)),
                    _ => (room.x_max, lerp(room.y_min, room.y_max)),
                };
                Point3::new(x, y, z)
            })
            .collect();
        Self { points }
    }
}
