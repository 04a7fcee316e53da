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

/// Gray level in [0, 1] of a surface point: cells of 0.4 m with a random gray each (corners
/// everywhere, for trackers), modulated by 1.6 m cells so that no two patches look alike.
pub fn texture(h: &Hit) -> f64 {
    let (a, b) = h.uv;
    let s = u64::from(h.surface);
    let fine = hash(s, (a / 0.4).floor() as i64, (b / 0.4).floor() as i64);
    let coarse = hash(s + 1000, (a / 1.6).floor() as i64, (b / 1.6).floor() as i64);
    0.1 + 0.8 * (0.7 * fine + 0.3 * coarse)
}
