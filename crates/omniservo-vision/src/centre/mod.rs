//! The projection centre of a catadioptric camera from its images: the centre of the
//! mirror's outer rim, a circle fit to where the lit disc meets the dark frame (issue "Your
//! camera as you calibrated it", item 4, offline). A centre a few pixels off is the one
//! calibration fault the robust law does not absorb (docs/robust-law.md), and the rim is in
//! every image the camera takes.
//!
//! The rim's centre is the principal point only as far as the mirror is centred on the
//! lens; on the real VMR and Mei sets it lands within a few pixels of OpenCV's calibrated
//! centre (tests/centre.rs in the command line crate).

mod circle;
mod rim;

pub use circle::{fit as fit_circle, Circle};

use image::GrayImage;
use nalgebra::Point2;
use thiserror::Error;

/// Rim points needed for a fit.
const MIN_POINTS: usize = 40;

/// Rounds of casting rays from the last fit's centre.
const ROUNDS: usize = 3;

/// Largest root-mean-square distance of the rim's points from their circle, pixels: past it
/// they are not one rim (a dark mount ring with a lit lens barrel beyond it, a frame that is
/// not dark), and no centre is given rather than a wrong one.
pub const MAX_RIM_RMS: f64 = 2.0;

/// Why no centre came out.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CentreError {
    #[error("no images")]
    NoImages,
    #[error("image {index} is {got:?} pixels, the first is {expected:?}")]
    SizeMismatch {
        index: usize,
        got: (u32, u32),
        expected: (u32, u32),
    },
    #[error("no mirror rim found: {found} edge points where the lit disc meets a dark frame (at least {needed} needed); is this a catadioptric image with its rim inside the frame?")]
    NoRim { found: usize, needed: usize },
    #[error("the rim's edge points fit no circle")]
    NoCircle,
    #[error("the edge points are not one circle (rms {rms:.1} px over {points} points, at most {MAX_RIM_RMS} px): the frame around the mirror is not dark all round")]
    NotOneCircle { rms: f64, points: usize },
}

/// The centre estimate and how sure it is.
#[derive(Debug, Clone, PartialEq)]
pub struct CentreEstimate {
    /// The rim circle fitted to the mean of the images.
    pub rim: Circle,
    /// One standard deviation of the centre, pixels: the fit's own, or the scatter of the
    /// centres fitted to each image alone over √(images), whichever is larger.
    pub sigma: [f64; 2],
    /// The centre fitted to each image alone (several images).
    pub per_image: Vec<Point2<f64>>,
}

impl CentreEstimate {
    pub fn centre(&self) -> Point2<f64> {
        self.rim.centre
    }
}

/// The rim centre of `images` (all of one size), starting from `guess` (the image's centre
/// if `None`).
pub fn estimate_centre(
    images: &[GrayImage],
    guess: Option<Point2<f64>>,
) -> Result<CentreEstimate, CentreError> {
    let first = images.first().ok_or(CentreError::NoImages)?;
    let expected = first.dimensions();
    if let Some((index, im)) = images
        .iter()
        .enumerate()
        .find(|(_, im)| im.dimensions() != expected)
    {
        return Err(CentreError::SizeMismatch {
            index,
            got: im.dimensions(),
            expected,
        });
    }
    let all: Vec<&GrayImage> = images.iter().collect();
    let (w, h) = expected;
    let start = guess.unwrap_or(Point2::new(
        f64::from(w) / 2.0 - 0.5,
        f64::from(h) / 2.0 - 0.5,
    ));
    let rim = rim_circle(&all, start)?;
    let per_image: Vec<Point2<f64>> = if images.len() > 1 {
        all.iter()
            .filter_map(|im| rim_circle(std::slice::from_ref(im), rim.centre).ok())
            .map(|c| c.centre)
            .collect()
    } else {
        Vec::new()
    };
    let mut sigma = rim.sigma;
    if per_image.len() > 1 {
        let n = per_image.len() as f64;
        for (k, s) in sigma.iter_mut().enumerate() {
            let mean = per_image.iter().map(|p| p[k]).sum::<f64>() / n;
            let var = per_image.iter().map(|p| (p[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
            *s = s.max((var / n).sqrt());
        }
    }
    Ok(CentreEstimate {
        rim,
        sigma,
        per_image,
    })
}

/// The rim circle of the mean of `images`, rays cast from `start` and then from each fit.
fn rim_circle(images: &[&GrayImage], start: Point2<f64>) -> Result<Circle, CentreError> {
    let mean = rim::MeanImage::new(images);
    let threshold = mean.threshold();
    let mut centre = start;
    let mut circle = None;
    for _ in 0..ROUNDS {
        let points = mean.rim_points(centre, threshold);
        if points.len() < MIN_POINTS {
            return Err(CentreError::NoRim {
                found: points.len(),
                needed: MIN_POINTS,
            });
        }
        let c = fit_circle(&points).ok_or(CentreError::NoCircle)?;
        let inside = |p: &Point2<f64>| {
            (0.0..f64::from(mean.width)).contains(&p.x)
                && (0.0..f64::from(mean.height)).contains(&p.y)
        };
        if !inside(&c.centre) {
            return Err(CentreError::NoCircle);
        }
        centre = c.centre;
        circle = Some(c);
    }
    let circle = circle.ok_or(CentreError::NoCircle)?;
    if circle.rms > MAX_RIM_RMS {
        return Err(CentreError::NotOneCircle {
            rms: circle.rms,
            points: circle.points,
        });
    }
    Ok(circle)
}
