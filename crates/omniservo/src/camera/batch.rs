//! Many points through the unified model at once, four lanes at a time: the simulator maps
//! every scene point at every period, and one point at a time its divisions and square
//! roots waited on each other (a quarter of a closed-loop run). Written with `wide`'s lanes
//! because no crate maps points through this model in batches.
//!
//! Bit for bit the scalar [`CameraModel`] maps: each lane does the same IEEE operations in
//! the same order. A camera with distortion or a rotated mount takes the scalar maps.

use super::unified::Projector;
use super::CameraModel;
use crate::geometry::lanes::{gather, is_set, LANES};
use nalgebra::{Point2, Unit, Vector3};
use wide::f64x4;

impl Projector<'_> {
    /// Whether the batch maps apply: the scalar maps' plain path, no distortion, no rotation.
    fn batchable(&self) -> bool {
        !self.distorted && self.camera.axes.rotation == 0.0
    }

    /// Lanes in the model's domain and the mirror's band (as the scalar `sees`).
    fn sees_lanes(&self, z: f64x4) -> f64x4 {
        z.simd_gt(f64x4::splat(self.domain))
            & z.simd_ge(f64x4::splat(self.sin_band.0))
            & z.simd_le(f64x4::splat(self.sin_band.1))
    }

    /// `x` mirrored (u → −u) if the mount is.
    fn mirror(&self, x: f64x4) -> f64x4 {
        if self.camera.axes.mirrored {
            -x
        } else {
            x
        }
    }

    /// [`CameraModel::project`] of every point, into `out` (cleared first).
    pub fn project_all(&self, points: &[Vector3<f64>], out: &mut Vec<Option<Point2<f64>>>) {
        out.clear();
        if !self.batchable() {
            out.extend(points.iter().map(|p| self.project(p)));
            return;
        }
        for chunk in points.chunks(LANES) {
            let [x, y, z] = gather(chunk, [0.0, 0.0, 1.0], |p| [p.x, p.y, p.z]);
            let (u, v, ok) = self.project_lanes(x, y, z);
            let (u, v) = (u.to_array(), v.to_array());
            out.extend((0..chunk.len()).map(|i| is_set(ok, i).then(|| Point2::new(u[i], v[i]))));
        }
    }

    /// The pixels of four points and the mask of those that land on the image.
    fn project_lanes(&self, x: f64x4, y: f64x4, z: f64x4) -> (f64x4, f64x4, f64x4) {
        let c = self.camera;
        let n = (x * x + y * y + z * z).sqrt();
        let finite = n.simd_gt(f64x4::ZERO) & n.simd_lt(f64x4::splat(f64::INFINITY));
        let (sx, sy, sz) = (x / n, y / n, z / n);
        let d = sz + f64x4::splat(c.xi);
        let (mx, my) = (self.mirror(sx) / d, sy / d);
        let u = f64x4::splat(c.u0) + f64x4::splat(c.gamma_u) * mx;
        let v = f64x4::splat(c.v0) + f64x4::splat(c.gamma_v) * my;
        let (w, h) = (f64::from(c.width) - 1.0, f64::from(c.height) - 1.0);
        let inside = u.simd_ge(f64x4::ZERO)
            & v.simd_ge(f64x4::ZERO)
            & u.simd_le(f64x4::splat(w))
            & v.simd_le(f64x4::splat(h));
        (u, v, finite & self.sees_lanes(sz) & inside)
    }

    /// [`CameraModel::unproject`] of every pixel (`None` stays `None`), into `out`
    /// (cleared first).
    pub fn unproject_all(
        &self,
        pixels: &[Option<Point2<f64>>],
        out: &mut Vec<Option<Unit<Vector3<f64>>>>,
    ) {
        out.clear();
        if !self.batchable() {
            out.extend(pixels.iter().map(|p| p.and_then(|p| self.unproject(&p))));
            return;
        }
        let c = self.camera;
        for chunk in pixels.chunks(LANES) {
            let centre = [c.u0, c.v0];
            let [u, v] = gather(chunk, centre, |p| p.map_or(centre, |p| [p.x, p.y]));
            let (x, y, z, ok) = self.unproject_lanes(u, v);
            let (x, y, z) = (x.to_array(), y.to_array(), z.to_array());
            out.extend(chunk.iter().enumerate().map(|(i, p)| {
                let ray = Vector3::new(x[i], y[i], z[i]);
                p.and_then(|_| is_set(ok, i).then(|| Unit::new_unchecked(ray)))
            }));
        }
    }

    /// The unit rays of four pixels and the mask of those the model maps.
    fn unproject_lanes(&self, u: f64x4, v: f64x4) -> (f64x4, f64x4, f64x4, f64x4) {
        let c = self.camera;
        let inf = f64x4::splat(f64::INFINITY);
        let finite = u.abs().simd_lt(inf) & v.abs().simd_lt(inf);
        let xi = f64x4::splat(c.xi);
        let mx = (u - f64x4::splat(c.u0)) / f64x4::splat(c.gamma_u);
        let my = (v - f64x4::splat(c.v0)) / f64x4::splat(c.gamma_v);
        let r2 = mx * mx + my * my;
        let disc = f64x4::ONE + f64x4::splat(1.0 - c.xi * c.xi) * r2;
        let eta = (xi + disc.sqrt()) / (r2 + f64x4::ONE);
        let (x, y, z) = (self.mirror(eta * mx), eta * my, eta - xi);
        let n = (x * x + y * y + z * z).sqrt();
        let (x, y, z) = (x / n, y / n, z / n);
        let ok = finite & disc.simd_ge(f64x4::ZERO) & self.sees_lanes(z);
        (x, y, z, ok)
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

    fn bits_p(p: Option<Point2<f64>>) -> Option<[u64; 2]> {
        p.map(|p| [p.x.to_bits(), p.y.to_bits()])
    }

    fn bits_r(r: Option<Unit<Vector3<f64>>>) -> Option<[u64; 3]> {
        r.map(|r| [r.x.to_bits(), r.y.to_bits(), r.z.to_bits()])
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
            let p = camera.projector();
            let (mut pixels, mut rays) = (Vec::new(), Vec::new());
            p.project_all(&points, &mut pixels);
            p.unproject_all(&pixels, &mut rays);
            let seen = pixels.iter().flatten().count();
            assert!(seen > 50, "{seen} of {} on the image", points.len());
            for ((q, px), ray) in points.iter().zip(&pixels).zip(&rays) {
                assert_eq!(bits_p(*px), bits_p(p.project(q)));
                assert_eq!(bits_r(*ray), bits_r(px.and_then(|px| p.unproject(&px))));
            }
        }
    }

    proptest! {
        /// Every lane, chunk tail and edge case as the scalar projection, bit for bit.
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
                let p = camera.projector();
                let mut out = Vec::new();
                p.project_all(&points, &mut out);
                prop_assert_eq!(out.len(), points.len());
                for (q, got) in points.iter().zip(&out) {
                    prop_assert_eq!(bits_p(*got), bits_p(p.project(q)), "{:?}", q);
                }
            }
        }

        /// Every pixel, on and off the mirror, as the scalar unprojection, bit for bit.
        #[test]
        fn unprojecting_in_lanes_is_the_scalar_unprojection(
            pixels in prop::collection::vec(prop::option::of((-100.0..1200.0f64, -100.0..1200.0f64)), 0..11),
            odd in prop::sample::select(vec![f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300]),
        ) {
            let mut pixels: Vec<Option<Point2<f64>>> =
                pixels.iter().map(|p| p.map(|(u, v)| Point2::new(u, v))).collect();
            pixels.push(Some(Point2::new(odd, 10.0)));
            for camera in cameras() {
                let p = camera.projector();
                pixels.push(Some(camera.principal_point()));
                let mut out = Vec::new();
                p.unproject_all(&pixels, &mut out);
                prop_assert_eq!(out.len(), pixels.len());
                for (px, got) in pixels.iter().zip(&out) {
                    let want = px.and_then(|px| p.unproject(&px));
                    prop_assert_eq!(bits_r(*got), bits_r(want), "{:?}", px);
                }
            }
        }
    }
}
