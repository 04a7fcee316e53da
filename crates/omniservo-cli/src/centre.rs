//! `omniservo centre IMAGES…`: the projection centre of a catadioptric camera estimated
//! from its images (the mirror rim's centre, `omniservo_vision::centre`), to check or replace
//! a calibration's. Pixel (0, 0) is the top-left pixel's centre, as everywhere in omniservo.

use crate::args::CentreArgs;
use crate::error::CliError;
use nalgebra::Point2;
use omniservo_vision::centre::{estimate_centre, CentreEstimate};

pub fn run(a: &CentreArgs) -> Result<(), CliError> {
    let images = crate::track::load(&a.images)?;
    let guess = a.guess.map(|[u, v]| Point2::new(u, v));
    let e = estimate_centre(&images, guess).map_err(|e| CliError::bad(e.to_string()))?;
    if a.json {
        crate::outln!("{}", json(&e, images.len()));
    } else {
        crate::outln!("{}", text(&e, images.len()).trim_end());
    }
    Ok(())
}

fn json(e: &CentreEstimate, images: usize) -> serde_json::Value {
    let c = e.centre();
    serde_json::json!({
        "centre": [c.x, c.y],
        "sigma": e.sigma,
        "radius": e.rim.radius,
        "rms_px": e.rim.rms,
        "points": e.rim.points,
        "images": images,
        "per_image": e.per_image.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
    })
}

fn text(e: &CentreEstimate, images: usize) -> String {
    let c = e.centre();
    let mut s = format!(
        "centre: {:.2}, {:.2} px (σ {:.2}, {:.2})\nrim: radius {:.1} px, {} edge points, rms {:.2} px\nimages: {images}\n",
        c.x, c.y, e.sigma[0], e.sigma[1], e.rim.radius, e.rim.points, e.rim.rms
    );
    if let Some(range) = spread(&e.per_image) {
        s.push_str(&range);
    }
    s
}

/// The range of the per-image centres, one line.
fn spread(centres: &[Point2<f64>]) -> Option<String> {
    let range = |k: usize| {
        let v = centres.iter().map(|p| p[k]);
        let lo = v.clone().fold(f64::INFINITY, f64::min);
        (lo, v.fold(f64::NEG_INFINITY, f64::max))
    };
    (centres.len() > 1).then(|| {
        let ((u0, u1), (v0, v1)) = (range(0), range(1));
        format!("each image alone: u {u0:.1}–{u1:.1}, v {v0:.1}–{v1:.1} px\n")
    })
}
