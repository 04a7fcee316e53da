//! No silent arrival: when a law declares the target reached, the current view must be the
//! target image — the features where the target image saw them. A belief gone wrong (the
//! tensor's wrong root, docs/robust-law.md "Known limits") ends metres away with the law sure
//! of itself; the view there is not the target's, and the fail-safe stops the robot saying so.

use crate::bearing::BearingTriplet;
use crate::geometry::wrap_angle;

/// The median of |θ_current − θ_target| over the triplets, radians (robust to wrong matches
/// below half), or `None` without triplets.
pub fn view_mismatch(triplets: &[BearingTriplet]) -> Option<f64> {
    let mut d: Vec<f64> = triplets
        .iter()
        .map(|t| wrap_angle(t.current.radians() - t.target.radians()).abs())
        .filter(|x| x.is_finite())
        .collect();
    if d.is_empty() {
        return None;
    }
    let mid = d.len() / 2;
    let (_, m, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::Bearing;
    use crate::geometry::Pose2;
    use nalgebra::Point2;

    fn views(at: Pose2) -> Vec<BearingTriplet> {
        (0..40)
            .map(|k| {
                let a = k as f64 * 2.4;
                let p = Point2::new(8.0 * a.cos(), 8.0 * a.sin());
                let b = |c: &Pose2| Bearing::of_point(c, &p);
                BearingTriplet::new(
                    b(&Pose2::from_degrees(3.0, -4.0, 10.0)),
                    b(&at),
                    b(&Pose2::ORIGIN),
                )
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

    #[test]
    fn wrong_matches_below_half_do_not_move_it_far() {
        let mut t = views(Pose2::ORIGIN);
        for tr in t.iter_mut().step_by(3) {
            tr.current = tr.current.turned(1.0);
        }
        assert!(view_mismatch(&t).unwrap() < 1e-12);
    }
}
