use nalgebra::{Rotation3, Vector3};

/// The planar two-view geometry that most matches agree with: the rotation ψ about the
/// vertical axis and the direction α of the horizontal translation, with the matches that
/// fit it. A robot on a floor has three degrees of freedom between two images, so a match of
/// unit rays a (first image) and b (second) must satisfy b · (t × R(ψ) a) = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarMotion {
    pub psi: f64,
    pub alpha: f64,
    pub inliers: Vec<bool>,
}

/// Exhaustive search (ψ in 0.25° steps; for each, the α stabbing most tolerance intervals,
/// scored by the MSAC cost):
/// no sampling, deterministic, and cheap for the few hundred matches of two images.
/// `threshold` bounds |b · (t̂ × R a)| (≈ the angular error in radians). `None` with fewer
/// than three matches.
pub fn planar_motion(
    a: &[Vector3<f64>],
    b: &[Vector3<f64>],
    threshold: f64,
) -> Option<PlanarMotion> {
    if a.len() != b.len() || a.len() < 3 {
        return None;
    }
    let steps = 1440;
    // MSAC cost Σ min(r², thr²) at the best direction of each ψ: among equal counts it
    // prefers the tighter fit, so the estimate sits inside the plateau, not at its edge.
    let cost = |psi: f64, alpha: f64| -> f64 {
        residuals(a, b, psi, alpha)
            .map(|r| r.min(threshold).powi(2))
            .sum()
    };
    let mut best: Option<(f64, f64, f64)> = None;
    for s in 0..steps {
        let psi = std::f64::consts::TAU * s as f64 / steps as f64;
        let (_, alpha) = best_direction(a, b, psi, threshold);
        let c = cost(psi, alpha);
        if best.is_none_or(|(b, _, _)| c < b) {
            best = Some((c, psi, alpha));
        }
    }
    let (_, psi, alpha) = best?;
    let inliers = residuals(a, b, psi, alpha)
        .map(|r| r <= threshold)
        .collect();
    Some(PlanarMotion {
        psi,
        alpha,
        inliers,
    })
}

/// n = R(ψ) a × b for every match: the constraint is n · t̂ = 0.
fn normals<'a>(
    a: &'a [Vector3<f64>],
    b: &'a [Vector3<f64>],
    psi: f64,
) -> impl Iterator<Item = Vector3<f64>> + 'a {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), psi);
    a.iter().zip(b).map(move |(a, b)| (r * a).cross(b))
}

fn residuals<'a>(
    a: &'a [Vector3<f64>],
    b: &'a [Vector3<f64>],
    psi: f64,
    alpha: f64,
) -> impl Iterator<Item = f64> + 'a {
    let t = Vector3::new(alpha.cos(), alpha.sin(), 0.0);
    normals(a, b, psi).map(move |n| n.dot(&t).abs())
}

/// The translation direction (mod π) inside the most tolerance intervals at rotation ψ.
fn best_direction(
    a: &[Vector3<f64>],
    b: &[Vector3<f64>],
    psi: f64,
    threshold: f64,
) -> (usize, f64) {
    use std::f64::consts::{FRAC_PI_2, PI};
    // |n_xy| |cos(α − β)| ≤ threshold: α within w of β + π/2 (mod π).
    let mut events: Vec<(f64, i32)> = Vec::with_capacity(4 * a.len());
    let mut always = 0;
    for n in normals(a, b, psi) {
        let m = n.x.hypot(n.y);
        if m <= threshold {
            always += 1;
            continue;
        }
        let w = (threshold / m).asin();
        let centre = (n.y.atan2(n.x) + FRAC_PI_2).rem_euclid(PI);
        let (lo, hi) = (centre - w, centre + w);
        // Split intervals that wrap around [0, π).
        for (l, h) in [(lo, hi), (lo + PI, hi + PI), (lo - PI, hi - PI)] {
            let (l, h) = (l.max(0.0), h.min(PI));
            if l < h {
                events.push((l, 1));
                events.push((h, -1));
            }
        }
    }
    events.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)));
    // The middle of the deepest stretch, not its edge, so that the fit is centred.
    let (mut depth, mut best, mut at) = (0i32, 0i32, 0.0);
    for (k, &(x, d)) in events.iter().enumerate() {
        depth += d;
        if depth > best {
            let end = events.get(k + 1).map_or(x, |e| e.0);
            (best, at) = (depth, 0.5 * (x + end));
        }
    }
    (always + best as usize, at)
}
