use crate::track::Pyramid;
use nalgebra::{Point2, Vector2};

/// How patches are sampled.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct DescriptorParams {
    /// Samples per side of the patch.
    pub grid: usize,
    /// Spacing of the samples at scale 1, pixels.
    pub spacing: f64,
    /// The scales at which each corner is described (1 = the spacing above).
    pub scales: Vec<f64>,
}

impl Default for DescriptorParams {
    fn default() -> Self {
        Self {
            grid: 10,
            spacing: 4.0,
            scales: vec![0.71, 1.0, 1.41, 2.0, 2.83],
        }
    }
}

/// A corner's patches, one per scale: zero-mean, unit-norm samples on a grid whose axes are
/// the tangential and radial directions at the corner. `None` where the patch is flat or
/// leaves the image.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptor {
    pub position: Point2<f64>,
    pub patches: Vec<Option<Vec<f32>>>,
    /// The scale of each patch.
    pub scales: Vec<f64>,
}

/// Describes `corners` of the image behind `pyramid`, whose projection centre is `centre`.
pub fn describe(
    pyramid: &Pyramid,
    centre: Point2<f64>,
    corners: &[Point2<f64>],
    p: &DescriptorParams,
) -> Vec<Descriptor> {
    corners
        .iter()
        .map(|&c| Descriptor {
            position: c,
            patches: p
                .scales
                .iter()
                .map(|&s| patch(pyramid, centre, c, s * p.spacing, p.grid))
                .collect(),
            scales: p.scales.clone(),
        })
        .collect()
}

/// One patch with samples `step` level-0 pixels apart, read from the pyramid level whose
/// blur suits that spacing.
fn patch(
    pyramid: &Pyramid,
    centre: Point2<f64>,
    at: Point2<f64>,
    step: f64,
    grid: usize,
) -> Option<Vec<f32>> {
    let radial: Vector2<f64> = (at - centre).try_normalize(1.0)?;
    let tangential = Vector2::new(-radial.y, radial.x);
    let level = (step.log2().floor().max(0.0) as usize).min(pyramid.levels.len() - 1);
    let img = &pyramid.levels[level];
    let scale = f64::from(1u32 << level);
    let half = (grid as f64 - 1.0) / 2.0;
    let reach = step * half * std::f64::consts::SQRT_2 / scale + 2.0;
    let (x0, y0) = (at.x / scale, at.y / scale);
    if !img.inside(x0, y0, reach) {
        return None;
    }
    let mut v: Vec<f32> = Vec::with_capacity(grid * grid);
    for j in 0..grid {
        for i in 0..grid {
            let d = (tangential * (i as f64 - half) + radial * (j as f64 - half)) * (step / scale);
            v.push(img.sample(x0 + d.x, y0 + d.y) as f32);
        }
    }
    let mean = v.iter().sum::<f32>() / v.len() as f32;
    v.iter_mut().for_each(|x| *x -= mean);
    let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    // A patch with less than ~2 gray levels of contrast per sample carries no identity.
    if norm < 2.0 * (v.len() as f32).sqrt() {
        return None;
    }
    v.iter_mut().for_each(|x| *x /= norm);
    Some(v)
}
