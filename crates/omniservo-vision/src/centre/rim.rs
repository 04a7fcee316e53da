//! The mirror's outer rim: where the lit disc of a catadioptric image meets the dark frame
//! around it, found along rays from a guess of the centre. The mean of several images shows
//! it best (the rim stays, the scene moves).

use image::GrayImage;
use nalgebra::{Point2, Vector2};

/// Rays cast from the centre guess.
pub(crate) const RAYS: usize = 720;

/// Sample step along a ray, pixels.
const STEP: f64 = 0.5;

/// Samples of the moving mean that smooths a ray's profile (2.5 px).
const SMOOTH: usize = 5;

/// The threshold between the frame's dark and the mirror's lit levels, as a fraction of the
/// way up from the dark one.
const LEVEL: f32 = 0.3;

/// Rays start this far out, as a fraction of the image's half-height: the camera's own
/// reflection and the scene inside are not the rim.
const INNER: f64 = 0.3;

/// Images of one size averaged, row-major.
pub(crate) struct MeanImage {
    pub(crate) width: u32,
    pub(crate) height: u32,
    data: Vec<f32>,
}

impl MeanImage {
    /// The mean of `images`, all of the first one's size (checked by the caller).
    pub(crate) fn new(images: &[&GrayImage]) -> Self {
        let (width, height) = images[0].dimensions();
        let mut data = vec![0f32; (width * height) as usize];
        for im in images {
            for (d, p) in data.iter_mut().zip(im.as_raw()) {
                *d += f32::from(*p);
            }
        }
        let k = images.len() as f32;
        data.iter_mut().for_each(|d| *d /= k);
        Self {
            width,
            height,
            data,
        }
    }

    /// Bilinear sample at (x, y) (pixel centres at integers), `None` outside.
    fn sample(&self, x: f64, y: f64) -> Option<f32> {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        if !(x >= 0.0 && y >= 0.0 && x <= w - 1.0 && y <= h - 1.0) {
            return None;
        }
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let (i, j) = (x0 as usize, y0 as usize);
        let at = |i: usize, j: usize| {
            let (i, j) = (
                i.min(self.width as usize - 1),
                j.min(self.height as usize - 1),
            );
            self.data[j * self.width as usize + i]
        };
        let top = at(i, j) * (1.0 - fx) + at(i + 1, j) * fx;
        let bottom = at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx;
        Some(top * (1.0 - fy) + bottom * fy)
    }

    /// The threshold between the dark frame (2nd percentile) and the lit mirror (90th).
    pub(crate) fn threshold(&self) -> f32 {
        let mut v = self.data.clone();
        let at = |v: &mut Vec<f32>, q: f64| {
            let k = ((v.len() - 1) as f64 * q) as usize;
            *v.select_nth_unstable_by(k, f32::total_cmp).1
        };
        let (dark, lit) = (at(&mut v, 0.02), at(&mut v, 0.9));
        dark + LEVEL * (lit - dark)
    }

    /// Where each of [`RAYS`] rays from `centre` leaves the lit disc for good: walking in from
    /// the image's border, the first crossing above `threshold` (sub-pixel, linear). Rays whose
    /// border is still lit (the rim beyond the image) give nothing.
    pub(crate) fn rim_points(&self, centre: Point2<f64>, threshold: f32) -> Vec<Point2<f64>> {
        let inner = INNER * f64::from(self.height) / 2.0;
        (0..RAYS)
            .filter_map(|k| {
                let a = std::f64::consts::TAU * k as f64 / RAYS as f64;
                let dir = Vector2::new(a.cos(), a.sin());
                let profile: Vec<f32> = (0..)
                    .map(|n| inner + STEP * f64::from(n))
                    .map_while(|r| self.sample(centre.x + r * dir.x, centre.y + r * dir.y))
                    .collect();
                let r = crossing(&smooth(&profile), threshold)?;
                Some(centre + (inner + r) * dir)
            })
            .collect()
    }
}

/// A moving mean of [`SMOOTH`] samples (centred; the ends shorter).
fn smooth(p: &[f32]) -> Vec<f32> {
    let h = SMOOTH / 2;
    (0..p.len())
        .map(|k| {
            let window = &p[k.saturating_sub(h)..(k + h + 1).min(p.len())];
            window.iter().sum::<f32>() / window.len() as f32
        })
        .collect()
}

/// The distance along a profile (pixels from its first sample) of its outermost upward
/// crossing of `threshold` seen from the end, if its end is below it.
fn crossing(p: &[f32], threshold: f32) -> Option<f64> {
    let last = *p.last()?;
    if last >= threshold {
        return None;
    }
    let k = p.iter().rposition(|&s| s >= threshold)?;
    let (lit, dark) = (p[k], p[k + 1]);
    let f = f64::from((lit - threshold) / (lit - dark));
    Some(STEP * (k as f64 + f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crossing_is_found_from_the_outside_in() {
        // Lit, a dark patch inside (scene), lit again, then the dark frame.
        let p = [200.0, 200.0, 20.0, 20.0, 200.0, 200.0, 110.0, 20.0, 20.0];
        let r = crossing(&p, 65.0).unwrap();
        assert!((r - STEP * (6.0 + 0.5)).abs() < 1e-9, "{r}");
        assert_eq!(
            crossing(&[20.0, 200.0, 200.0], 65.0),
            None,
            "lit at the border"
        );
        assert_eq!(crossing(&[20.0, 20.0], 65.0), None, "never lit");
    }
}
