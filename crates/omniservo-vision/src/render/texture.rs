use super::room::Hit;

/// A hash of integers to [0, 1) (SplitMix64 finalizer).
fn hash(a: u64, b: i64, c: i64) -> f64 {
    let mut z = a
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((b as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9))
        .wrapping_add((c as u64).wrapping_mul(0x94D0_49BB_1331_11EB));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// ⌊x⌋ without a libm call (baseline x86-64 has no rounding instruction); |x| < 2⁶³.
/// Beyond, the cast saturates and the result wraps, as the AVX2 lanes compute it (and as a
/// release build always did: a debug build's overflow check fired on a ray at 1e-300).
pub(crate) fn floor(x: f64) -> i64 {
    let t = x as i64;
    t.wrapping_sub(i64::from((t as f64) > x))
}

/// Side of the fine texture cells, metres; the coarse cells are four of them.
pub(crate) const CELL: f64 = 0.4;

/// Gray level in [0, 1] of a surface point and its 0.4 m texture cell (points in equal cells
/// have equal gray): each cell a random gray (corners everywhere, for trackers), modulated
/// by 1.6 m cells so that no two patches look alike.
pub fn shade(h: &Hit) -> (f64, u64) {
    let (i, j, cell) = cell_at(h.surface, h.uv);
    (gray(h.seed, h.surface, i, j), cell)
}

/// The texture cell of the point at `uv` on `surface`: its indices and its key.
pub(crate) fn cell_at(surface: u32, uv: (f64, f64)) -> (i64, i64, u64) {
    cell_in_cells(surface, in_cells(uv))
}

/// Surface coordinates in units of texture cells.
pub(crate) fn in_cells((a, b): (f64, f64)) -> (f64, f64) {
    (a / CELL, b / CELL)
}

/// [`cell_at`] of coordinates already in cells ([`in_cells`]).
pub(crate) fn cell_in_cells(surface: u32, (a, b): (f64, f64)) -> (i64, i64, u64) {
    cell(surface, (floor(a), floor(b)))
}

/// Texture cell (i, j) of `surface`: its indices and its key.
pub(crate) fn cell(surface: u32, (i, j): (i64, i64)) -> (i64, i64, u64) {
    let key = (u64::from(surface) << 48) ^ ((i as u64 & 0xFF_FFFF) << 24) ^ (j as u64 & 0xFF_FFFF);
    (i, j, key)
}

/// The gray level of cell (i, j) of `surface` in the textures of `seed` (a world's
/// `texture_seed`; 0 is the reference room's).
pub(crate) fn gray(seed: u64, surface: u32, i: i64, j: i64) -> f64 {
    let s = u64::from(surface) ^ seed.wrapping_mul(0xD6E8_FEB8_6659_FD93);
    let fine = hash(s, i, j);
    let coarse = hash(s + 1000, i.div_euclid(4), j.div_euclid(4));
    0.1 + 0.8 * (0.7 * fine + 0.3 * coarse)
}

/// The grays of cells seen lately, direct-mapped by cell: neighbouring rays see the same few
/// cells, and a gray costs two hashes. Exactly [`gray`]'s values.
pub(crate) struct Grays {
    seed: u64,
    slots: [(u64, f64); GRAY_SLOTS],
}

const GRAY_SLOTS: usize = 64;

impl Grays {
    /// An empty cache of the textures of `seed` ([`gray`]).
    pub(crate) fn new(seed: u64) -> Self {
        Self {
            seed,
            slots: [(u64::MAX, 0.0); GRAY_SLOTS],
        }
    }

    /// The gray of cell (i, j, key) of `surface` ([`cell_in_cells`]).
    pub(crate) fn gray(&mut self, surface: u32, (i, j, key): (i64, i64, u64)) -> f64 {
        // Keys are injective in (surface, i, j) for any room; u64::MAX marks an empty slot.
        let index = (i as u64).wrapping_mul(3) ^ (j as u64).wrapping_mul(5) ^ u64::from(surface);
        let slot = &mut self.slots[index as usize % GRAY_SLOTS];
        if slot.0 == key && key != u64::MAX {
            return slot.1;
        }
        let g = gray(self.seed, surface, i, j);
        *slot = (key, g);
        g
    }

    /// [`shade`] of the point at `uv` on `surface`, through the cache.
    pub(crate) fn shade_at(&mut self, surface: u32, uv: (f64, f64)) -> (f64, u64) {
        let cell = cell_at(surface, uv);
        (self.gray(surface, cell), cell.2)
    }
}

/// The surface a texture cell of [`shade`] lies on.
pub(crate) fn surface(cell: u64) -> u32 {
    (cell >> 48) as u32
}

/// The box a surface belongs to (surfaces 6 + 6k + f), if it is a box's face.
pub(crate) fn box_of(surface: u32) -> Option<usize> {
    surface.checked_sub(6).map(|s| s as usize / 6)
}

/// Gray level in [0, 1] of a surface point (see `shade`).
pub fn texture(h: &Hit) -> f64 {
    shade(h).0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast floor is `f64::floor`: at halves, at integers and just beside them, near
    /// 2³⁰ and 2³¹, and far out.
    #[test]
    fn floor_is_the_floor() {
        let mut xs = vec![0.0, -0.0, 1e-300, -1e-300, 1.5e9, -1.5e9, 4e18, -4e18];
        for k in -40..=40 {
            let base = f64::from(k) * 0.5;
            xs.extend([
                base,
                base + 1e-12,
                base - 1e-12,
                base.next_up(),
                base.next_down(),
            ]);
        }
        for edge in [1_073_741_824.0f64, 2_147_483_648.0] {
            for x in [edge, -edge] {
                xs.extend([x, x - 0.5, x + 0.5, x.next_up(), x.next_down(), x - 1.0]);
            }
        }
        for x in xs {
            assert_eq!(floor(x), x.floor() as i64, "{x:e}");
        }
    }
}
