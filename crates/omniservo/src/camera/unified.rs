use super::CameraModel;
use nalgebra::{Matrix2, Matrix2x3, Point2, Rotation2, Unit, Vector2, Vector3};
use std::f64::consts::FRAC_PI_2;

/// How the image axes sit on the robot: the image is rotated by `rotation` (radians,
/// counter-clockwise seen from above) about the principal point, then optionally mirrored
/// (u → −u). Identity: image u along the robot's right, image v along its forward axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct ImageAxes {
    pub rotation: f64,
    pub mirrored: bool,
}

impl ImageAxes {
    /// Rotates by `angle`; the usual unrotated mount skips the trigonometry.
    fn rotate(angle: f64, v: Vector2<f64>) -> Vector2<f64> {
        if angle == 0.0 {
            v
        } else {
            Rotation2::new(angle) * v
        }
    }

    pub(crate) fn to_sensor(self, robot_xy: Vector2<f64>) -> Vector2<f64> {
        let s = Self::rotate(-self.rotation, robot_xy);
        if self.mirrored {
            Vector2::new(-s.x, s.y)
        } else {
            s
        }
    }

    /// [`ImageAxes::to_sensor`] as a matrix (it is linear).
    pub(crate) fn sensor_matrix(self) -> Matrix2<f64> {
        let r = Rotation2::new(-self.rotation).into_inner();
        if self.mirrored {
            Matrix2::new(-1.0, 0.0, 0.0, 1.0) * r
        } else {
            r
        }
    }

    pub(crate) fn to_robot(self, sensor_xy: Vector2<f64>) -> Vector2<f64> {
        let s = if self.mirrored {
            Vector2::new(-sensor_xy.x, sensor_xy.y)
        } else {
            sensor_xy
        };
        Self::rotate(self.rotation, s)
    }
}

/// Radial-tangential distortion on the normalized plane of the unified model (Mei; OpenCV
/// `cv2.omnidir`): m_d = m (1 + k1 r² + k2 r⁴) + (2 p1 x y + p2 (r² + 2x²), p1 (r² + 2y²) + 2 p2 x y).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Distortion {
    pub k1: f64,
    pub k2: f64,
    pub p1: f64,
    pub p2: f64,
}

impl Distortion {
    fn is_zero(&self) -> bool {
        self.k1 == 0.0 && self.k2 == 0.0 && self.p1 == 0.0 && self.p2 == 0.0
    }

    /// Distorts a point of the normalized plane.
    pub fn apply(&self, m: Vector2<f64>) -> Vector2<f64> {
        let (x, y) = (m.x, m.y);
        let r2 = x * x + y * y;
        let radial = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
        Vector2::new(
            x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x),
            y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y,
        )
    }

    /// ∂m_d/∂m of [`Distortion::apply`].
    pub fn jacobian(&self, m: Vector2<f64>) -> Matrix2<f64> {
        let (x, y) = (m.x, m.y);
        let r2 = x * x + y * y;
        let radial = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
        // ∂radial/∂x = dr x, ∂radial/∂y = dr y.
        let dr = 2.0 * self.k1 + 4.0 * self.k2 * r2;
        let (p1, p2) = (self.p1, self.p2);
        Matrix2::new(
            radial + dr * x * x + 2.0 * p1 * y + 6.0 * p2 * x,
            dr * x * y + 2.0 * p1 * x + 2.0 * p2 * y,
            dr * x * y + 2.0 * p1 * x + 2.0 * p2 * y,
            radial + dr * y * y + 6.0 * p1 * y + 2.0 * p2 * x,
        )
    }

    /// Inverts [`Distortion::apply`] by fixed-point iteration (as OpenCV's undistortPoints),
    /// with a Newton polish; `None` if it does not converge.
    pub fn remove(&self, md: Vector2<f64>) -> Option<Vector2<f64>> {
        if self.is_zero() {
            return Some(md);
        }
        let mut m = md;
        for _ in 0..50 {
            let err = self.apply(m) - md;
            if err.norm() < 1e-14 * (1.0 + md.norm()) {
                return Some(m);
            }
            // Newton step with a central-difference Jacobian: quadratic once close.
            let h = 1e-7;
            let jx = (self.apply(m + Vector2::new(h, 0.0)) - self.apply(m - Vector2::new(h, 0.0)))
                / (2.0 * h);
            let jy = (self.apply(m + Vector2::new(0.0, h)) - self.apply(m - Vector2::new(0.0, h)))
                / (2.0 * h);
            let j = nalgebra::Matrix2::from_columns(&[jx, jy]);
            m -= j.lu().solve(&err)?;
        }
        let ok = (self.apply(m) - md).norm() < 1e-9 * (1.0 + md.norm());
        ok.then_some(m)
    }
}

/// The unified central projection model (Geyer–Daniilidis, Barreto, Mei): a point is put on
/// the unit sphere, then projected from (0, 0, −ξ) through a pinhole:
/// u = u0 + γu·Xs/(Zs + ξ), v = v0 + γv·Ys/(Zs + ξ).
///
/// ξ = 1 is a parabolic mirror, 0 < ξ < 1 a hyperbolic one, ξ > 1 approximates a fisheye.
/// The field of view is the band of elevations the mirror reflects.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct UnifiedCamera {
    /// Mirror parameter ξ (≥ 0).
    pub xi: f64,
    /// Generalized focal lengths γu, γv in pixels.
    pub gamma_u: f64,
    pub gamma_v: f64,
    /// Principal point (projection centre), pixels.
    pub u0: f64,
    pub v0: f64,
    /// Image size in pixels.
    pub width: u32,
    pub height: u32,
    /// Lowest and highest elevation above the horizon that the mirror shows, radians.
    pub min_elevation: f64,
    pub max_elevation: f64,
    #[cfg_attr(feature = "serde", serde(default))]
    pub axes: ImageAxes,
    /// Lens distortion on the normalized plane (zero for the simulator's presets).
    #[cfg_attr(feature = "serde", serde(default))]
    pub distortion: Distortion,
}

impl UnifiedCamera {
    /// Elevation of a ray above the horizontal plane, radians.
    pub fn elevation(p: &Vector3<f64>) -> f64 {
        p.z.atan2(p.x.hypot(p.y))
    }

    /// The camera ready to map many points (see [`UnifiedProjector`]).
    pub fn projector(&self) -> UnifiedProjector {
        let sine = |e: f64| e.clamp(-FRAC_PI_2, FRAC_PI_2).sin();
        let lower = if self.min_elevation <= -FRAC_PI_2 {
            f64::NEG_INFINITY
        } else {
            sine(self.min_elevation)
        };
        let upper = if self.max_elevation >= FRAC_PI_2 {
            f64::INFINITY
        } else {
            sine(self.max_elevation)
        };
        let w = if self.xi <= 1.0 {
            self.xi
        } else {
            1.0 / self.xi
        };
        UnifiedProjector {
            camera: *self,
            sin_band: (lower, upper),
            domain: -w,
            distorted: !self.distortion.is_zero(),
        }
    }

    /// Whether a pixel lies on the image (pixel centres 0 … size − 1).
    pub fn in_image(&self, px: &Point2<f64>) -> bool {
        px.x >= 0.0
            && px.y >= 0.0
            && px.x <= f64::from(self.width) - 1.0
            && px.y <= f64::from(self.height) - 1.0
    }

    /// The projection centre in pixels.
    pub fn principal_point(&self) -> Point2<f64> {
        Point2::new(self.u0, self.v0)
    }

    /// Checks the parameters a user may set: finite, positive focal lengths, ξ ≥ 0, a
    /// non-empty image and elevation band. Returns the name of the first bad field.
    pub fn validate(&self) -> Result<(), &'static str> {
        let finite = [
            self.xi,
            self.gamma_u,
            self.gamma_v,
            self.u0,
            self.v0,
            self.min_elevation,
            self.max_elevation,
            self.axes.rotation,
            self.distortion.k1,
            self.distortion.k2,
            self.distortion.p1,
            self.distortion.p2,
        ]
        .iter()
        .all(|x| x.is_finite());
        if !finite {
            return Err("camera parameters must be finite");
        }
        if self.xi < 0.0 {
            return Err("xi must be >= 0");
        }
        if self.gamma_u <= 0.0 || self.gamma_v <= 0.0 {
            return Err("gamma_u and gamma_v must be > 0");
        }
        if self.width == 0 || self.height == 0 {
            return Err("image width and height must be > 0");
        }
        if self.min_elevation >= self.max_elevation {
            return Err("min_elevation must be below max_elevation");
        }
        Ok(())
    }
}

impl CameraModel for UnifiedCamera {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        self.projector().project(p)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        self.projector().unproject(pixel)
    }

    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        self.projector().project_jacobian(p)
    }
}

/// A [`UnifiedCamera`] with its field of view as bounds on the sine of the elevation
/// (monotonic over [−π/2, π/2]), so that mapping a point needs no trigonometry: build it
/// once to map many points.
#[derive(Debug, Clone, Copy)]
pub struct UnifiedProjector {
    pub(super) camera: UnifiedCamera,
    /// sin of the lowest and highest elevation (±∞ past the poles).
    pub(super) sin_band: (f64, f64),
    /// The model is one-to-one for unit rays with z above this (−min(ξ, 1/ξ)).
    pub(super) domain: f64,
    /// Whether the lens distortion is not zero.
    pub(super) distorted: bool,
}

impl UnifiedProjector {
    /// Whether a unit ray is in the model's domain and the mirror's band.
    fn sees(&self, unit_z: f64) -> bool {
        unit_z > self.domain && unit_z >= self.sin_band.0 && unit_z <= self.sin_band.1
    }
}

impl CameraModel for UnifiedProjector {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        let c = &self.camera;
        let n = p.norm();
        if !n.is_finite() || n <= 0.0 {
            return None;
        }
        let s = p / n;
        if !self.sees(s.z) {
            return None;
        }
        let xy = c.axes.to_sensor(Vector2::new(s.x, s.y));
        let m = xy / (s.z + c.xi);
        let md = if self.distorted {
            c.distortion.apply(m)
        } else {
            m
        };
        let px = Point2::new(c.u0 + c.gamma_u * md.x, c.v0 + c.gamma_v * md.y);
        c.in_image(&px).then_some(px)
    }

    /// The chain of the projection's steps: the unit sphere ((I − s sᵀ)/|p|), the normalized
    /// plane through the mount ([A | −m]/(s_z + ξ)), the distortion, the focal lengths.
    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        self.project(p)?;
        let c = &self.camera;
        let n = p.norm();
        let s = p / n;
        let sphere = (nalgebra::Matrix3::identity() - s * s.transpose()) / n;
        let a = c.axes.sensor_matrix();
        let w = s.z + c.xi;
        let m = a * Vector2::new(s.x, s.y) / w;
        let plane = Matrix2x3::from_columns(&[a.column(0) / w, a.column(1) / w, -m / w]);
        let lens = if self.distorted {
            c.distortion.jacobian(m)
        } else {
            Matrix2::identity()
        };
        let focal = Matrix2::new(c.gamma_u, 0.0, 0.0, c.gamma_v);
        Some(focal * lens * plane * sphere)
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let c = &self.camera;
        if !pixel.x.is_finite() || !pixel.y.is_finite() {
            return None;
        }
        let md = Vector2::new((pixel.x - c.u0) / c.gamma_u, (pixel.y - c.v0) / c.gamma_v);
        let m = if self.distorted {
            c.distortion.remove(md)?
        } else {
            md
        };
        let (mx, my) = (m.x, m.y);
        let r2 = mx * mx + my * my;
        let disc = 1.0 + (1.0 - c.xi * c.xi) * r2;
        if disc < 0.0 {
            return None;
        }
        let eta = (c.xi + disc.sqrt()) / (r2 + 1.0);
        let xy = c.axes.to_robot(Vector2::new(eta * mx, eta * my));
        let ray = Unit::new_normalize(Vector3::new(xy.x, xy.y, eta - c.xi));
        self.sees(ray.z).then_some(ray)
    }
}
