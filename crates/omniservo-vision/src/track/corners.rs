use super::image32::Image32;
use nalgebra::Point2;

/// Parameters of the Shi–Tomasi detector.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct CornerParams {
    /// How many corners at most.
    pub max_corners: usize,
    /// Smallest accepted response, as a fraction of the strongest.
    pub quality: f64,
    /// Smallest distance between two corners, pixels.
    pub min_distance: f64,
    /// Half-size of the structure-tensor window.
    pub half_window: usize,
}

impl Default for CornerParams {
    fn default() -> Self {
        Self {
            max_corners: 100,
            quality: 0.05,
            min_distance: 12.0,
            half_window: 2,
        }
    }
}

/// Shi–Tomasi corners (smaller eigenvalue of the structure tensor), strongest first, at
/// least `min_distance` apart, only where `valid` accepts the pixel (the mirror's region).
pub fn shi_tomasi(
    img: &Image32,
    params: &CornerParams,
    valid: impl Fn(f64, f64) -> bool,
) -> Vec<Point2<f64>> {
    let (w, h, r) = (img.width, img.height, params.half_window as isize);
    let at = |x: usize, y: usize| f64::from(img.data[y * w + x]);
    let mut scored = Vec::new();
    for y in 2 + r as usize..h - 2 - r as usize {
        for x in 2 + r as usize..w - 2 - r as usize {
            if !valid(x as f64, y as f64) {
                continue;
            }
            let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
            for dy in -r..=r {
                for dx in -r..=r {
                    let (px, py) = ((x as isize + dx) as usize, (y as isize + dy) as usize);
                    let gx = 0.5 * (at(px + 1, py) - at(px - 1, py));
                    let gy = 0.5 * (at(px, py + 1) - at(px, py - 1));
                    sxx += gx * gx;
                    syy += gy * gy;
                    sxy += gx * gy;
                }
            }
            let tr = 0.5 * (sxx + syy);
            let lmin = tr - (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
            if lmin > 0.0 {
                scored.push((lmin, x, y));
            }
        }
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let best = scored.first().map_or(0.0, |s| s.0);
    let mut out: Vec<Point2<f64>> = Vec::new();
    let d2 = params.min_distance * params.min_distance;
    for (s, x, y) in scored {
        if s < params.quality * best || out.len() >= params.max_corners {
            break;
        }
        let p = Point2::new(x as f64, y as f64);
        if out.iter().all(|q| (q - p).norm_squared() >= d2) {
            out.push(p);
        }
    }
    out
}
