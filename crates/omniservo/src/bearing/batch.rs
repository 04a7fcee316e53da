//! The bearings of many pixels at once, from the camera's batch map of their horizontal
//! directions (see `camera/batch.rs` for why).

use super::Bearing;
use crate::camera::Projector;
use nalgebra::Point2;

impl Bearing {
    /// [`Bearing::from_pixel`] of every pixel (to rounding; `None` stays `None`), into `out`
    /// (cleared first).
    pub fn from_pixels(
        camera: &Projector,
        pixels: &[Option<Point2<f64>>],
        out: &mut Vec<Option<Bearing>>,
    ) {
        out.clear();
        camera.for_each_direction(pixels, |d| {
            out.push(d.map(|d| Bearing { sin: d.x, cos: d.y }));
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::CameraPreset;

    /// Pixels across the whole image, on the mirror and off it.
    #[test]
    fn bearings_of_pixels_are_the_scalar_bearings() {
        let camera = CameraPreset::Hyper.camera();
        let pixels: Vec<Option<Point2<f64>>> = (0..400)
            .map(|k| {
                let (i, j) = (f64::from(k % 20), f64::from(k / 20));
                (k % 13 != 0).then(|| Point2::new(i * 53.1 + 2.0, j * 40.3 + 1.5))
            })
            .collect();
        let mut out = Vec::new();
        Bearing::from_pixels(&camera.projector(), &pixels, &mut out);
        let mut seen = 0;
        for (px, got) in pixels.iter().zip(&out) {
            let want = px.and_then(|px| Bearing::from_pixel(&camera, &px));
            assert_eq!(got.is_some(), want.is_some(), "{px:?}");
            if let (Some(a), Some(b)) = (got, want) {
                assert!((a.retina() - b.retina()).norm() < 1e-12, "{px:?}");
                seen += 1;
            }
        }
        assert!(seen > 100, "{seen} pixels on the mirror");
    }
}
