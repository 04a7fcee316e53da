//! Four values at a time (`wide`'s f64x4): the batch maps over many points gather their
//! inputs into lanes and read back the lanes a comparison's mask selects.

use wide::f64x4;

/// The number of lanes of a batch.
pub(crate) const LANES: usize = 4;

/// Whether lane `lane` of a comparison's mask is set.
pub(crate) fn is_set(mask: f64x4, lane: usize) -> bool {
    mask.to_bitmask() & (1 << lane) != 0
}
