//! Camera poses from the calibrated 1D trifocal tensor: the inverse of eq. (3).
//!
//! Written by hand: no crate decomposes the planar trifocal tensor. With the calibration
//! constraints, (3) splits into ξ = e^{−iφ1}·w (w = t_y2 + i t_x2, the outputs (8)) and four
//! sums E = T111+T122, T121−T112, T211+T222, T212−T221 that are 2A(s2, c2) and 2B(c2, −s2)
//! shifted by η = e^{2iφ1}ξ, with (B, A) = (t_x1, t_y1). Requiring the two pairs to be parallel
//! leaves one trigonometric equation of degree 2 in ψ = 2φ1: at most four roots, each giving
//! eight sign variants that all reproduce the tensor. Which one is real is for the bearings to
//! say (cheirality, [`score_cheirality`]) and for continuity over time.

use super::Tensor1D;
use crate::bearing::{triangulate, BearingTriplet};
use crate::geometry::Pose2;
use nalgebra::Vector2;
use std::f64::consts::{PI, TAU};

/// The initial and current camera poses in the target frame, in units of the initial
/// camera's distance to the target (the tensor has no metric scale).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensorGeometry {
    pub initial: Pose2,
    pub current: Pose2,
}

/// (ε1, ε2, σ): the eight sign variants of one root.
const SIGNS: [(f64, f64, f64); 8] = [
    (1.0, 1.0, 1.0),
    (-1.0, 1.0, 1.0),
    (1.0, -1.0, 1.0),
    (-1.0, -1.0, 1.0),
    (1.0, 1.0, -1.0),
    (-1.0, 1.0, -1.0),
    (1.0, -1.0, -1.0),
    (-1.0, -1.0, -1.0),
];

/// Samples of ψ scanned for roots; roots closer than 360°/SCAN may merge.
const SCAN: usize = 720;

/// Where the scan starts: off every round angle, so that roots at headings users type
/// (0°, 30°, …) fall inside a scan interval and not on its ends.
const SCAN_OFFSET: f64 = 0.001_234_567;

/// |sin| of the angle between the two pairs accepted as a root where the scan shows only a
/// near-touch (noise can lift a double root off zero).
const NEAR_ROOT: f64 = 0.02;

struct Sums {
    xi: Vector2<f64>,
    e: [f64; 4],
}

impl Sums {
    fn of(t: &Tensor1D) -> Self {
        let [t111, t112, t121, t122, t211, t212, t221, t222] = t.0;
        // Each output has two expressions equal under the calibration constraints; average.
        let xi = Vector2::new(
            0.5 * (t112 + t121 + t222 - t211),
            0.5 * (t212 + t221 + t111 - t122),
        );
        let e = [t111 + t122, t121 - t112, t211 + t222, t212 - t221];
        Self { xi, e }
    }

    /// The pairs a = 2A(c2, s2) and b = 2B(c2, s2) at ψ = 2φ1.
    fn pairs(&self, psi: f64) -> (Vector2<f64>, Vector2<f64>) {
        let (s, c) = psi.sin_cos();
        let eta1 = self.xi.x * c - self.xi.y * s;
        let eta2 = self.xi.x * s + self.xi.y * c;
        let [e1, e2, e3, e4] = self.e;
        (
            Vector2::new(e2 + eta1, e1 + eta2),
            Vector2::new(e4 + eta2, -(e3 + eta1)),
        )
    }

    fn cross(&self, psi: f64) -> f64 {
        let (a, b) = self.pairs(psi);
        a.x * b.y - a.y * b.x
    }

    fn sin_angle(&self, psi: f64) -> f64 {
        let (a, b) = self.pairs(psi);
        let n = a.norm() * b.norm();
        if n > 0.0 {
            (a.x * b.y - a.y * b.x).abs() / n
        } else {
            0.0
        }
    }

    /// The roots ψ of a × b = 0, and near-roots where the pairs almost align without the
    /// sign changing (refined to the local minimum of the misalignment).
    fn roots(&self) -> Vec<f64> {
        let step = TAU / SCAN as f64;
        let at = |k: usize| SCAN_OFFSET + k as f64 * step;
        let f: Vec<f64> = (0..=SCAN).map(|k| self.cross(at(k))).collect();
        let g: Vec<f64> = (0..=SCAN).map(|k| self.sin_angle(at(k))).collect();
        let changes = |k: usize| f[k] == 0.0 || f[k].signum() != f[k + 1].signum();
        let mut roots = Vec::new();
        for k in 0..SCAN {
            let (lo, hi) = (at(k), at(k + 1));
            if changes(k) {
                roots.push(self.bisect(lo, hi, f[k]));
            } else if k > 0
                && k + 1 < SCAN
                && g[k] < g[k - 1]
                && g[k] <= g[k + 1]
                && g[k] < NEAR_ROOT
                && !changes(k - 1)
                && !changes(k + 1)
            {
                self.near_root(lo - step, hi + step, &mut roots);
            }
        }
        roots
    }

    /// Around a local minimum of the misalignment with no sign change at the scan: either two
    /// roots closer than a scan step (the sign flips at the minimum) or, under noise, a
    /// double root lifted off zero (take the minimum itself).
    fn near_root(&self, lo: f64, hi: f64, roots: &mut Vec<f64>) {
        let m = self.minimize(lo, hi);
        let (f_lo, f_m, f_hi) = (self.cross(lo), self.cross(m), self.cross(hi));
        if f_m.signum() != f_lo.signum() && f_m.signum() != f_hi.signum() {
            roots.push(self.bisect(lo, m, f_lo));
            roots.push(self.bisect(m, hi, f_m));
        } else {
            roots.push(m);
        }
    }

    /// Golden-section minimum of the misalignment on [lo, hi].
    fn minimize(&self, mut lo: f64, mut hi: f64) -> f64 {
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (a, b) = (hi - r * (hi - lo), lo + r * (hi - lo));
            if self.sin_angle(a) < self.sin_angle(b) {
                hi = b;
            } else {
                lo = a;
            }
        }
        0.5 * (lo + hi)
    }

    fn bisect(&self, mut lo: f64, mut hi: f64, f_lo: f64) -> f64 {
        let s = f_lo.signum();
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.cross(mid).signum() == s {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// The pose whose camera frame holds the target at `t` = (t_x, t_y), heading `phi`.
fn pose_from_target(t: Vector2<f64>, phi: f64) -> Pose2 {
    let (s, c) = phi.sin_cos();
    Pose2::new(-t.x * c + t.y * s, -t.x * s - t.y * c, phi)
}

impl Tensor1D {
    /// Every pair of camera poses that reproduces this tensor up to scale and sign (up to
    /// four roots × eight sign variants), scaled to a unit initial distance. Empty when the
    /// tensor is not finite or fits no geometry.
    pub fn decompose(&self) -> Vec<TensorGeometry> {
        if !self.is_finite() || self.norm() == 0.0 {
            return Vec::new();
        }
        let sums = Sums::of(&self.scaled(1.0 / self.norm()));
        let mut out = Vec::new();
        for psi in sums.roots() {
            let (a, b) = sums.pairs(psi);
            let d = if a.dot(&b) >= 0.0 { a + b } else { a - b };
            if d.norm() == 0.0 {
                continue;
            }
            let d = d.normalize();
            let phi2 = d.y.atan2(d.x);
            let t1 = Vector2::new(b.dot(&d), a.dot(&d)) * 0.5;
            let phi1 = 0.5 * psi;
            let (s1, c1) = phi1.sin_cos();
            let (x1, x2) = (sums.xi.x, sums.xi.y);
            let t2 = Vector2::new(s1 * x1 + c1 * x2, c1 * x1 - s1 * x2);
            let scale = t1.norm();
            if scale <= 0.0 || !scale.is_finite() {
                continue;
            }
            let (t1, t2) = (t1 / scale, t2 / scale);
            // The tensor is t1 ⊗ r2 + t2 ⊗ r1 (r = (cos φ, sin φ)) up to an overall sign σ:
            // flipping r1 (φ1 + π) or r2 is undone by t2 → σ·ε1·t2, t1 → σ·ε2·t1.
            for (e1, e2, sigma) in SIGNS {
                let p1 = if e1 < 0.0 { phi1 + PI } else { phi1 };
                let p2 = if e2 < 0.0 { phi2 + PI } else { phi2 };
                out.push(TensorGeometry {
                    initial: pose_from_target(t1 * (sigma * e2), wrap(p1)),
                    current: pose_from_target(t2 * (sigma * e1), wrap(p2)),
                });
            }
        }
        out
    }
}

fn wrap(a: f64) -> f64 {
    crate::geometry::wrap_angle(a)
}

/// How many triplets a geometry explains with every ray pointing at its point: the point
/// triangulated from the target and initial rays lies ahead on both, and the current ray
/// points toward it. Omnidirectional bearings are full directions, so this separates the
/// sign variants that the 1D projective tensor cannot.
pub fn score_cheirality(geometry: &TensorGeometry, triplets: &[BearingTriplet]) -> usize {
    triplets
        .iter()
        .filter(|t| {
            let Some(p) = triangulate((&Pose2::ORIGIN, t.target), (&geometry.initial, t.initial))
            else {
                return false;
            };
            if p.depths[0] <= 0.0 || p.depths[1] <= 0.0 {
                return false;
            }
            let seen = geometry.current.to_local(&p.point);
            let ray = t.current.retina();
            seen.x * ray.x + seen.y * ray.y > 0.0
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bearing::Bearing;
    use crate::geometry::wrap_angle;
    use nalgebra::Point2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_pose(rng: &mut ChaCha8Rng) -> Pose2 {
        Pose2::new(
            rng.random_range(-10.0..10.0),
            rng.random_range(-15.0..-1.0),
            rng.random_range(-3.0..3.0),
        )
    }

    fn close(a: &Pose2, b: &Pose2, tol: f64) -> bool {
        (a.x - b.x).abs() < tol && (a.y - b.y).abs() < tol && wrap_angle(a.phi - b.phi).abs() < tol
    }

    fn scaled(p: &Pose2, k: f64) -> Pose2 {
        Pose2::new(p.x * k, p.y * k, p.phi)
    }

    /// Near a double root (nearly collinear centres, or an initial and current camera close
    /// together) the root is located only to ~1e-3 rad: the refinement against the bearings
    /// (`refine_three_view`) takes it from there.
    const NEAR_DOUBLE: f64 = 5e-3;

    #[test]
    fn every_candidate_reproduces_the_tensor_and_the_truth_is_among_them() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..300 {
            let (p1, p2) = (random_pose(&mut rng), random_pose(&mut rng));
            let t = Tensor1D::from_poses(&p1, &p2);
            let candidates = t.decompose();
            let k = 1.0 / p1.distance_to_origin();
            let truth = (scaled(&p1, k), scaled(&p2, k));
            assert!(
                candidates
                    .iter()
                    .any(|g| close(&g.initial, &truth.0, NEAR_DOUBLE)
                        && close(&g.current, &truth.1, NEAR_DOUBLE)),
                "truth {truth:?} not among {candidates:?}"
            );
            let unit = t.scaled(1.0 / t.norm());
            for g in &candidates {
                let r = Tensor1D::from_poses(&g.initial, &g.current);
                let r = r.scaled(1.0 / r.norm());
                let same = (0..8).all(|i| (r.0[i] - unit.0[i]).abs() < NEAR_DOUBLE);
                let opposite = (0..8).all(|i| (r.0[i] + unit.0[i]).abs() < NEAR_DOUBLE);
                assert!(same || opposite, "{g:?} does not reproduce the tensor");
            }
        }
    }

    #[test]
    fn cheirality_keeps_the_truth_on_top() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for _ in 0..200 {
            let (p1, p2) = (random_pose(&mut rng), random_pose(&mut rng));
            let points: Vec<Point2<f64>> = (0..30)
                .map(|_| Point2::new(rng.random_range(-12.0..12.0), rng.random_range(-22.0..8.0)))
                .collect();
            let triplets: Vec<BearingTriplet> = points
                .iter()
                .map(|p| {
                    BearingTriplet::new(
                        Bearing::of_point(&p1, p),
                        Bearing::of_point(&p2, p),
                        Bearing::of_point(&Pose2::ORIGIN, p),
                    )
                })
                .collect();
            let candidates = Tensor1D::from_poses(&p1, &p2).decompose();
            let best = candidates
                .iter()
                .map(|g| score_cheirality(g, &triplets))
                .max()
                .unwrap();
            let k = 1.0 / p1.distance_to_origin();
            let winners: Vec<_> = candidates
                .iter()
                .filter(|g| score_cheirality(g, &triplets) == best)
                .collect();
            assert!(winners
                .iter()
                .any(|g| close(&g.initial, &scaled(&p1, k), NEAR_DOUBLE)));
            assert!(winners.len() <= 2, "{} winners", winners.len());
        }
    }

    #[test]
    fn a_non_finite_tensor_has_no_geometry() {
        assert!(Tensor1D([f64::NAN; 8]).decompose().is_empty());
        assert!(Tensor1D([0.0; 8]).decompose().is_empty());
    }
}
