//! The localizer's map: the features' depths along their target rays, from a bundle
//! adjustment over the initial view and keyframes of the current view (see
//! [`crate::bearing::Bundle`]), refreshed as the robot moves.

use crate::bearing::{
    bearing_residual, ray_direction, triangulate, Bearing, BearingTriplet, Bundle, View,
};
use crate::geometry::Pose2;
use rustc_hash::FxHashMap;

/// A correspondence's identity: its initial and target bearings, frozen for its whole life.
pub(super) type Key = ([u64; 2], [u64; 2]);

pub(super) fn key(t: &BearingTriplet) -> Key {
    (t.initial.to_bits(), t.target.to_bits())
}

/// Keyframes at least this far apart (units of the initial distance) …
const KEYFRAME_SPACING: f64 = 0.05;
/// … and at most this many (older ones are thinned to every other).
const MAX_KEYFRAMES: usize = 16;

/// The first adjustment waits for this many keyframes spanning this far (units): two
/// views a few centimetres apart pull the map anywhere.
const MIN_KEYFRAMES: usize = 3;
const MIN_SPAN: f64 = 0.15;

/// An adjusted point contradicts its initial bearing past this many median initial-view
/// residuals, and past this many radians (about ten pixels).
const CONTRADICTION: (f64, f64) = (8.0, 0.03);

/// Largest change of any pose (units + radians) an adjustment may make …
const MAX_JUMP: f64 = 0.3;
/// … unless it brings the median residual below this fraction of the believed poses' one.
const JUMP_EVIDENCE: f64 = 0.7;

#[derive(Debug, Clone)]
pub(super) struct Map {
    slots: FxHashMap<Key, usize>,
    initial_bearings: Vec<Bearing>,
    targets: Vec<Bearing>,
    /// The target rays' unit directions, per slot.
    rays: Vec<nalgebra::Vector2<f64>>,
    keyframes: Vec<View>,
    /// The last adjustment's initial pose and depths.
    solved: Option<(Pose2, Vec<f64>)>,
    /// Whether the last adjustment moved a pose past [`MAX_JUMP`] (see [`Map::jumped`]).
    jumped: bool,
    /// Per slot, whether the adjusted point contradicts its initial bearing (see
    /// [`Map::contradicts`]).
    contradicted: Vec<bool>,
}

impl Map {
    /// A map of the correspondences of the first frame.
    pub(super) fn new(triplets: &[BearingTriplet]) -> Self {
        let mut slots = FxHashMap::default();
        let (mut initial_bearings, mut targets) = (Vec::new(), Vec::new());
        for t in triplets {
            if slots.insert(key(t), targets.len()).is_none() {
                initial_bearings.push(t.initial);
                targets.push(t.target);
            }
        }
        let rays = targets
            .iter()
            .map(|b| ray_direction(&Pose2::ORIGIN, *b))
            .collect();
        Self {
            slots,
            initial_bearings,
            targets,
            rays,
            keyframes: Vec::new(),
            solved: None,
            contradicted: Vec::new(),
            jumped: false,
        }
    }

    /// The latest keyframe's adjusted pose if the last adjustment moved the poses past
    /// [`MAX_JUMP`]: the belief must move with them, or the frames after would be refused.
    pub(super) fn jumped(&self) -> Option<Pose2> {
        self.jumped
            .then(|| self.keyframes.last().map(|k| k.pose))
            .flatten()
    }

    /// The adjusted initial pose, once there is one.
    pub(super) fn initial(&self) -> Option<Pose2> {
        self.solved.as_ref().map(|s| s.0)
    }

    /// Whether the adjusted point of a slot is seen from the adjusted initial pose far from its
    /// initial bearing: the keyframes put the point where the initial image does not, so the
    /// correspondence is wrong (a random initial or target match) however small its current
    /// residuals.
    pub(super) fn contradicts(&self, slot: usize) -> bool {
        self.contradicted.get(slot).copied().unwrap_or(false)
    }

    /// Where a correspondence is kept, if it is.
    pub(super) fn slot(&self, key: &Key) -> Option<usize> {
        self.slots.get(key).copied()
    }

    /// The point at a slot, at its adjusted depth along its target ray (none yet, or a
    /// depth that is not positive: none).
    pub(super) fn point_at(&self, slot: usize) -> Option<nalgebra::Point2<f64>> {
        let (_, depths) = self.solved.as_ref()?;
        let d = *depths.get(slot)?;
        (d > 0.0).then(|| nalgebra::Point2::from(self.rays[slot] * d))
    }

    /// Adds the current view as a keyframe if the robot has moved far enough since the last
    /// one; `true` if it did.
    pub(super) fn offer(&mut self, pose: &Pose2, triplets: &[BearingTriplet]) -> bool {
        let far = self
            .keyframes
            .last()
            .is_none_or(|k| (k.pose.position() - pose.position()).norm() >= KEYFRAME_SPACING);
        if !far {
            return false;
        }
        // Correspondences first seen (or first trusted) now join the map: the first frame's
        // robust estimate may have rejected good ones on a short baseline.
        for t in triplets {
            if !self.slots.contains_key(&key(t)) {
                self.join(t);
            }
        }
        let mut bearings = vec![None; self.targets.len()];
        for t in triplets {
            if let Some(&s) = self.slots.get(&key(t)) {
                bearings[s] = Some(t.current);
            }
        }
        self.keyframes.push(View {
            pose: *pose,
            bearings,
        });
        if self.keyframes.len() > MAX_KEYFRAMES {
            let last = self.keyframes.pop();
            self.keyframes = self.keyframes.iter().step_by(2).cloned().collect();
            self.keyframes.extend(last);
        }
        true
    }

    fn join(&mut self, t: &BearingTriplet) {
        self.slots.insert(key(t), self.targets.len());
        self.initial_bearings.push(t.initial);
        self.targets.push(t.target);
        self.rays.push(ray_direction(&Pose2::ORIGIN, t.target));
        for k in &mut self.keyframes {
            k.bearings.push(None);
        }
        if let Some((initial, depths)) = &mut self.solved {
            let d = triangulate((&Pose2::ORIGIN, t.target), (initial, t.initial))
                .filter(|p| p.depths[0] > 0.0 && p.depths[1] > 0.0)
                .map_or(f64::NAN, |p| p.depths[0]);
            depths.push(d);
        }
    }

    /// Bundle-adjusts the initial pose, the keyframes and the depths from `initial` (or the
    /// last solution); `false` (map unchanged) if it does not converge to positive depths.
    pub(super) fn adjust(&mut self, initial: Pose2, cauchy_rad: f64) -> bool {
        let span = match (self.keyframes.first(), self.keyframes.last()) {
            (Some(a), Some(b)) => (a.pose.position() - b.pose.position()).norm(),
            _ => 0.0,
        };
        if self.keyframes.len() < MIN_KEYFRAMES || span < MIN_SPAN {
            return false;
        }
        self.jumped = false;
        let start = self.initial().unwrap_or(initial);
        let depths = match &self.solved {
            Some((_, d)) => with_median(d),
            None => self.triangulated(&start),
        };
        let bundle = |depths: Vec<f64>| {
            let mut b = Bundle::new(
                start,
                self.initial_bearings.iter().map(|b| Some(*b)).collect(),
                &self.targets,
                depths,
            );
            b.views = self.keyframes.clone();
            b
        };
        let mut b = bundle(depths.clone());
        if !b.adjust(cauchy_rad) || b.depths.iter().filter(|d| **d > 0.0).count() < 6 {
            return false;
        }
        // A solution far from where the views were believed to be is believed only if it
        // explains them clearly better: else it is a wrong minimum. (A first tensor gone
        // wrong under noise puts the belief tens of centimetres off; the views then pull the
        // map to the right place, a jump the belief alone would refuse for good.) The fit
        // before is computed only then: two passes over every residual saved per adjustment.
        let moved = |a: &Pose2, b: &Pose2| {
            (a.position() - b.position()).norm() + crate::geometry::wrap_angle(a.phi - b.phi).abs()
        };
        let far = moved(&b.initial, &start) > MAX_JUMP
            || b.views
                .iter()
                .zip(&self.keyframes)
                .any(|(v, k)| moved(&v.pose, &k.pose) > MAX_JUMP);
        let fits_better = || b.median_residual() < JUMP_EVIDENCE * bundle(depths).median_residual();
        if far && !fits_better() {
            return false;
        }
        self.jumped = far;
        self.keyframes = b.views;
        self.contradicted = self.contradictions(&b.initial, &b.depths);
        self.solved = Some((b.initial, b.depths));
        true
    }

    /// [`Map::contradicts`] for every slot: an initial-view residual past [`CONTRADICTION`]'s
    /// multiple of the median one, and past its floor.
    fn contradictions(&self, initial: &Pose2, depths: &[f64]) -> Vec<bool> {
        let residuals: Vec<f64> = depths
            .iter()
            .enumerate()
            .map(|(j, &d)| {
                let point = nalgebra::Point2::from(self.rays[j] * d);
                let r = bearing_residual(self.initial_bearings[j], initial.to_local(&point));
                if d > 0.0 {
                    r.abs()
                } else {
                    f64::NAN
                }
            })
            .collect();
        let mut known: Vec<f64> = residuals
            .iter()
            .copied()
            .filter(|r| r.is_finite())
            .collect();
        if known.is_empty() {
            return vec![false; depths.len()];
        }
        let mid = known.len() / 2;
        let median = *known.select_nth_unstable_by(mid, f64::total_cmp).1;
        let limit = (CONTRADICTION.0 * median).max(CONTRADICTION.1);
        residuals.iter().map(|&r| r > limit).collect()
    }

    /// Depths from the initial and target rays alone (the median where they do not meet).
    fn triangulated(&self, initial: &Pose2) -> Vec<f64> {
        let d: Vec<Option<f64>> = self
            .targets
            .iter()
            .zip(&self.initial_bearings)
            .map(|(t, i)| {
                let p = triangulate((&Pose2::ORIGIN, *t), (initial, *i))?;
                (p.depths[0] > 0.0 && p.depths[1] > 0.0).then_some(p.depths[0])
            })
            .collect();
        let mut known: Vec<f64> = d.iter().flatten().copied().collect();
        known.sort_by(f64::total_cmp);
        let median = known.get(known.len() / 2).copied().unwrap_or(1.0);
        d.into_iter().map(|x| x.unwrap_or(median)).collect()
    }
}

/// `d` with its non-finite entries (points that did not triangulate) set to the median.
fn with_median(d: &[f64]) -> Vec<f64> {
    let mut known: Vec<f64> = d.iter().copied().filter(|x| x.is_finite()).collect();
    known.sort_by(f64::total_cmp);
    let median = known.get(known.len() / 2).copied().unwrap_or(1.0);
    d.iter()
        .map(|&x| if x.is_finite() { x } else { median })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    /// The initial camera (at unit distance) and a ring of points around the cameras.
    fn room() -> (Pose2, Vec<Point2<f64>>) {
        let points = (0..20)
            .map(|k| {
                let a = k as f64 * 0.9;
                Point2::new(2.5 * a.cos(), 2.0 * a.sin() - 0.5)
            })
            .collect();
        (Pose2::new(0.6, -0.8, 0.3), points)
    }

    /// The `s`-th of eight steps from [`room`]'s initial camera to the target.
    fn on_the_way(s: usize) -> Pose2 {
        let f = s as f64 / 8.0;
        Pose2::new(0.6 * (1.0 - f), -0.8 * (1.0 - f), 0.3 * (1.0 - f))
    }

    /// Exact triplets of `points` from the initial camera, a current one and the target.
    fn seen(initial: &Pose2, current: &Pose2, points: &[Point2<f64>]) -> Vec<BearingTriplet> {
        points
            .iter()
            .map(|p| {
                BearingTriplet::new(
                    Bearing::of_point(initial, p),
                    Bearing::of_point(current, p),
                    Bearing::of_point(&Pose2::ORIGIN, p),
                )
            })
            .collect()
    }

    /// Believed poses all 0.35 off (a first tensor gone wrong): the adjustment puts them back
    /// where exact views say, though that is past [`MAX_JUMP`], because they then fit far
    /// better; and the belief is told where the latest view went.
    #[test]
    fn a_far_adjustment_is_believed_when_it_fits_far_better() {
        let (initial, points) = room();
        let off = |p: &Pose2| Pose2::new(p.x + 0.2, p.y + 0.05, p.phi + 0.1);
        let believed_initial = {
            let p = off(&initial);
            let n = p.position().coords.norm();
            Pose2::new(p.x / n, p.y / n, p.phi)
        };
        let mut map = Map::new(&seen(&initial, &initial, &points));
        let mut last = initial;
        for s in 1..=6 {
            last = on_the_way(s);
            map.offer(&off(&last), &seen(&initial, &last, &points));
        }
        assert!(
            map.adjust(believed_initial, 0.01),
            "the far solution was refused"
        );
        let i = map.initial().unwrap();
        // Most of the way in one adjustment (eight damped iterations); the next ones finish.
        assert!(
            (i.position() - initial.position()).norm() < 0.05 && (i.phi - initial.phi).abs() < 0.05,
            "{i:?}"
        );
        let moved = map.jumped().expect("the belief was not told");
        assert!(
            (moved.position() - last.position()).norm() < 0.05,
            "{moved:?}"
        );
    }

    /// A correspondence matched to the wrong feature in the initial image fits the keyframes
    /// and the target as well as any; only the adjusted point, seen from the initial camera,
    /// gives it away.
    #[test]
    fn a_wrong_initial_match_contradicts_its_point() {
        let (initial, points) = room();
        let wrong = [3, 11];
        let fix = |mut t: Vec<BearingTriplet>| {
            for (n, &k) in wrong.iter().enumerate() {
                t[k].initial = Bearing::new(1.0 + 2.0 * n as f64);
            }
            t
        };
        let mut map = Map::new(&fix(seen(&initial, &initial, &points)));
        for s in 1..=6 {
            let pose = on_the_way(s);
            map.offer(&pose, &fix(seen(&initial, &pose, &points)));
        }
        assert!(map.adjust(initial, 0.01), "the adjustment did not converge");
        for k in 0..points.len() {
            assert_eq!(map.contradicts(k), wrong.contains(&k), "feature {k}");
        }
    }
}
