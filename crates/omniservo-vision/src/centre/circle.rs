//! A circle through edge points: the algebraic fit (Kåsa) as a start, then geometric least
//! squares (Gauss–Newton on the distances) with outliers trimmed at 3 robust σ. Written here:
//! a three-parameter fit is a few lines, and no maintained crate fits circles with the
//! covariance we report.

use nalgebra::{Matrix3, Point2, Vector3};

/// A fitted circle and how well the points pin it down.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub centre: Point2<f64>,
    pub radius: f64,
    /// One standard deviation of the centre's coordinates, pixels (from the residuals and
    /// the fit's normal matrix; the points' errors taken as independent).
    pub sigma: [f64; 2],
    /// Root-mean-square distance of the kept points from the circle, pixels.
    pub rms: f64,
    /// Points kept after trimming.
    pub points: usize,
}

/// Geometric refinements after each trim.
const ITERATIONS: usize = 10;

/// Trim-and-refit rounds.
const TRIMS: usize = 5;

/// The circle through `points`, `None` with fewer than 5 points or a degenerate spread (all
/// on a line, or nearly one point).
pub fn fit(points: &[Point2<f64>]) -> Option<Circle> {
    let mut kept: Vec<Point2<f64>> = points.to_vec();
    let (mut c, mut r) = least_median(&kept).or_else(|| algebraic(&kept))?;
    for _ in 0..TRIMS {
        (c, r) = geometric(&kept, c, r)?;
        let mut res: Vec<f64> = kept.iter().map(|p| ((p - c).norm() - r).abs()).collect();
        res.sort_by(f64::total_cmp);
        let limit = (3.0 * 1.4826 * res[res.len() / 2]).max(0.25);
        let before = kept.len();
        kept.retain(|p| ((p - c).norm() - r).abs() <= limit);
        if kept.len() < 5 {
            return None;
        }
        if kept.len() == before {
            break;
        }
    }
    let (c, r) = geometric(&kept, c, r)?;
    let (jtj, ss) = normal_matrix(&kept, c, r);
    let dof = (kept.len() as f64 - 3.0).max(1.0);
    let cov = jtj.try_inverse()? * (ss / dof);
    let sigma = [cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt()];
    let circle = Circle {
        centre: c,
        radius: r,
        sigma,
        rms: (ss / kept.len() as f64).sqrt(),
        points: kept.len(),
    };
    let finite = c.coords.iter().chain(&sigma).all(|x| x.is_finite()) && r.is_finite();
    (finite && r > 0.0).then_some(circle)
}

/// Circles through three points drawn by a fixed sequence ([`SAMPLES`] of them).
const SAMPLES: usize = 300;

/// The circle through three of the points with the least median distance to the others
/// (least median of squares): a start that up to half the points being wrong (a dark object
/// reflected at the rim, the scene inside) does not move.
fn least_median(points: &[Point2<f64>]) -> Option<(Point2<f64>, f64)> {
    let n = points.len();
    if n < 5 {
        return None;
    }
    let mut s: u64 = 0x5eed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 33) as usize) % n
    };
    let mut res = Vec::with_capacity(n);
    let mut best: Option<(f64, Point2<f64>, f64)> = None;
    for _ in 0..SAMPLES {
        let Some((c, r)) = through(points[next()], points[next()], points[next()]) else {
            continue;
        };
        res.clear();
        res.extend(points.iter().map(|p| ((p - c).norm() - r).abs()));
        let median = *res.select_nth_unstable_by(n / 2, f64::total_cmp).1;
        if best.is_none_or(|b| median < b.0) {
            best = Some((median, c, r));
        }
    }
    best.map(|(_, c, r)| (c, r))
}

/// The circle through three points, `None` when they are (nearly) collinear.
fn through(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>) -> Option<(Point2<f64>, f64)> {
    let (ab, ac) = (b - a, c - a);
    let d = 2.0 * (ab.x * ac.y - ab.y * ac.x);
    if d.abs() < 1e-9 * ab.norm_squared().max(ac.norm_squared()) {
        return None;
    }
    let (b2, c2) = (ab.norm_squared(), ac.norm_squared());
    let o = nalgebra::Vector2::new(ac.y * b2 - ab.y * c2, ab.x * c2 - ac.x * b2) / d;
    Some((a + o, o.norm()))
}

/// Kåsa's fit: x² + y² + D x + E y + F = 0 in least squares, coordinates taken about the
/// points' mean (conditioning).
fn algebraic(points: &[Point2<f64>]) -> Option<(Point2<f64>, f64)> {
    if points.len() < 5 {
        return None;
    }
    let mean = points
        .iter()
        .fold(Vector3::zeros(), |m, p| m + p.coords.push(1.0))
        / points.len() as f64;
    let o = Point2::new(mean.x, mean.y);
    let (mut ata, mut atb) = (Matrix3::zeros(), Vector3::zeros());
    for p in points {
        let d = p - o;
        let row = Vector3::new(d.x, d.y, 1.0);
        ata += row * row.transpose();
        atb += row * -(d.x * d.x + d.y * d.y);
    }
    let s = ata.lu().solve(&atb)?;
    let c = Point2::new(-s.x / 2.0, -s.y / 2.0);
    let r2 = c.coords.norm_squared() - s.z;
    (r2 > 0.0 && r2.is_finite()).then(|| (o + c.coords, r2.sqrt()))
}

/// Gauss–Newton on the distances |p − c| − r from (c, r).
fn geometric(points: &[Point2<f64>], mut c: Point2<f64>, mut r: f64) -> Option<(Point2<f64>, f64)> {
    for _ in 0..ITERATIONS {
        let (mut jtj, mut jtr) = (Matrix3::zeros(), Vector3::zeros());
        for p in points {
            let d = p - c;
            let n = d.norm();
            if n == 0.0 {
                continue;
            }
            let j = Vector3::new(-d.x / n, -d.y / n, -1.0);
            jtj += j * j.transpose();
            jtr += j * (n - r);
        }
        let step = jtj.lu().solve(&-jtr)?;
        c += step.xy();
        r += step.z;
        if step.norm() < 1e-10 {
            break;
        }
    }
    (c.coords.iter().all(|x| x.is_finite()) && r.is_finite()).then_some((c, r))
}

/// JᵀJ of the distances at (c, r), and their sum of squares.
fn normal_matrix(points: &[Point2<f64>], c: Point2<f64>, r: f64) -> (Matrix3<f64>, f64) {
    let (mut jtj, mut ss) = (Matrix3::zeros(), 0.0);
    for p in points {
        let d = p - c;
        let n = d.norm().max(f64::MIN_POSITIVE);
        let j = Vector3::new(-d.x / n, -d.y / n, -1.0);
        jtj += j * j.transpose();
        ss += (n - r).powi(2);
    }
    (jtj, ss)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_circle(c: Point2<f64>, r: f64, n: usize, arc: f64) -> Vec<Point2<f64>> {
        (0..n)
            .map(|k| {
                let a = arc * k as f64 / n as f64;
                c + r * nalgebra::Vector2::new(a.cos(), a.sin())
            })
            .collect()
    }

    #[test]
    fn exact_points_give_the_circle() {
        let c = Point2::new(515.4, 384.7);
        for arc in [std::f64::consts::TAU, 1.0] {
            let f = fit(&on_circle(c, 420.0, 200, arc)).unwrap();
            assert!((f.centre - c).norm() < 1e-8, "{arc}: {f:?}");
            assert!((f.radius - 420.0).abs() < 1e-8);
            assert!(f.rms < 1e-9 && f.sigma[0] < 1e-8);
        }
    }

    /// Noise of 0.5 px: the centre within 4σ of the truth, σ near its predicted value
    /// (σ_r √(2/n) for a full circle), and wild points trimmed.
    #[test]
    fn noisy_points_with_outliers() {
        let c = Point2::new(300.0, 250.0);
        let mut p = on_circle(c, 200.0, 720, std::f64::consts::TAU);
        let mut s = 7u64;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for (k, q) in p.iter_mut().enumerate() {
            let g: f64 = (0..12).map(|_| next()).sum::<f64>() - 6.0;
            let out = if k % 25 == 0 { 40.0 } else { 0.0 };
            *q = c + (*q - c) * (1.0 + (0.5 * g + out) / 200.0);
        }
        let f = fit(&p).unwrap();
        let predicted = 0.5 * (2.0f64 / 691.0).sqrt();
        assert!(
            (f.centre - c).norm() < 4.0 * predicted * 2f64.sqrt(),
            "{f:?}"
        );
        assert!(
            (f.sigma[0] / predicted - 1.0).abs() < 0.2,
            "{f:?} vs {predicted}"
        );
        assert!(f.points <= 720 - 28, "{}", f.points);
    }

    #[test]
    fn degenerate_points_give_nothing() {
        let line: Vec<Point2<f64>> = (0..50)
            .map(|k| Point2::new(k as f64, 2.0 * k as f64))
            .collect();
        assert!(fit(&line).is_none());
        assert!(fit(&line[..3]).is_none());
        assert!(fit(&[Point2::new(1.0, 1.0); 40]).is_none());
    }
}
