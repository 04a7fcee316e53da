//! Starts for a study of joining (docs/teach-repeat.md, "Studies"): anywhere within a radius
//! of the taught path, at any heading, clear of walls and boxes — issue #37's "20 starts
//! within 1 m of the route, any heading".

use crate::World;
use omniservo::route::TaughtPath;
use omniservo::Pose2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One drawn start and the arc length of the taught point it was drawn about, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearStart {
    pub pose: Pose2,
    pub along_m: f64,
}

/// How starts are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearStarts {
    /// Largest distance from the taught point, m (uniform over the disc).
    pub radius_m: f64,
    /// Free space kept to walls and boxes, m.
    pub clearance_m: f64,
    /// No start this close to the route's end, m: a start there has nothing left to repeat.
    pub end_margin_m: f64,
}

impl Default for NearStarts {
    fn default() -> Self {
        Self {
            radius_m: 1.0,
            clearance_m: 0.3,
            end_margin_m: 5.0,
        }
    }
}

/// Why no starts could be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NearStartError {
    #[error("the taught path is {length:.1} m: no start can be drawn {margin} m before its end")]
    TooShort { length: f64, margin: f64 },
    #[error("only {found} of {wanted} starts clear of walls and boxes in {tries} draws")]
    Crowded {
        found: usize,
        wanted: usize,
        tries: usize,
    },
}

/// Draws `n` starts about `path` in `world` with a fixed `seed` (the same starts every time):
/// the taught point uniform in arc length, the offset uniform over the disc, the heading
/// uniform; a draw that is not free is drawn again.
pub fn near_starts(
    path: &TaughtPath,
    world: &World,
    n: usize,
    how: NearStarts,
    seed: u64,
) -> Result<Vec<NearStart>, NearStartError> {
    let span = path.length() - how.end_margin_m;
    if span.is_nan() || span <= 0.0 {
        return Err(NearStartError::TooShort {
            length: path.length(),
            margin: how.end_margin_m,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tries = 1000 * n.max(1);
    let mut out = Vec::with_capacity(n);
    for _ in 0..tries {
        if out.len() == n {
            break;
        }
        let along = rng.random_range(0.0..span);
        let on = path.poses()[path.index_at(along)];
        let r = how.radius_m * rng.random::<f64>().sqrt();
        let a = rng.random_range(0.0..std::f64::consts::TAU);
        let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let (x, y) = (on.x + r * a.cos(), on.y + r * a.sin());
        if world.room.is_free(x, y, how.clearance_m) {
            out.push(NearStart {
                pose: Pose2::new(x, y, heading),
                along_m: path.s(path.index_at(along)),
            });
        }
    }
    if out.len() < n {
        return Err(NearStartError::Crowded {
            found: out.len(),
            wanted: n,
            tries,
        });
    }
    Ok(out)
}
