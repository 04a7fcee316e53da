//! A world bigger than one room, as a person writes it (a TOML world file, `worlds/*.toml`):
//! the outer walls' bounds, the ceiling, interior walls with their doors, boxes, and the
//! texture seed; built into the renderer's [`Room3`] (docs/worlds.md).

use super::room::{Room3, Slab};
use nalgebra::Point3;

/// The world file's version this build reads.
pub const WORLD_VERSION: u32 = 1;

/// Interior walls are built of pieces at most this long, metres: a piece's bounding sphere
/// is what lets the renderer skip it for the rays that cannot meet it (`Caster`).
const PIECE_M: f64 = 4.0;

/// The renderer tries at most this many boxes by cone (`Caster::boxes_in_cone`); a world
/// with more renders right, slowly — refused, so that nobody waits for it unknowingly.
pub const MAX_BOXES: usize = 64;

/// A world file's contents.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct WorldSpec {
    pub version: u32,
    /// Shown in reports.
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: String,
    /// The outer walls: x and y ranges, metres.
    pub bounds: Bounds,
    /// The ceiling above the floor, metres.
    pub height: f64,
    #[cfg_attr(feature = "serde", serde(default))]
    pub texture_seed: u64,
    #[cfg_attr(feature = "serde", serde(default))]
    pub walls: Vec<Wall>,
    #[cfg_attr(feature = "serde", serde(default))]
    pub boxes: Vec<BoxSpec>,
}

/// The outer walls' x and y ranges, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Bounds {
    pub x: [f64; 2],
    pub y: [f64; 2],
}

/// An interior wall from floor to ceiling, along x or along y, with doors (gaps).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Wall {
    /// Its axis's two ends, metres: equal x (a wall along y) or equal y (along x).
    pub from: [f64; 2],
    pub to: [f64; 2],
    #[cfg_attr(feature = "serde", serde(default = "Wall::default_thickness"))]
    pub thickness: f64,
    #[cfg_attr(feature = "serde", serde(default))]
    pub doors: Vec<Door>,
}

/// A gap in a wall: its centre's distance from the wall's `from` end, and its width, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Door {
    pub at: f64,
    pub width: f64,
}

/// An axis-aligned box: two opposite corners, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct BoxSpec {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// Why a world file describes no world; each names the entry.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    #[error("version {0}: this build reads world files of version {WORLD_VERSION}")]
    Version(u32),
    #[error("{what}: {reason}")]
    Bad { what: String, reason: &'static str },
    #[error("{0} boxes and wall pieces: at most {MAX_BOXES}")]
    TooManyBoxes(usize),
}

impl Wall {
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    fn default_thickness() -> f64 {
        0.15
    }

    /// Its axis (0: along x, 1: along y) and its pieces' slabs, doors left out.
    fn slabs(&self, height: f64, index: usize) -> Result<Vec<Slab>, WorldError> {
        let bad = |reason| WorldError::Bad {
            what: format!("walls[{index}]"),
            reason,
        };
        let axis = match (self.from[0] == self.to[0], self.from[1] == self.to[1]) {
            (false, true) => 0,
            (true, false) => 1,
            _ => return Err(bad("must run along x or along y, with two distinct ends")),
        };
        let finite = self.from.iter().chain(&self.to).all(|v| v.is_finite());
        if !(finite && self.thickness > 0.0 && self.thickness < 2.0) {
            return Err(bad("needs finite ends and a thickness in (0, 2) m"));
        }
        let (a, b) = (
            self.from[axis].min(self.to[axis]),
            self.from[axis].max(self.to[axis]),
        );
        let across = self.from[1 - axis];
        let mut solid = vec![(a, b)];
        for door in &self.doors {
            let centre = self.from[axis] + door.at * (self.to[axis] - self.from[axis]).signum();
            let (lo, hi) = (centre - door.width / 2.0, centre + door.width / 2.0);
            let inside = door.width > 0.0 && lo > a && hi < b;
            if !inside {
                return Err(bad("a door must have a width > 0 and lie inside the wall"));
            }
            solid = solid
                .into_iter()
                .flat_map(|(s, e)| [(s, e.min(lo)), (s.max(hi), e)])
                .filter(|(s, e)| e - s > 1e-9)
                .collect();
        }
        let half = self.thickness / 2.0;
        let mut out = Vec::new();
        for (s, e) in solid {
            let pieces = ((e - s) / PIECE_M).ceil().max(1.0) as usize;
            for k in 0..pieces {
                let (p0, p1) = (
                    s + (e - s) * k as f64 / pieces as f64,
                    s + (e - s) * (k + 1) as f64 / pieces as f64,
                );
                let mut min = [0.0, 0.0, 0.0];
                let mut max = [0.0, 0.0, height];
                (min[axis], max[axis]) = (p0, p1);
                (min[1 - axis], max[1 - axis]) = (across - half, across + half);
                out.push(slab(min, max));
            }
        }
        Ok(out)
    }
}

fn slab(min: [f64; 3], max: [f64; 3]) -> Slab {
    Slab {
        min: Point3::from(min),
        max: Point3::from(max),
    }
}

impl WorldSpec {
    /// The reference room (`Room3::default()`) as a world file gives it.
    pub fn reference() -> Self {
        let room = Room3::default();
        Self {
            version: WORLD_VERSION,
            name: "reference room".into(),
            bounds: Bounds {
                x: [room.x.0, room.x.1],
                y: [room.y.0, room.y.1],
            },
            height: room.height,
            texture_seed: room.texture_seed,
            walls: Vec::new(),
            boxes: room
                .boxes
                .iter()
                .map(|s| BoxSpec {
                    min: s.min.into(),
                    max: s.max.into(),
                })
                .collect(),
        }
    }

    /// The renderer's room: the walls' pieces, then the boxes in the file's order. Each
    /// surface's texture follows its index, so a box added at the end, or one moved, leaves
    /// every other surface's texture as it was (a world changed since teaching).
    pub fn room(&self) -> Result<Room3, WorldError> {
        if self.version != WORLD_VERSION {
            return Err(WorldError::Version(self.version));
        }
        let bad = |what: &str, reason| WorldError::Bad {
            what: what.into(),
            reason,
        };
        let range = |r: [f64; 2]| r[0].is_finite() && r[1].is_finite() && r[1] - r[0] > 0.5;
        if !range(self.bounds.x) || !range(self.bounds.y) {
            return Err(bad(
                "bounds",
                "x and y must be finite, increasing, > 0.5 m apart",
            ));
        }
        if !(self.height > 0.5 && self.height < 50.0) {
            return Err(bad("height", "must be in (0.5, 50) m"));
        }
        let mut boxes = Vec::new();
        for (k, w) in self.walls.iter().enumerate() {
            boxes.extend(w.slabs(self.height, k)?);
        }
        for (k, b) in self.boxes.iter().enumerate() {
            let ok = (0..3).all(|i| b.min[i].is_finite() && b.max[i].is_finite())
                && (0..3).all(|i| b.max[i] > b.min[i]);
            if !ok {
                return Err(bad(
                    &format!("boxes[{k}]"),
                    "needs finite min < max on every axis",
                ));
            }
            boxes.push(slab(b.min, b.max));
        }
        if boxes.len() > MAX_BOXES {
            return Err(WorldError::TooManyBoxes(boxes.len()));
        }
        Ok(Room3 {
            x: (self.bounds.x[0], self.bounds.x[1]),
            y: (self.bounds.y[0], self.bounds.y[1]),
            height: self.height,
            boxes,
            texture_seed: self.texture_seed,
        })
    }
}

impl Room3 {
    /// Whether a disc of `radius` on the floor at (x, y) is clear of the walls and boxes.
    pub fn is_free(&self, x: f64, y: f64, radius: f64) -> bool {
        let inside = x - radius > self.x.0
            && x + radius < self.x.1
            && y - radius > self.y.0
            && y + radius < self.y.1;
        inside
            && self.boxes.iter().all(|b| {
                let dx = (b.min.x - x).max(x - b.max.x).max(0.0);
                let dy = (b.min.y - y).max(y - b.max.y).max(0.0);
                b.min.z > 0.3 || dx * dx + dy * dy > radius * radius
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_world_is_the_reference_room() {
        assert_eq!(WorldSpec::reference().room().unwrap(), Room3::default());
    }

    /// The reference room with a wall across it at y = 0 and a 1 m door `at` from its end.
    fn across_with_door(at: f64) -> WorldSpec {
        let mut w = WorldSpec::reference();
        w.walls.push(Wall {
            from: [-12.0, 0.0],
            to: [12.0, 0.0],
            thickness: 0.2,
            doors: vec![Door { at, width: 1.0 }],
        });
        w
    }

    #[test]
    fn a_door_leaves_a_gap_and_long_walls_come_in_pieces() {
        let room = across_with_door(12.0).room().unwrap();
        let pieces = &room.boxes[..6];
        // 11.5 m each side of the door: three pieces each.
        assert_eq!(pieces.len(), 6);
        assert!(room.is_free(0.0, 0.0, 0.3), "the door is open");
        assert!(!room.is_free(3.0, 0.0, 0.3), "the wall is not");
        assert!(pieces.iter().all(|p| p.max.x - p.min.x <= PIECE_M + 1e-9));
        let total: f64 = pieces.iter().map(|p| p.max.x - p.min.x).sum();
        assert!((total - 23.0).abs() < 1e-9);
    }

    #[test]
    fn bad_entries_are_named() {
        let mut w = WorldSpec::reference();
        w.walls.push(Wall {
            from: [0.0, 0.0],
            to: [3.0, 3.0],
            thickness: 0.2,
            doors: vec![],
        });
        assert!(w.room().unwrap_err().to_string().starts_with("walls[0]"));
        let mut w = WorldSpec::reference();
        w.boxes[2].max[2] = f64::NAN;
        assert!(w.room().unwrap_err().to_string().starts_with("boxes[2]"));
        let mut w = WorldSpec::reference();
        w.version = 7;
        assert_eq!(w.room().unwrap_err(), WorldError::Version(7));
        assert!(
            across_with_door(30.0).room().is_err(),
            "a door outside its wall"
        );
    }
}
