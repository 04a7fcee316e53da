use nalgebra::{Point2, Vector3};
use omniservo::{Camera, CameraModel};
use rayon::prelude::*;

use super::lanes::LANES;

/// The robot-frame unit rays through every pixel corner (u − ½, v − ½) of a camera, `None`
/// outside the mirror: the inverse camera model evaluated once instead of per frame.
#[derive(Debug, Clone)]
pub struct RayTable {
    pub camera: Camera,
    /// x is NaN where unlit: 24 bytes a corner instead of an `Option`'s 32 (a frame reads
    /// the table, 19 MB at 1024×768, from memory).
    rays: Vec<[f64; 3]>,
    /// Corners a row of `rays` holds (the image's width + 1), and pixels a row of `dark`.
    stride: usize,
    width: usize,
    /// Pixels none of whose sub-samples can be lit (all corners and the centre unlit, and
    /// the centre farther than two pixels from any lit corner's pixel).
    dark: Vec<bool>,
    /// Sub-samples per pixel side the rim rays and weights are for.
    pub samples: u32,
    /// The corners' bilinear weights at the sub-samples, [`LANES`] sub-samples a chunk.
    pub weights: Vec<WeightLanes>,
    /// The sub-sample rays of the pixels at the mirror's rim (some corner unlit, the pixel
    /// not dark), through the exact model: rays between unlit corners cannot be blended.
    rim: Rim,
}

/// A rim pixel and its sub-sample rays, `None` where unlit.
type RimPixel = ((u32, u32), Vec<Option<Vector3<f64>>>);

/// The sub-sample rays of the rim's pixels, row by row: a row's pixels by column, `per`
/// rays each; found by a search in the row (a hash of every lookup cost 4 % of a study).
#[derive(Debug, Clone)]
struct Rim {
    /// Row v's pixels are `cols[rows[v]..rows[v + 1]]`.
    rows: Vec<usize>,
    cols: Vec<u32>,
    rays: Vec<Option<Vector3<f64>>>,
    per: usize,
}

impl Rim {
    /// From the rim's pixels (row by row, by column in a row) and their rays.
    fn new(height: u32, per: usize, pixels: Vec<RimPixel>) -> Self {
        let mut rows = vec![0; height as usize + 1];
        for ((_, v), _) in &pixels {
            rows[*v as usize + 1] += 1;
        }
        for v in 0..height as usize {
            rows[v + 1] += rows[v];
        }
        let cols = pixels.iter().map(|((u, _), _)| *u).collect();
        let rays = pixels.into_iter().flat_map(|(_, rays)| rays).collect();
        Self {
            rows,
            cols,
            rays,
            per,
        }
    }

    fn get(&self, u: u32, v: u32) -> Option<&[Option<Vector3<f64>>]> {
        let (start, end) = (*self.rows.get(v as usize)?, *self.rows.get(v as usize + 1)?);
        let i = start + self.cols[start..end].binary_search(&u).ok()?;
        Some(&self.rays[i * self.per..(i + 1) * self.per])
    }
}

impl RayTable {
    pub fn new(model: &Camera, samples: u32) -> Self {
        let (w, h) = model.size();
        let projector = &model.projector();
        let rays: Vec<[f64; 3]> = (0..=h)
            .into_par_iter()
            .flat_map_iter(|v| {
                (0..=w).map(move |u| {
                    let px = Point2::new(f64::from(u) - 0.5, f64::from(v) - 0.5);
                    projector
                        .unproject(&px)
                        .map_or([f64::NAN; 3], |r| [r.x, r.y, r.z])
                })
            })
            .collect();
        let stride = (w + 1) as usize;
        let lit = |u: i64, v: i64| {
            (0..=w as i64).contains(&u)
                && (0..=h as i64).contains(&v)
                && !rays[v as usize * stride + u as usize][0].is_nan()
        };
        // A pixel is dark when no corner within two pixels is lit: the mirror's rim is smooth
        // at that scale, so no sub-sample of it can be.
        let dark: Vec<bool> = (0..h as i64)
            .into_par_iter()
            .flat_map_iter(|v| (0..w as i64).map(move |u| (u, v)))
            .map(|(u, v)| !(-2..=3).any(|dv| (-2..=3).any(|du| lit(u + du, v + dv))))
            .collect();
        let rim_pixel = |&(u, v): &(u32, u32)| {
            let corner = |du: u32, dv: u32| lit(i64::from(u + du), i64::from(v + dv));
            let inside = corner(0, 0) && corner(1, 0) && corner(0, 1) && corner(1, 1);
            !(inside || dark[(v * w + u) as usize])
        };
        let rim: Vec<_> = (0..h)
            .into_par_iter()
            .flat_map_iter(|v| (0..w).map(move |u| (u, v)))
            .filter(rim_pixel)
            .map(|(u, v)| {
                let rays = super::sub_samples(samples)
                    .map(|(a, b)| {
                        let px = Point2::new(f64::from(u) + a - 0.5, f64::from(v) + b - 0.5);
                        projector.unproject(&px).map(|r| r.into_inner())
                    })
                    .collect();
                ((u, v), rays)
            })
            .collect();
        Self {
            camera: model.clone(),
            stride,
            width: w as usize,
            rays,
            dark,
            samples,
            weights: WeightLanes::of(samples),
            rim: Rim::new(h, (samples * samples) as usize, rim),
        }
    }

    /// The sub-sample rays of a pixel at the mirror's rim, `None` where unlit.
    pub fn rim(&self, u: u32, v: u32) -> Option<&[Option<Vector3<f64>>]> {
        self.rim.get(u, v)
    }

    /// The ray through corner (u − ½, v − ½).
    pub fn ray(&self, u: u32, v: u32) -> Option<Vector3<f64>> {
        let r = self.rays[v as usize * self.stride + u as usize];
        (!r[0].is_nan()).then(|| Vector3::from(r))
    }

    /// The rays through corners (u .. u + n, v), NaN where unlit (as the table holds them).
    pub fn row(&self, u: u32, v: u32, n: usize) -> &[[f64; 3]] {
        let start = v as usize * self.stride + u as usize;
        &self.rays[start..start + n]
    }

    /// The four corner rays of pixel (u, v) (top-left, top-right, bottom-left, bottom-right)
    /// when all are inside the mirror.
    pub fn corners(&self, u: u32, v: u32) -> Option<[Vector3<f64>; 4]> {
        Some([
            self.ray(u, v)?,
            self.ray(u + 1, v)?,
            self.ray(u, v + 1)?,
            self.ray(u + 1, v + 1)?,
        ])
    }

    /// Whether pixel (u, v) is certainly unlit.
    pub fn dark(&self, u: u32, v: u32) -> bool {
        self.dark[v as usize * self.width + u as usize]
    }
}

/// The four corners' bilinear weights at [`LANES`] sub-samples (`w[m][l]`: corner m's in
/// lane l), `live` of them real: the spare lanes of a pixel's last chunk repeat its last
/// sub-sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightLanes {
    pub w: [[f64; LANES]; 4],
    pub live: usize,
}

impl WeightLanes {
    /// The chunks of an n × n supersampling, its sub-samples in order.
    fn of(samples: u32) -> Vec<Self> {
        let all: Vec<[f64; 4]> = super::sub_samples(samples)
            .map(|(a, b)| super::bilinear_weights(a, b))
            .collect();
        all.chunks(LANES)
            .map(|chunk| Self {
                w: std::array::from_fn(|m| {
                    std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)][m])
                }),
                live: chunk.len(),
            })
            .collect()
    }
}
