//! No silent arrival: when a law declares the target reached, the current view must be the
//! target image — the features where the target image saw them. A belief gone wrong (the
//! tensor's wrong root, docs/robust-law.md "Known limits") ends metres away with the law sure
//! of itself; the view there is not the target's, and the fail-safe stops the robot saying so.

use crate::bearing::BearingTriplet;
use crate::geometry::wrap_angle;

/// The median of |θ_current − θ_target| over the triplets, radians (robust to wrong matches
/// below half), or `None` without triplets.
pub fn view_mismatch(triplets: &[BearingTriplet]) -> Option<f64> {
    let mut d = differences(triplets, f64::abs);
    if d.is_empty() {
        return None;
    }
    let mid = d.len() / 2;
    let (_, m, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
}

/// A wrong match's bearing difference lands anywhere on the circle; a view a few metres from
/// the target differs from it by tens of degrees at most. [`view_spread`] leaves out the
/// differences past this (radians, 30°).
const SPREAD_TRIM: f64 = 0.52;

/// [`view_mismatch`] or, if larger, half the interquartile range of the signed differences
/// within 30° (`SPREAD_TRIM`), radians: a heading error shifts every bearing by itself, a
/// position error near and far features differently. The median alone passes a robot 2.1 m
/// to the side and turned 4.8°, where the turn cancels the shift for half the features of
/// the room (seed 8059 of the 1 px noise study: median 0.63°, half-range 4.3°). Without the
/// trim, 30 % of wrong matches falling unevenly on the two sides spread the differences of
/// a right arrival past 1° in one run in a hundred.
pub fn view_spread(triplets: &[BearingTriplet]) -> Option<f64> {
    let median = view_mismatch(triplets)?;
    let mut d = differences(triplets, |x| x);
    d.retain(|x| x.abs() < SPREAD_TRIM);
    if d.is_empty() {
        return Some(median);
    }
    d.sort_unstable_by(f64::total_cmp);
    let at = |q: f64| d[((d.len() - 1) as f64 * q).round() as usize];
    Some(median.max(0.5 * (at(0.75) - at(0.25))))
}

fn differences(triplets: &[BearingTriplet], f: impl Fn(f64) -> f64) -> Vec<f64> {
    triplets
        .iter()
        .map(|t| f(wrap_angle(t.current.radians() - t.target.radians())))
        .filter(|x| x.is_finite())
        .collect()
}

/// An arrival the view does not support: how far the view is from the target image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FalseArrival {
    pub mismatch_deg: f64,
    pub correspondences: usize,
    pub limit_deg: f64,
}

impl std::fmt::Display for FalseArrival {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "arrived by belief, but the view is not the target image: bearing difference \
             {:.2}° over {} correspondences (limit {}°)",
            self.mismatch_deg, self.correspondences, self.limit_deg
        )
    }
}

/// Why an arrival is not believed, if it is not: `mismatch` (radians, over `n`
/// correspondences) past `limit_deg`.
pub fn false_arrival(mismatch: Option<f64>, n: usize, limit_deg: f64) -> Option<FalseArrival> {
    let mismatch_deg = mismatch?.to_degrees();
    (mismatch_deg > limit_deg).then_some(FalseArrival {
        mismatch_deg,
        correspondences: n,
        limit_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose2;
    use nalgebra::Point2;

    fn views(at: Pose2) -> Vec<BearingTriplet> {
        (0..40)
            .map(|k| {
                let a = k as f64 * 2.4;
                let p = Point2::new(8.0 * a.cos(), 8.0 * a.sin());
                BearingTriplet::of_point(&Pose2::from_degrees(3.0, -4.0, 10.0), &at, &p)
            })
            .collect()
    }

    #[test]
    fn the_target_itself_matches_and_a_pose_away_does_not() {
        assert!(view_mismatch(&views(Pose2::ORIGIN)).unwrap() < 1e-12);
        // A heading error alone shifts every bearing by itself.
        let turned = view_mismatch(&views(Pose2::from_degrees(0.0, 0.0, 2.0))).unwrap();
        assert!((turned.to_degrees() - 2.0).abs() < 1e-9, "{turned}");
        // 1 m off, features 8 m away: degrees.
        let off = view_mismatch(&views(Pose2::from_degrees(1.0, 0.0, 0.0))).unwrap();
        assert!(off.to_degrees() > 2.0, "{}", off.to_degrees());
        assert_eq!(view_mismatch(&[]), None);
    }

    /// Seed 8059's end: 2.1 m to the side of the target, turned 4.8°, in the simulator's
    /// room (features on walls 8–22 m away): the turn hides the shift from the median.
    #[test]
    fn a_shift_that_a_turn_hides_from_the_median_shows_in_the_spread() {
        let walls: Vec<Point2<f64>> = (0..40)
            .flat_map(|k| {
                let a = k as f64 / 40.0;
                [
                    Point2::new(-12.0 + 24.0 * a, -22.0),
                    Point2::new(-12.0 + 24.0 * a, 8.0),
                    Point2::new(-12.0, -22.0 + 30.0 * a),
                    Point2::new(12.0, -22.0 + 30.0 * a),
                ]
            })
            .collect();
        let seen_from = |at: Pose2| -> Vec<BearingTriplet> {
            walls
                .iter()
                .map(|p| BearingTriplet::of_point(&Pose2::ORIGIN, &at, p))
                .collect()
        };
        let triplets = seen_from(Pose2::from_degrees(-2.11, -0.195, 4.83));
        assert!(view_mismatch(&triplets).unwrap().to_degrees() < 1.0);
        let spread = view_spread(&triplets).unwrap().to_degrees();
        assert!(spread > 3.0, "{spread}");
        // 10 cm off and 0.2° turned, the tail of the noise studies' arrivals: believed.
        let near = seen_from(Pose2::from_degrees(0.07, -0.07, 0.2));
        assert!(view_spread(&near).unwrap().to_degrees() < 0.5);
    }

    /// Wrong matches anywhere on the circle, all on one side, are left out of the spread.
    #[test]
    fn wrong_matches_on_one_side_do_not_spread_a_right_arrival() {
        let mut t = views(Pose2::ORIGIN);
        for (k, tr) in t.iter_mut().step_by(3).enumerate() {
            tr.current = tr.current.turned(0.6 + 0.15 * k as f64);
        }
        assert!(view_spread(&t).unwrap() < 1e-12);
    }

    #[test]
    fn wrong_matches_below_half_do_not_move_it_far() {
        let mut t = views(Pose2::ORIGIN);
        for tr in t.iter_mut().step_by(3) {
            tr.current = tr.current.turned(1.0);
        }
        assert!(view_mismatch(&t).unwrap() < 1e-12);
    }
}
