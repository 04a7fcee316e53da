//! The localizer's table of correspondences: one hash lookup per correspondence and frame
//! finds its residual record and its slot in the map.

use super::map::{key, Key, Map};
use crate::bearing::BearingTriplet;
use crate::geometry::Pose2;
use crate::observation::feature_of;
use nalgebra::Point2;
use rustc_hash::FxHashMap;

/// The residual memory: its smoothing per frame, how many median residuals make a
/// correspondence wrong, and the least residual that can (radians, about a pixel).
const MEMORY: (f64, f64, f64) = (0.1, 4.0, 0.004);

#[derive(Debug, Clone)]
struct Entry {
    key: Key,
    /// Running mean |resection residual| (radians), once the correspondence has one.
    memory: Option<f64>,
    /// Where the map keeps its depth, once it does.
    slot: Option<usize>,
    /// The point from the initial and target rays alone, and the bits of the initial pose and
    /// bearings it was triangulated from (see [`Records::fallback`]).
    fallback: Option<([u64; 7], Option<Point2<f64>>)>,
}

/// Every correspondence seen, by identity (see [`key`]).
#[derive(Debug, Clone, Default)]
pub(super) struct Records {
    ids: FxHashMap<Key, usize>,
    entries: Vec<Entry>,
    /// Reused for the median of the memories.
    scratch: Vec<f64>,
    /// The last frame's correspondences in its order, by key and id: a tracker keeps its
    /// order from frame to frame, so most lookups need no hashing.
    order: Vec<(Key, usize)>,
    /// How many correspondences have a memory, and how many of those are small (see
    /// [`Records::floor_limit`]), kept as the memories change.
    known: usize,
    small: usize,
}

impl Records {
    /// The first frame's correspondences (with their feature ids: parallel, or empty), each
    /// with a clean record.
    pub(super) fn new(triplets: &[BearingTriplet], features: &[usize]) -> Self {
        let mut me = Self::default();
        for (i, t) in triplets.iter().enumerate() {
            let id = me.id(key(feature_of(features, triplets.len(), i), t));
            me.set_memory(id, 0.0);
        }
        me
    }

    /// The memory's smoothing for a residual that stands for `frames` frames.
    pub(super) fn smoothing(frames: u32) -> f64 {
        per_frames(MEMORY.0, frames)
    }

    /// The ids of a frame's correspondences (with their feature ids: parallel, or empty), in
    /// its order (see [`Self::id`]).
    pub(super) fn ids_of(
        &mut self,
        triplets: &[BearingTriplet],
        features: &[usize],
        ids: &mut Vec<usize>,
    ) {
        let mut order = std::mem::take(&mut self.order);
        ids.clear();
        order.truncate(triplets.len());
        for (i, t) in triplets.iter().enumerate() {
            let k = key(feature_of(features, triplets.len(), i), t);
            let id = match order.get_mut(i) {
                Some(&mut (last, id)) if last == k => id,
                Some(slot) => {
                    *slot = (k, self.id_of_key(k));
                    slot.1
                }
                None => {
                    order.push((k, self.id_of_key(k)));
                    order[i].1
                }
            };
            ids.push(id);
        }
        self.order = order;
    }

    /// The correspondence's id, a new one (no record, no slot) if it was never seen.
    pub(super) fn id(&mut self, k: Key) -> usize {
        self.id_of_key(k)
    }

    fn id_of_key(&mut self, k: Key) -> usize {
        let entries = &mut self.entries;
        *self.ids.entry(k).or_insert_with(|| {
            entries.push(Entry {
                key: k,
                memory: None,
                slot: None,
                fallback: None,
            });
            entries.len() - 1
        })
    }

    /// The id of a correspondence already seen.
    pub(super) fn find(&self, k: Key) -> Option<usize> {
        self.ids.get(&k).copied()
    }

    pub(super) fn has_record(&self, id: usize) -> bool {
        self.entries[id].memory.is_some()
    }

    /// No record yet, or a mean residual within `limit`.
    pub(super) fn trusted_under(&self, id: usize, limit: f64) -> bool {
        self.entries[id].memory.is_none_or(|m| m <= limit)
    }

    /// Adds a residual to the correspondence's record, starting one if it has none.
    pub(super) fn record(&mut self, id: usize, residual: f64, smoothing: f64) {
        let mut m = self.entries[id].memory.unwrap_or(residual.abs());
        m += smoothing * (residual.abs() - m);
        self.set_memory(id, m);
    }

    /// Adds a residual to the record of a correspondence that has one.
    pub(super) fn review(&mut self, id: usize, residual: f64, smoothing: f64) {
        if let Some(mut m) = self.entries[id].memory {
            m += smoothing * (residual.abs() - m);
            self.set_memory(id, m);
        }
    }

    /// Sets a correspondence's memory, keeping [`Self::known`] and [`Self::small`].
    fn set_memory(&mut self, id: usize, m: f64) {
        let is_small = |m: f64| MEMORY.1 * m <= MEMORY.2;
        match self.entries[id].memory.replace(m) {
            None => self.known += 1,
            Some(old) => self.small -= usize::from(is_small(old)),
        }
        self.small += usize::from(is_small(m));
    }

    /// Correspondences whose mean residual exceeds this are left out (radians).
    pub(super) fn exclusion_limit(&mut self) -> f64 {
        if let Some(floor) = self.floor_limit() {
            return floor;
        }
        let mut memories = std::mem::take(&mut self.scratch);
        memories.clear();
        memories.extend(self.entries.iter().filter_map(|e| e.memory));
        let limit = limit_of(&mut memories);
        self.scratch = memories;
        limit
    }

    /// [`Self::exclusion_limit`] without the reused buffer.
    pub(super) fn current_limit(&self) -> f64 {
        self.floor_limit().unwrap_or_else(|| {
            limit_of(
                &mut self
                    .entries
                    .iter()
                    .filter_map(|e| e.memory)
                    .collect::<Vec<_>>(),
            )
        })
    }

    /// The limit's floor when more than half the memories are so small that the median's
    /// multiple is under it — the usual case, decided without finding the median.
    fn floor_limit(&self) -> Option<f64> {
        let (known, small) = (self.known, self.small);
        (known > 0 && small > known / 2).then_some(MEMORY.2)
    }

    /// The correspondence's point from the initial pose `initial` and the rays of `t` alone,
    /// by `triangulate` — computed again only when the initial pose or those bearings have
    /// changed (the pose a few times a second at most; the frames come twenty times).
    pub(super) fn fallback(
        &mut self,
        id: usize,
        t: &BearingTriplet,
        initial: &Pose2,
        triangulate: impl FnOnce() -> Option<Point2<f64>>,
    ) -> Option<Point2<f64>> {
        let ([i0, i1], [t0, t1]) = (t.initial.to_bits(), t.target.to_bits());
        let bits = [
            initial.x.to_bits(),
            initial.y.to_bits(),
            initial.phi.to_bits(),
            i0,
            i1,
            t0,
            t1,
        ];
        let e = &mut self.entries[id];
        match e.fallback {
            Some((b, p)) if b == bits => p,
            _ => {
                let p = triangulate();
                e.fallback = Some((bits, p));
                p
            }
        }
    }

    /// The correspondence's slot in `map`, looked up once it is there.
    pub(super) fn slot(&mut self, id: usize, map: &Map) -> Option<usize> {
        let e = &mut self.entries[id];
        if e.slot.is_none() {
            e.slot = map.slot(&e.key);
        }
        e.slot
    }
}

/// The weight that a smoothing of `weight` per frame gives one measurement standing for
/// `frames` frames: what that many corrections toward it would add up to.
pub(super) fn per_frames(weight: f64, frames: u32) -> f64 {
    match frames {
        0 | 1 => weight,
        n => 1.0 - (1.0 - weight).powi(n.min(i32::MAX as u32) as i32),
    }
}

/// [`MEMORY`]'s multiple of the median memory, at least its floor; ∞ with no records.
fn limit_of(memories: &mut [f64]) -> f64 {
    if memories.is_empty() {
        return f64::INFINITY;
    }
    let mid = memories.len() / 2;
    let (_, median, _) = memories.select_nth_unstable_by(mid, f64::total_cmp);
    (MEMORY.1 * *median).max(MEMORY.2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::Bearing;

    fn triplet(i: usize) -> BearingTriplet {
        let b = Bearing::new(i as f64 * 0.1);
        BearingTriplet::new(b, Bearing::new(0.5), b)
    }

    #[test]
    fn a_correspondence_keeps_its_id_whatever_the_order_of_the_frames() {
        let mut records = Records::default();
        let mut ids = Vec::new();
        let first: Vec<_> = (0..6).map(triplet).collect();
        records.ids_of(&first, &[], &mut ids);
        assert_eq!(ids, [0, 1, 2, 3, 4, 5]);
        // Reordered, one lost, one new, one moved to where another was last time.
        let next: Vec<_> = [5, 1, 7, 2, 3, 0].into_iter().map(triplet).collect();
        records.ids_of(&next, &[], &mut ids);
        assert_eq!(ids, [5, 1, 6, 2, 3, 0]);
        for (t, id) in next.iter().zip(&ids) {
            assert_eq!(records.find(key(None, t)), Some(*id));
        }
    }

    /// Known by its feature id, a correspondence keeps its id (its record, its slot) when a
    /// front end refines its target bearing; known by its bearings, it becomes another.
    #[test]
    fn a_feature_keeps_its_id_when_its_target_bearing_is_refined() {
        let first: Vec<_> = (0..3).map(triplet).collect();
        let features = [10, 11, 12];
        let mut records = Records::new(&first, &features);
        let mut refined = first.clone();
        refined[1].target = refined[1].target.turned(0.002);
        let mut ids = Vec::new();
        records.ids_of(&refined, &features, &mut ids);
        assert_eq!(ids, [0, 1, 2]);
        assert!(records.has_record(1));
        let mut by_bearings = Records::new(&first, &[]);
        by_bearings.ids_of(&refined, &[], &mut ids);
        assert_eq!(ids, [0, 3, 2]);
        assert!(!by_bearings.has_record(3));
    }

    /// … and its fallback point is triangulated again from the refined bearing.
    #[test]
    fn the_fallback_point_follows_the_bearings() {
        let mut records = Records::default();
        let id = records.id(Key::Feature(4));
        let pose = Pose2::new(0.6, -0.8, 0.1);
        let mut t = triplet(1);
        assert_eq!(
            records
                .fallback(id, &t, &pose, || Some(Point2::new(1.0, 1.0)))
                .unwrap()
                .x,
            1.0
        );
        assert_eq!(
            records
                .fallback(id, &t, &pose, || Some(Point2::new(2.0, 1.0)))
                .unwrap()
                .x,
            1.0
        );
        t.target = t.target.turned(0.002);
        assert_eq!(
            records
                .fallback(id, &t, &pose, || Some(Point2::new(3.0, 1.0)))
                .unwrap()
                .x,
            3.0
        );
    }

    #[test]
    fn the_fallback_point_is_triangulated_again_only_for_a_new_initial_pose() {
        let mut records = Records::default();
        let id = records.id(key(None, &triplet(1)));
        let calls = std::cell::Cell::new(0);
        let at = |x: f64| {
            calls.set(calls.get() + 1);
            Some(Point2::new(x, 1.0))
        };
        let (a, b) = (Pose2::new(0.6, -0.8, 0.1), Pose2::new(0.6, -0.8, 0.2));
        assert_eq!(
            records.fallback(id, &triplet(1), &a, || at(1.0)),
            Some(Point2::new(1.0, 1.0))
        );
        assert_eq!(
            records.fallback(id, &triplet(1), &a, || at(2.0)),
            Some(Point2::new(1.0, 1.0))
        );
        assert_eq!(calls.get(), 1);
        assert_eq!(
            records.fallback(id, &triplet(1), &b, || at(3.0)),
            Some(Point2::new(3.0, 1.0))
        );
        assert_eq!(calls.get(), 2);
    }

    proptest::proptest! {
        /// The counts kept as memories change are the counts of the memories.
        #[test]
        fn the_kept_counts_are_those_of_the_memories(
            ops in proptest::collection::vec((0..12usize, -6.0..-1.0f64, proptest::bool::ANY), 1..200),
        ) {
            let mut records = Records::default();
            for &(i, e, review) in &ops {
                let id = records.id(key(None, &triplet(i)));
                if review {
                    records.review(id, 10f64.powf(e), Records::smoothing(1));
                } else {
                    records.record(id, -(10f64.powf(e)), Records::smoothing(1));
                }
            }
            let memories: Vec<f64> = records.entries.iter().filter_map(|e| e.memory).collect();
            let small = memories.iter().filter(|&&m| MEMORY.1 * m <= MEMORY.2).count();
            proptest::prop_assert_eq!((records.known, records.small), (memories.len(), small));
        }

        /// One correction standing for `frames` frames lands where that many corrections
        /// toward the same value would.
        #[test]
        fn a_smoothing_per_frames_is_that_many_smoothings(
            weight in 1e-3..=1.0f64,
            frames in 1..60u32,
            (from, to) in (-1.0..1.0f64, -1.0..1.0f64),
        ) {
            let mut stepped = from;
            for _ in 0..frames {
                stepped += weight * (to - stepped);
            }
            let once = from + per_frames(weight, frames) * (to - from);
            proptest::prop_assert!((once - stepped).abs() <= 1e-12, "{once} vs {stepped}");
        }

        /// The shortcut for small memories gives what the median would.
        #[test]
        fn the_exclusion_limit_is_the_floored_multiple_of_the_median(
            exponents in proptest::collection::vec(-4.0..-2.0f64, 1..40),
        ) {
            // About half of them under the floor's quarter.
            let memories: Vec<f64> = exponents.iter().map(|e| 10f64.powf(*e)).collect();
            let triplets: Vec<BearingTriplet> = (0..memories.len()).map(triplet).collect();
            let mut records = Records::default();
            for (t, m) in triplets.iter().zip(&memories) {
                let id = records.id(key(None, t));
                records.set_memory(id, *m);
            }
            let mut sorted = memories.clone();
            sorted.sort_by(f64::total_cmp);
            let expected = (MEMORY.1 * sorted[sorted.len() / 2]).max(MEMORY.2);
            proptest::prop_assert_eq!(records.exclusion_limit(), expected);
            proptest::prop_assert_eq!(records.current_limit(), expected);
        }
    }
}
