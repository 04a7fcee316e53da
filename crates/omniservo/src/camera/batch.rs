//! Many points through the unified model at once, four lanes at a time: the simulator maps
//! every scene point at every period, and one point at a time its divisions and square
//! roots waited on each other (a quarter of a closed-loop run). Written with `wide`'s lanes
//! because no crate maps points through this model in batches.
//!
//! The same maps as [`CameraModel`]'s to rounding, with fewer operations: a projection
//! divides once (m = p_xy / (p_z + ξ‖p‖)), and a pixel's horizontal direction is that of
//! its point on the normalized plane, whose radius alone decides whether the mirror shows
//! it (the radius falls monotonically with the elevation over the model's domain). A camera
//! with distortion or a rotated mount takes the scalar maps.

use super::unified::UnifiedProjector;
use super::CameraModel;
use nalgebra::{Point2, Vector2, Vector3};
use wide::f64x4;

/// The number of lanes of a batch.
const LANES: usize = 4;

/// Whether lane `lane` is set in a comparison's mask, as [`f64x4::to_bitmask`] gives it
/// (taken once per chunk: on SSE2 it is two moves and a shift).
fn is_set(bits: u32, lane: usize) -> bool {
    bits & (1 << lane) != 0
}

impl UnifiedProjector {
    /// Whether the batch maps apply: no distortion, no rotation, a band above the domain.
    fn batchable(&self) -> bool {
        !self.distorted && self.camera.axes.rotation == 0.0 && self.sin_band.1 > self.domain
    }

    /// `x` mirrored (u → −u) if the mount is.
    fn mirror(&self, x: f64x4) -> f64x4 {
        if self.camera.axes.mirrored {
            -x
        } else {
            x
        }
    }

    /// The squared radii on the normalized plane between which the mirror shows a point:
    /// the band's elevations (inclusive) and the model's domain (exclusive).
    fn radius_band(&self) -> (f64, f64, f64) {
        let xi = self.camera.xi;
        let r2 = |s: f64| (1.0 - s * s) / ((s + xi) * (s + xi));
        let (lo, hi) = self.sin_band;
        let inner = if hi.is_finite() { r2(hi) } else { 0.0 };
        let outer = if lo.is_finite() && lo > self.domain {
            r2(lo)
        } else {
            f64::INFINITY
        };
        let domain = if xi > 1.0 {
            1.0 / (xi * xi - 1.0)
        } else {
            f64::INFINITY
        };
        (inner, outer, domain)
    }

    /// [`CameraModel::project`] of every point (to rounding), into `out` (cleared first).
    pub fn project_all(&self, points: &[Vector3<f64>], out: &mut Vec<Option<Point2<f64>>>) {
        out.clear();
        if !self.batchable() {
            out.extend(points.iter().map(|p| self.project(p)));
            return;
        }
        for chunk in points.chunks(LANES) {
            let (mut x, mut y, mut z) = ([0.0; LANES], [0.0; LANES], [1.0; LANES]);
            for (i, p) in chunk.iter().enumerate() {
                (x[i], y[i], z[i]) = (p.x, p.y, p.z);
            }
            let (u, v, ok) = self.project_lanes(f64x4::new(x), f64x4::new(y), f64x4::new(z));
            let (u, v) = (u.to_array(), v.to_array());
            let ok = ok.to_bitmask();
            out.extend((0..chunk.len()).map(|i| is_set(ok, i).then(|| Point2::new(u[i], v[i]))));
        }
    }

    /// The pixels of four points and the mask of those that land on the image.
    fn project_lanes(&self, x: f64x4, y: f64x4, z: f64x4) -> (f64x4, f64x4, f64x4) {
        let c = &self.camera;
        let n = (x * x + y * y + z * z).sqrt();
        let finite = n.simd_gt(f64x4::ZERO) & n.simd_lt(f64x4::splat(f64::INFINITY));
        // The unit ray's z against the band, times the norm.
        let (lo, hi) = self.sin_band;
        let sees = z.simd_gt(f64x4::splat(self.domain) * n)
            & z.simd_ge(f64x4::splat(lo) * n)
            & z.simd_le(f64x4::splat(hi) * n);
        let inv = f64x4::ONE / (z + f64x4::splat(c.xi) * n);
        let u = f64x4::splat(c.u0) + f64x4::splat(c.gamma_u) * (self.mirror(x) * inv);
        let v = f64x4::splat(c.v0) + f64x4::splat(c.gamma_v) * (y * inv);
        let (w, h) = (f64::from(c.width) - 1.0, f64::from(c.height) - 1.0);
        let inside = u.simd_ge(f64x4::ZERO)
            & v.simd_ge(f64x4::ZERO)
            & u.simd_le(f64x4::splat(w))
            & v.simd_le(f64x4::splat(h));
        (u, v, finite & sees & inside)
    }

    /// The unit horizontal direction (right, forward) of every pixel's ray, in order — its
    /// azimuth, all a bearing needs — or `None` where [`CameraModel::unproject`] has no ray
    /// (to rounding at the band's edges).
    pub fn for_each_direction(
        &self,
        pixels: &[Option<Point2<f64>>],
        mut each: impl FnMut(Option<Vector2<f64>>),
    ) {
        let scalar = |p: &Option<Point2<f64>>| {
            let r = self.unproject(&(*p)?)?;
            let n = r.x.hypot(r.y);
            Some(Vector2::new(r.x / n, r.y / n))
        };
        if !self.batchable() {
            pixels.iter().map(scalar).for_each(each);
            return;
        }
        let c = &self.camera;
        let (inner, outer, domain) = self.radius_band();
        for chunk in pixels.chunks(LANES) {
            // Lanes without a pixel look one pixel right of the centre.
            let (mut u, mut v) = ([c.u0 + 1.0; LANES], [c.v0; LANES]);
            for (i, p) in chunk.iter().enumerate() {
                if let Some(p) = p {
                    (u[i], v[i]) = (p.x, p.y);
                }
            }
            let (u, v) = (f64x4::new(u), f64x4::new(v));
            let mx = self.mirror((u - f64x4::splat(c.u0)) / f64x4::splat(c.gamma_u));
            let my = (v - f64x4::splat(c.v0)) / f64x4::splat(c.gamma_v);
            let r2 = mx * mx + my * my;
            let shown = r2.simd_ge(f64x4::splat(inner))
                & r2.simd_le(f64x4::splat(outer))
                & r2.simd_lt(f64x4::splat(domain));
            // Squares that under- or overflow (the zenith, a far-off pixel) are left to
            // the scalar map.
            let normal = r2.simd_ge(f64x4::splat(f64::MIN_POSITIVE))
                & r2.simd_lt(f64x4::splat(f64::INFINITY));
            let n = r2.sqrt();
            let (x, y) = ((mx / n).to_array(), (my / n).to_array());
            let (normal, shown) = (normal.to_bitmask(), shown.to_bitmask());
            for (i, p) in chunk.iter().enumerate() {
                each(match p {
                    None => None,
                    Some(_) if !is_set(normal, i) => scalar(p),
                    Some(_) => is_set(shown, i).then(|| Vector2::new(x[i], y[i])),
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{CameraPreset, ImageAxes, UnifiedCamera};
    use proptest::prelude::*;

    fn cameras() -> Vec<UnifiedCamera> {
        let mut out = Vec::new();
        for preset in CameraPreset::ALL {
            let mut c = preset.camera();
            out.push(c);
            c.axes = ImageAxes {
                rotation: 0.0,
                mirrored: true,
            };
            out.push(c);
            c.axes.rotation = 0.3;
            out.push(c);
        }
        out
    }

    /// Whether a ray's elevation is within 1e-9 of the band's edges, where rounding may
    /// decide either way.
    fn at_an_edge(camera: &UnifiedCamera, ray: &Vector3<f64>) -> bool {
        let e = UnifiedCamera::elevation(ray);
        (e - camera.min_elevation).abs() < 1e-9 || (e - camera.max_elevation).abs() < 1e-9
    }

    fn check_projection(camera: &UnifiedCamera, points: &[Vector3<f64>]) -> usize {
        let p = camera.projector();
        let mut out = Vec::new();
        p.project_all(points, &mut out);
        assert_eq!(out.len(), points.len());
        let mut seen = 0;
        for (q, got) in points.iter().zip(&out) {
            match (got, p.project(q)) {
                (Some(a), Some(b)) => {
                    assert!((a - b).norm() < 1e-9, "{q:?}: {a} vs {b}");
                    seen += 1;
                }
                (None, None) => {}
                (a, b) => assert!(at_an_edge(camera, q), "{q:?}: {a:?} vs {b:?}"),
            }
        }
        seen
    }

    fn check_directions(camera: &UnifiedCamera, pixels: &[Option<Point2<f64>>]) -> usize {
        let p = camera.projector();
        let mut out = Vec::new();
        p.for_each_direction(pixels, |d| out.push(d));
        assert_eq!(out.len(), pixels.len());
        let mut seen = 0;
        for (px, got) in pixels.iter().zip(&out) {
            let ray = px.and_then(|px| p.unproject(&px));
            match (got, ray) {
                (Some(d), Some(r)) => {
                    let want = r.xy().normalize();
                    // A ray straight up has no direction, in either map.
                    let same = (d - want).norm() < 1e-12 || (d.x.is_nan() && want.x.is_nan());
                    assert!(same, "{px:?}: {d} vs {want}");
                    seen += 1;
                }
                (None, None) => {}
                (Some(_), None) => {
                    // A direction where the model has no ray: only at an edge of the band.
                    let m = px.unwrap();
                    let mx = (m.x - camera.u0) / camera.gamma_u;
                    let my = (m.y - camera.v0) / camera.gamma_v;
                    let r2 = mx * mx + my * my;
                    let (inner, outer, domain) = p.radius_band();
                    let near = |b: f64| (r2 - b).abs() <= 1e-9 * b;
                    assert!(near(inner) || near(outer) || near(domain), "{px:?}: {r2}");
                }
                (None, Some(r)) => assert!(at_an_edge(camera, &r), "{px:?}: {r:?}"),
            }
        }
        seen
    }

    /// A ring of points around the camera, most of them on the image.
    #[test]
    fn the_batch_maps_see_what_the_scalar_maps_see() {
        let points: Vec<Vector3<f64>> = (0..203)
            .map(|k| {
                let a = f64::from(k) * 0.31;
                Vector3::new(6.0 * a.cos(), 6.0 * a.sin(), f64::from(k % 7) - 3.0)
            })
            .collect();
        for camera in cameras() {
            assert!(check_projection(&camera, &points) > 50);
            let mut pixels = Vec::new();
            camera.projector().project_all(&points, &mut pixels);
            assert!(check_directions(&camera, &pixels) > 50);
        }
    }

    proptest! {
        /// Every lane, chunk tail and edge case as the scalar projection, to rounding.
        #[test]
        fn projecting_in_lanes_is_the_scalar_projection(
            points in prop::collection::vec((-20.0..20.0f64, -20.0..20.0f64, -3.0..3.0f64), 0..11),
            odd in prop::collection::vec(prop::sample::select(vec![0.0, f64::NAN, f64::INFINITY, -1e-300]), 3),
        ) {
            let mut points: Vec<Vector3<f64>> =
                points.iter().map(|&(x, y, z)| Vector3::new(x, y, z)).collect();
            points.push(Vector3::new(odd[0], odd[1], odd[2]));
            points.push(Vector3::zeros());
            for camera in cameras() {
                check_projection(&camera, &points);
            }
        }

        /// Every pixel, on and off the mirror, as the scalar unprojection's direction.
        #[test]
        fn directions_in_lanes_are_the_scalar_rays_directions(
            pixels in prop::collection::vec(prop::option::of((-100.0..1200.0f64, -100.0..1200.0f64)), 0..11),
            odd in prop::sample::select(vec![f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300]),
        ) {
            let mut pixels: Vec<Option<Point2<f64>>> =
                pixels.iter().map(|p| p.map(|(u, v)| Point2::new(u, v))).collect();
            pixels.push(Some(Point2::new(odd, 10.0)));
            for camera in cameras() {
                pixels.push(Some(camera.principal_point()));
                check_directions(&camera, &pixels);
            }
        }
    }
}
