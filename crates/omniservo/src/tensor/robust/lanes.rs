//! MSAC's scoring, four triplets at a time: the reduced rows of (2) and of its three
//! derivatives laid out lane-wise (structure of arrays), so that one model's Sampson
//! residuals are six vector multiply-adds per row across four triplets, and the division
//! is one vector division. Scoring is most of MSAC's time (every sampled model meets every
//! triplet until its cost passes the best). Written on `wide`'s lanes: no crate scores
//! trifocal models.

use super::residual::PreparedTriplet;
use wide::f64x4;

const LANES: usize = 4;

/// The triplets' reduced rows, [`LANES`] triplets per group (the last one padded with zero
/// rows, which `valid` leaves out).
pub(super) struct Lanes {
    /// groups[g][row][k]: element k of the row (f, ∂θ1, ∂θ2, ∂θ3) of triplets 4g … 4g + 3.
    groups: Vec<[[f64x4; 6]; 4]>,
    len: usize,
}

impl Lanes {
    pub(super) fn new(data: &[PreparedTriplet]) -> Self {
        let mut groups = vec![[[f64x4::ZERO; 6]; 4]; data.len().div_ceil(LANES)];
        for (i, d) in data.iter().enumerate() {
            let (group, lane) = (&mut groups[i / LANES], i % LANES);
            for (rows, reduced) in group.iter_mut().zip(d.reduced_rows()) {
                for (x, r) in rows.iter_mut().zip(reduced) {
                    x.as_mut_array()[lane] = *r;
                }
            }
        }
        Self {
            groups,
            len: data.len(),
        }
    }

    /// The lanes of group `g` that hold a triplet, as a bit mask.
    fn valid(&self, g: usize) -> u32 {
        let n = (self.len - g * LANES).min(LANES);
        (1 << n) - 1
    }

    /// MSAC's truncated cost min(r², `thr2`) of each lane of group `g` under the model of
    /// calibrated coordinates `s` (splatted), and which lanes are inliers (r² < `thr2`, or
    /// f = 0), as bits. Padded lanes cost 0 and are never inliers.
    #[inline(always)]
    fn truncated(&self, g: usize, s: &[f64x4; 6], thr2: f64x4) -> (f64x4, u32) {
        let dot = |row: &[f64x4; 6]| {
            (row[0] * s[0] + row[2] * s[2] + row[4] * s[4])
                + (row[1] * s[1] + row[3] * s[3] + row[5] * s[5])
        };
        let [r0, r1, r2, r3] = &self.groups[g];
        let f = dot(r0);
        let (g1, g2, g3) = (dot(r1), dot(r2), dot(r3));
        let (f2, g2) = (f * f, g1 * g1 + g2 * g2 + g3 * g3);
        let zero = f2.simd_eq(f64x4::ZERO);
        let inlier = f2.simd_lt(thr2 * g2) | zero;
        // 0/0 in a lane with f = 0 = g is replaced by 0 below.
        let r2 = zero.select(f64x4::ZERO, f2 / g2);
        let (mut cost, valid) = (inlier.select(r2, thr2), self.valid(g));
        if valid != (1 << LANES) - 1 {
            // Padded lanes cost nothing whatever the model (a NaN one included).
            let mut lanes = cost.to_array();
            lanes[valid.count_ones() as usize..].fill(0.0);
            cost = f64x4::from(lanes);
        }
        (cost, inlier.to_bitmask() & valid)
    }

    /// Σ min(r², thr²) over all triplets and the number of inliers, or (∞, _) as soon as the
    /// partial cost reaches `bound` (checked every four triplets).
    pub(super) fn score_below(&self, s: &[f64; 6], thr: f64, bound: f64) -> (f64, usize) {
        score_below(self, s, thr, bound)
    }

    /// The MSAC cost, and whether each triplet is an inlier into `inlier`.
    pub(super) fn classify(&self, s: &[f64; 6], thr: f64, inlier: &mut Vec<bool>) -> f64 {
        let (s, thr2) = (s.map(f64x4::splat), f64x4::splat(thr * thr));
        inlier.clear();
        let mut cost = 0.0;
        for g in 0..self.groups.len() {
            let (c, bits) = self.truncated(g, &s, thr2);
            cost += c.reduce_add();
            let n = (self.len - g * LANES).min(LANES);
            inlier.extend((0..n).map(|lane| bits & (1 << lane) != 0));
        }
        cost
    }

    /// The indices of the inliers, ascending.
    pub(super) fn inliers(&self, s: &[f64; 6], thr: f64) -> Vec<usize> {
        let (s, thr2) = (s.map(f64x4::splat), f64x4::splat(thr * thr));
        let mut out = Vec::with_capacity(self.len);
        for g in 0..self.groups.len() {
            let (_, bits) = self.truncated(g, &s, thr2);
            out.extend(
                (0..LANES)
                    .filter(|lane| bits & (1 << lane) != 0)
                    .map(|l| g * LANES + l),
            );
        }
        out
    }
}

/// [`Lanes::score_below`], compiled for AVX2 too and chosen at run time (the same arithmetic
/// lane by lane, so the same bits).
#[cfg_attr(
    not(omniservo_scalar),
    multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))
)]
fn score_below(lanes: &Lanes, s: &[f64; 6], thr: f64, bound: f64) -> (f64, usize) {
    let (s, thr2) = (s.map(f64x4::splat), f64x4::splat(thr * thr));
    let (mut cost, mut n) = (0.0, 0);
    for g in 0..lanes.groups.len() {
        if cost >= bound {
            return (f64::INFINITY, n);
        }
        let (c, bits) = lanes.truncated(g, &s, thr2);
        cost += c.reduce_add();
        n += bits.count_ones() as usize;
    }
    (cost, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::{Bearing, BearingTriplet};
    use crate::tensor::calibrated::expand;
    use crate::tensor::Tensor1D;

    fn data(n: usize, seed: u64) -> Vec<PreparedTriplet> {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU
        };
        (0..n)
            .map(|_| {
                let t = BearingTriplet::new(
                    Bearing::new(next()),
                    Bearing::new(next()),
                    Bearing::new(next()),
                );
                PreparedTriplet::new(&t)
            })
            .collect()
    }

    /// Every count of triplets (padded groups included): the lanes' costs, inlier flags and
    /// inlier lists are the scalar Sampson residual's, under calibrated models.
    #[test]
    fn lanes_score_as_the_scalar_residual() {
        for n in 1..14 {
            let d = data(n, n as u64);
            let lanes = Lanes::new(&d);
            let s = [0.3, -0.8, 0.1, 0.5, -0.2, 0.9];
            let t = Tensor1D(expand(&s));
            let r2: Vec<f64> = d.iter().map(|p| p.residual(&t).powi(2)).collect();
            // A threshold at the median, so both sides are met.
            let mut sorted = r2.clone();
            sorted.sort_by(f64::total_cmp);
            let thr = sorted[n / 2].sqrt() * 1.0001;
            let want: f64 = r2.iter().map(|r| r.min(thr * thr)).sum();
            let mut flags = Vec::new();
            let cost = lanes.classify(&s, thr, &mut flags);
            assert!((cost - want).abs() <= 1e-12 * want, "{n}: {cost} vs {want}");
            let want_flags: Vec<bool> = r2.iter().map(|&r| r < thr * thr).collect();
            assert_eq!(flags, want_flags, "{n}");
            let want_list: Vec<usize> = (0..n).filter(|&i| want_flags[i]).collect();
            assert_eq!(lanes.inliers(&s, thr), want_list, "{n}");
            let (c, count) = lanes.score_below(&s, thr, f64::INFINITY);
            assert_eq!((c, count), (cost, want_list.len()), "{n}");
            // Giving up once the cost passes a bound below it.
            if n > LANES {
                assert_eq!(lanes.score_below(&s, thr, 1e-30).0, f64::INFINITY);
            }
        }
    }

    /// The zero model meets f = 0 = ∂f everywhere: every triplet an inlier at cost 0, as the
    /// scalar residual says (0 for f = 0); a NaN model makes every triplet an outlier.
    #[test]
    fn zero_and_nan_models() {
        let d = data(6, 9);
        let lanes = Lanes::new(&d);
        let mut flags = Vec::new();
        assert_eq!(lanes.classify(&[0.0; 6], 0.01, &mut flags), 0.0);
        assert_eq!(flags, vec![true; 6]);
        let cost = lanes.classify(&[f64::NAN; 6], 0.01, &mut flags);
        assert_eq!(flags, vec![false; 6]);
        assert!((cost - 6.0 * 1e-4).abs() < 1e-18);
    }
}
