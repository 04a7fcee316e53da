//! Four values at a time (`wide`'s f64x4): the batch maps over many points (the camera's,
//! the bearings') gather their inputs into lanes and read back the lanes a mask selects.

use wide::f64x4;

/// The number of lanes of a batch.
pub(crate) const LANES: usize = 4;

/// `K` lanes of values from up to four `items`, `pad` in the lanes past them.
pub(crate) fn gather<T, const K: usize>(
    items: &[T],
    pad: [f64; K],
    get: impl Fn(&T) -> [f64; K],
) -> [f64x4; K] {
    let mut out = [[0.0; LANES]; K];
    let values = (0..LANES).map(|lane| items.get(lane).map_or(pad, &get));
    for (lane, v) in values.enumerate() {
        for (k, x) in v.into_iter().enumerate() {
            out[k][lane] = x;
        }
    }
    out.map(f64x4::new)
}

/// Whether lane `lane` of a comparison's mask is set.
pub(crate) fn is_set(mask: f64x4, lane: usize) -> bool {
    mask.to_bitmask() & (1 << lane) != 0
}
