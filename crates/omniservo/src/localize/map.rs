//! The localizer's map: the features' depths along their target rays, from a bundle
//! adjustment over the initial view and keyframes of the current view (see
//! [`crate::bearing::Bundle`]), refreshed as the robot moves.

use crate::bearing::{
    bearing_residual, ray_direction, triangulate, Bearing, BearingTriplet, Bundle,
    CentreSensitivity, TripletSensitivity, View,
};
use crate::geometry::Pose2;
use crate::observation::feature_of;
use nalgebra::Vector2;
use rustc_hash::FxHashMap;

/// A correspondence's identity: its feature id when the frames carry ids (a front end may
/// refine a feature's target pixel on the way), else its initial and target bearings, which
/// must then stay as they are for its whole life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Key {
    Feature(usize),
    Bearings([u64; 2], [u64; 2]),
}

pub(crate) fn key(feature: Option<usize>, t: &BearingTriplet) -> Key {
    match feature {
        Some(id) => Key::Feature(id),
        None => Key::Bearings(t.initial.to_bits(), t.target.to_bits()),
    }
}

/// Keyframes at least this far apart (units of the initial distance) …
const KEYFRAME_SPACING: f64 = 0.05;
/// … or, when the centre is fitted, turned this far (radians) from it: views that differ
/// only in heading are what tell a centre offset (it turns with the camera) from the poses.
const KEYFRAME_TURN: f64 = 0.03;
/// … and at most this many (older ones are thinned to every other).
const MAX_KEYFRAMES: usize = 16;

/// The first adjustment waits for this many keyframes spanning this far (units): two
/// views a few centimetres apart pull the map anywhere.
const MIN_KEYFRAMES: usize = 3;
const MIN_SPAN: f64 = 0.15;

/// An adjusted point contradicts its initial bearing past this many median initial-view
/// residuals, and past this many radians (about ten pixels).
const CONTRADICTION: (f64, f64) = (8.0, 0.03);

/// The centre's offset is fitted once this many keyframes have turned this far (radians)
/// between them (see [`Map::centre_seen`]) …
const CENTRE_KEYFRAMES: usize = 6;
const CENTRE_TURN: f64 = 0.04;
/// … and believed when its χ² (two degrees of freedom) passes this: 1 in 1000 by chance.
const CENTRE_CHI2: f64 = 13.8;
/// (The covariance is inflated by this many keyframes' counts: outliers bend the offset
/// beyond what noise alone does.)
const CENTRE_INFLATION: f64 = 4.0;
/// … and when it brings the median residual below this fraction of the fit without it.
const CENTRE_EVIDENCE: f64 = 0.9;

/// Largest change of any pose (units + radians) an adjustment may make …
const MAX_JUMP: f64 = 0.3;
/// … unless it brings the median residual below this fraction of the believed poses' one.
const JUMP_EVIDENCE: f64 = 0.7;

#[derive(Debug, Clone)]
pub(super) struct Map {
    slots: FxHashMap<Key, usize>,
    /// The initial and target bearings as measured, per slot.
    initial_bearings: Vec<Bearing>,
    targets: Vec<Bearing>,
    /// Their sensitivities to the centre (zero where unknown), per slot.
    initial_sensitivities: Vec<CentreSensitivity>,
    target_sensitivities: Vec<CentreSensitivity>,
    /// Whether the adjustment fits the centre's offset, the largest it believes (pixels),
    /// and the offset it found.
    fit_centre: bool,
    centre_limit_px: f64,
    centre: Vector2<f64>,
    /// The target rays' unit directions (read with `centre`), per slot.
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
    /// A map of the correspondences of the first frame, with their sensitivities to the
    /// centre (parallel, or empty); with `fit_centre`, the adjustments fit the centre's
    /// offset up to that many pixels.
    pub(super) fn new(
        triplets: &[BearingTriplet],
        features: &[usize],
        sensitivities: &[TripletSensitivity],
        fit_centre: Option<f64>,
    ) -> Self {
        let mut me = Self {
            slots: FxHashMap::default(),
            initial_bearings: Vec::new(),
            targets: Vec::new(),
            initial_sensitivities: Vec::new(),
            target_sensitivities: Vec::new(),
            fit_centre: fit_centre.is_some() && sensitivities.len() == triplets.len(),
            centre_limit_px: fit_centre.unwrap_or(0.0),
            centre: Vector2::zeros(),
            rays: Vec::new(),
            keyframes: Vec::new(),
            solved: None,
            contradicted: Vec::new(),
            jumped: false,
        };
        for (i, t) in triplets.iter().enumerate() {
            let k = key(feature_of(features, triplets.len(), i), t);
            if !me.slots.contains_key(&k) {
                me.join(t, k, sensitivities.get(i));
            }
        }
        me
    }

    /// The centre's offset the last adjustment found, pixels (zero before, or when it is
    /// not fitted): the robot reads its bearings with it.
    pub(super) fn centre(&self) -> Vector2<f64> {
        self.centre
    }

    /// Slot `j`'s initial and target bearings, read with the centre's offset.
    fn read(&self, j: usize) -> (Bearing, Bearing) {
        (
            self.initial_sensitivities[j].shift(self.initial_bearings[j], &self.centre),
            self.target_sensitivities[j].shift(self.targets[j], &self.centre),
        )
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

    /// Adds the current view as a keyframe (its bearings as measured, with their feature ids
    /// and sensitivities: parallel, or empty) if the robot has moved far enough since the
    /// last one; `true` if it did.
    pub(super) fn offer(
        &mut self,
        pose: &Pose2,
        triplets: &[BearingTriplet],
        features: &[usize],
        sensitivities: &[TripletSensitivity],
    ) -> bool {
        let far = self.keyframes.last().is_none_or(|k| {
            (k.pose.position() - pose.position()).norm() >= KEYFRAME_SPACING
                || (self.fit_centre
                    && crate::geometry::wrap_angle(k.pose.phi - pose.phi).abs() >= KEYFRAME_TURN)
        });
        if !far {
            return false;
        }
        // Correspondences first seen (or first trusted) now join the map: the first frame's
        // robust estimate may have rejected good ones on a short baseline. Those known by id
        // take their initial and target bearings as measured now.
        let mut slots = Vec::with_capacity(triplets.len());
        for (i, t) in triplets.iter().enumerate() {
            let k = key(feature_of(features, triplets.len(), i), t);
            let s = match self.slots.get(&k) {
                Some(&j) => {
                    self.remeasure(j, t, sensitivities.get(i));
                    j
                }
                None => self.join(t, k, sensitivities.get(i)),
            };
            slots.push(s);
        }
        let mut bearings = vec![None; self.targets.len()];
        let mut read = vec![CentreSensitivity::default(); self.targets.len()];
        for (i, (t, &s)) in triplets.iter().zip(&slots).enumerate() {
            bearings[s] = Some(t.current);
            read[s] = sensitivities
                .get(i)
                .map_or_else(Default::default, |s| s.current);
        }
        self.keyframes.push(View {
            pose: *pose,
            bearings,
            sensitivities: if self.fit_centre { read } else { Vec::new() },
        });
        if self.keyframes.len() > MAX_KEYFRAMES {
            let last = self.keyframes.pop();
            self.keyframes = self.keyframes.iter().step_by(2).cloned().collect();
            self.keyframes.extend(last);
        }
        true
    }

    /// A slot's initial and target bearings as measured again (a front end's refined
    /// pixel): the depth along the target ray is kept, the next adjustment moves it.
    fn remeasure(
        &mut self,
        j: usize,
        t: &BearingTriplet,
        sensitivity: Option<&TripletSensitivity>,
    ) {
        let same = |a: Bearing, b: Bearing| a.to_bits() == b.to_bits();
        if same(self.initial_bearings[j], t.initial) && same(self.targets[j], t.target) {
            return;
        }
        self.initial_bearings[j] = t.initial;
        self.targets[j] = t.target;
        if let Some(s) = sensitivity {
            self.initial_sensitivities[j] = s.initial;
            self.target_sensitivities[j] = s.target;
        }
        self.rays[j] = ray_direction(&Pose2::ORIGIN, self.read(j).1);
    }

    /// A new slot for a correspondence, its index.
    fn join(
        &mut self,
        t: &BearingTriplet,
        k: Key,
        sensitivity: Option<&TripletSensitivity>,
    ) -> usize {
        let j = self.targets.len();
        self.slots.insert(k, j);
        self.initial_bearings.push(t.initial);
        self.targets.push(t.target);
        let s = sensitivity.copied().unwrap_or_default();
        self.initial_sensitivities.push(s.initial);
        self.target_sensitivities.push(s.target);
        let (initial_b, target_b) = self.read(j);
        self.rays.push(ray_direction(&Pose2::ORIGIN, target_b));
        for k in &mut self.keyframes {
            k.bearings.push(None);
            if self.fit_centre {
                k.sensitivities.push(CentreSensitivity::default());
            }
        }
        if let Some((initial, depths)) = &mut self.solved {
            let d = triangulate((&Pose2::ORIGIN, target_b), (initial, initial_b))
                .filter(|p| p.depths[0] > 0.0 && p.depths[1] > 0.0)
                .map_or(f64::NAN, |p| p.depths[0]);
            depths.push(d);
        }
        j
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
        let bundle = |depths: Vec<f64>, fit_centre: bool| {
            let mut b = Bundle::new(
                start,
                self.initial_bearings.iter().map(|b| Some(*b)).collect(),
                &self.targets,
                depths,
            );
            b.views = self.keyframes.clone();
            if fit_centre {
                b.fit_centre(
                    self.centre,
                    self.initial_sensitivities.clone(),
                    self.target_sensitivities.clone(),
                    self.targets.clone(),
                );
            }
            b
        };
        let mut b = bundle(depths.clone(), false);
        let mut converged = b.adjust(cauchy_rad);
        if self.fit_centre && self.centre_seen() {
            let mut c = bundle(depths.clone(), true);
            if c.adjust(cauchy_rad) && self.believed(&c, converged.then_some(&b), cauchy_rad) {
                (b, converged) = (c, true);
            }
        }
        if !converged || b.depths.iter().filter(|d| **d > 0.0).count() < 6 {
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
        let fits_better = || {
            b.median_residual()
                < JUMP_EVIDENCE * bundle(depths, b.centre.is_some()).median_residual()
        };
        if far && !fits_better() {
            return false;
        }
        self.jumped = far;
        self.centre = b.centre_offset();
        self.rays = b.rays;
        self.keyframes = b.views;
        self.contradicted = self.contradictions(&b.initial, &b.depths);
        self.solved = Some((b.initial, b.depths));
        true
    }

    /// Whether the keyframes can tell a centre offset from the poses: enough of them, and
    /// turned far enough between them (an offset turns with the camera; seen from one
    /// heading it passes for a shift of every pose).
    fn centre_seen(&self) -> bool {
        let Some(first) = self.keyframes.first() else {
            return false;
        };
        let turned = self
            .keyframes
            .iter()
            .map(|k| crate::geometry::wrap_angle(k.pose.phi - first.pose.phi).abs())
            .fold(0.0, f64::max);
        self.keyframes.len() >= CENTRE_KEYFRAMES && turned >= CENTRE_TURN
    }

    /// Whether a fitted offset is believed: within the limit (a wrong first geometry under
    /// noise can fit tens of pixels); fitting the views clearly better than the adjustment
    /// `without` it (outliers and a wrong geometry bend the offset without that); and
    /// differing from none beyond what the noise explains — its χ² against its covariance,
    /// the covariance inflated by the keyframes' count (the initial and target images' noise
    /// is shared by every keyframe, which the adjustment, counting their residuals as
    /// independent, does not know).
    fn believed(&self, b: &Bundle, without: Option<&Bundle>, cauchy_rad: f64) -> bool {
        let offset = b.centre_offset();
        let size = offset.norm();
        if size.is_nan() || size > self.centre_limit_px {
            return false;
        }
        let fit = b.median_residual();
        let no_better = |w: &Bundle| fit.is_nan() || fit >= CENTRE_EVIDENCE * w.median_residual();
        if without.is_some_and(no_better) {
            return false;
        }
        let Some(inverse) = b
            .centre_covariance(cauchy_rad)
            .and_then(|c| c.try_inverse())
        else {
            return false;
        };
        offset.dot(&(inverse * offset)) / (CENTRE_INFLATION * self.keyframes.len() as f64)
            > CENTRE_CHI2
    }

    /// [`Map::contradicts`] for every slot: an initial-view residual past [`CONTRADICTION`]'s
    /// multiple of the median one, and past its floor.
    fn contradictions(&self, initial: &Pose2, depths: &[f64]) -> Vec<bool> {
        let residuals: Vec<f64> = depths
            .iter()
            .enumerate()
            .map(|(j, &d)| {
                let point = nalgebra::Point2::from(self.rays[j] * d);
                let r = bearing_residual(self.read(j).0, initial.to_local(&point));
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
        let d: Vec<Option<f64>> = (0..self.targets.len())
            .map(|j| {
                let (i, t) = self.read(j);
                let p = triangulate((&Pose2::ORIGIN, t), (initial, i))?;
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
            .map(|p| BearingTriplet::of_point(initial, current, p))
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
        let mut map = Map::new(&seen(&initial, &initial, &points), &[], &[], None);
        let mut last = initial;
        for s in 1..=6 {
            last = on_the_way(s);
            map.offer(&off(&last), &seen(&initial, &last, &points), &[], &[]);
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

    /// A front end refines a feature's target pixel on the way: known by its id, the feature
    /// keeps its slot and the map reads the refined bearing (known by its bearings, it became
    /// a second correspondence, and the slot kept the coarse one).
    #[test]
    fn a_feature_whose_target_is_refined_keeps_its_slot_and_reads_the_refined_bearing() {
        let (initial, points) = room();
        let ids: Vec<usize> = (0..points.len()).map(|k| 100 + 3 * k).collect();
        let coarse = |mut t: Vec<BearingTriplet>| {
            t[5].target = t[5].target.turned(0.01);
            t
        };
        let mut map = Map::new(&coarse(seen(&initial, &initial, &points)), &ids, &[], None);
        let mut by_bearings = Map::new(&coarse(seen(&initial, &initial, &points)), &[], &[], None);
        for s in 1..=6 {
            let pose = on_the_way(s);
            map.offer(&pose, &seen(&initial, &pose, &points), &ids, &[]);
            by_bearings.offer(&pose, &seen(&initial, &pose, &points), &[], &[]);
        }
        assert_eq!(map.targets.len(), points.len());
        assert_eq!(by_bearings.targets.len(), points.len() + 1);
        let slot = map.slot(&Key::Feature(ids[5])).unwrap();
        let exact = Bearing::of_point(&Pose2::ORIGIN, &points[5]);
        assert_eq!(map.targets[slot].to_bits(), exact.to_bits());
        assert!(map.adjust(initial, 0.01), "the adjustment did not converge");
        let p = map.point_at(slot).expect("no point");
        assert!((p - points[5]).norm() < 0.01, "{p} vs {}", points[5]);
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
        let mut map = Map::new(&fix(seen(&initial, &initial, &points)), &[], &[], None);
        for s in 1..=6 {
            let pose = on_the_way(s);
            map.offer(&pose, &fix(seen(&initial, &pose, &points)), &[], &[]);
        }
        assert!(map.adjust(initial, 0.01), "the adjustment did not converge");
        for k in 0..points.len() {
            assert_eq!(map.contradicts(k), wrong.contains(&k), "feature {k}");
        }
    }
}
