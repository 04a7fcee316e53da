//! The bearings of many rays at once, four lanes at a time, bit for bit
//! [`Bearing::from_ray`] (see `camera/batch.rs` for why).

use super::Bearing;
use crate::geometry::lanes::{gather, is_set, LANES};
use nalgebra::{Unit, Vector2, Vector3};
use wide::f64x4;

impl Bearing {
    /// [`Bearing::from_ray`] of every ray (`None` stays `None`), into `out` (cleared first).
    pub fn from_rays(rays: &[Option<Unit<Vector3<f64>>>], out: &mut Vec<Option<Bearing>>) {
        out.clear();
        for chunk in rays.chunks(LANES) {
            let [x, y] = gather(chunk, [0.0, 1.0], |r| r.map_or([0.0, 1.0], |r| [r.x, r.y]));
            let n2 = x * x + y * y;
            // Squares that over- or underflow take the scalar path's hypot.
            let normal = n2.simd_ge(f64x4::splat(f64::MIN_POSITIVE))
                & n2.simd_lt(f64x4::splat(f64::INFINITY));
            let n = n2.sqrt();
            let (sin, cos) = ((x / n).to_array(), (y / n).to_array());
            out.extend(chunk.iter().enumerate().map(|(i, r)| {
                r.map(|r| {
                    if is_set(normal, i) {
                        Bearing {
                            sin: sin[i],
                            cos: cos[i],
                        }
                    } else {
                        Bearing::from_local(Vector2::new(r.x, r.y))
                    }
                })
            }));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Every lane and chunk tail as the scalar bearing, bit for bit, tiny and zero
        /// directions included.
        #[test]
        fn bearings_in_lanes_are_the_scalar_bearings(
            rays in prop::collection::vec(prop::option::of((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)), 0..11),
            tiny in prop::sample::select(vec![0.0, 1e-170, 1e-300, f64::NAN]),
        ) {
            let mut rays: Vec<Option<Unit<Vector3<f64>>>> = rays
                .iter()
                .map(|r| r.map(|(x, y, z)| Unit::new_unchecked(Vector3::new(x, y, z))))
                .collect();
            rays.push(Some(Unit::new_unchecked(Vector3::new(tiny, tiny, 1.0))));
            let mut out = Vec::new();
            Bearing::from_rays(&rays, &mut out);
            prop_assert_eq!(out.len(), rays.len());
            for (r, got) in rays.iter().zip(&out) {
                let want = r.map(|r| Bearing::from_ray(&r));
                prop_assert_eq!(got.map(Bearing::to_bits), want.map(Bearing::to_bits), "{:?}", r);
            }
        }
    }
}
