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

/// Exhaustive search (ψ in 0.25° steps; for each, the α stabbing most tolerance intervals):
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
    let mut best: Option<(usize, f64, f64)> = None;
    for s in 0..steps {
        let psi = std::f64::consts::TAU * s as f64 / steps as f64;
        let (count, alpha) = best_direction(a, b, psi, threshold);
        if best.is_none_or(|(c, _, _)| count > c) {
            best = Some((count, psi, alpha));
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
    let (mut depth, mut best, mut at) = (0i32, 0i32, 0.0);
    for (x, d) in events {
        depth += d;
        if depth > best {
            (best, at) = (depth, x);
        }
    }
    (always + best as usize, at)
}
