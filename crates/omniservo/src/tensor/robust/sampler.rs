/// SplitMix64 (Steele, Lea & Flood 2014): a tiny seeded generator, enough to draw sample
/// indices deterministically without giving the method crate a dependency.
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform index below `n` (Lemire's multiply-shift; bias < n / 2⁶⁴).
    fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next()) * n as u128) >> 64) as usize
    }

    /// Five distinct indices below `n` (n ≥ 5).
    pub fn sample5(&mut self, n: usize) -> [usize; 5] {
        self.sample::<5>(n)
    }

    /// `K` distinct indices below `n` (n ≥ K).
    pub fn sample<const K: usize>(&mut self, n: usize) -> [usize; K] {
        let mut s = [usize::MAX; K];
        let mut k = 0;
        while k < K {
            let i = self.below(n);
            if !s[..k].contains(&i) {
                s[k] = i;
                k += 1;
            }
        }
        s
    }
}
