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
fn floor(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from((t as f64) > x)
}

/// Side of the fine texture cells, metres; the coarse cells are four of them.
const CELL: f64 = 0.4;

/// Gray level in [0, 1] of a surface point and its 0.4 m texture cell (points in equal cells
/// have equal gray): each cell a random gray (corners everywhere, for trackers), modulated
/// by 1.6 m cells so that no two patches look alike.
pub fn shade(h: &Hit) -> (f64, u64) {
    let (a, b) = h.uv;
    let (i, j) = (floor(a / CELL), floor(b / CELL));
    let s = u64::from(h.surface);
    let fine = hash(s, i, j);
    let coarse = hash(s + 1000, i.div_euclid(4), j.div_euclid(4));
    let cell = (s << 48) ^ ((i as u64 & 0xFF_FFFF) << 24) ^ (j as u64 & 0xFF_FFFF);
    (0.1 + 0.8 * (0.7 * fine + 0.3 * coarse), cell)
}

/// Gray level in [0, 1] of a surface point (see `shade`).
pub fn texture(h: &Hit) -> f64 {
    shade(h).0
}
