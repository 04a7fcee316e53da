//! Any of the models this library knows, as one type: what the simulator, the renderer, the
//! trackers and the robot run, whichever tool calibrated the camera.

use super::{
    CameraModel, DoubleSphereCamera, EucmCamera, ImageAxes, KannalaBrandtCamera, Mounted,
    ScaramuzzaCamera, UnifiedCamera, UnifiedProjector,
};
use nalgebra::{Matrix2x3, Matrix3x2, Point2, Unit, Vector2, Vector3};

/// A camera of any known model, on the robot. The unified model carries its own mount (and
/// the mirror's band of elevations); the others are mounted by [`Mounted`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Camera {
    Unified(UnifiedCamera),
    DoubleSphere(Mounted<DoubleSphereCamera>),
    Eucm(Mounted<EucmCamera>),
    KannalaBrandt(Mounted<KannalaBrandtCamera>),
    Scaramuzza(Box<Mounted<ScaramuzzaCamera>>),
}

impl From<UnifiedCamera> for Camera {
    fn from(c: UnifiedCamera) -> Self {
        Self::Unified(c)
    }
}

/// The calibration tools' models, on the identity mount.
impl From<DoubleSphereCamera> for Camera {
    fn from(c: DoubleSphereCamera) -> Self {
        Self::DoubleSphere(Mounted::new(c))
    }
}

impl From<EucmCamera> for Camera {
    fn from(c: EucmCamera) -> Self {
        Self::Eucm(Mounted::new(c))
    }
}

impl From<KannalaBrandtCamera> for Camera {
    fn from(c: KannalaBrandtCamera) -> Self {
        Self::KannalaBrandt(Mounted::new(c))
    }
}

impl From<ScaramuzzaCamera> for Camera {
    fn from(c: ScaramuzzaCamera) -> Self {
        Self::Scaramuzza(Box::new(Mounted::new(c)))
    }
}

/// `$body` with `$c` bound to the variant's model (the mounted one for all but unified).
macro_rules! each {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            Camera::Unified($c) => $body,
            Camera::DoubleSphere($c) => $body,
            Camera::Eucm($c) => $body,
            Camera::KannalaBrandt($c) => $body,
            Camera::Scaramuzza($c) => $body,
        }
    };
}

impl Camera {
    /// The model's name as the calibration files say it.
    pub fn model(&self) -> &'static str {
        match self {
            Self::Unified(_) => "unified",
            Self::DoubleSphere(_) => "ds",
            Self::Eucm(_) => "eucm",
            Self::KannalaBrandt(_) => "kb4",
            Self::Scaramuzza(_) => "ocamcalib",
        }
    }

    /// Image width and height, pixels.
    pub fn size(&self) -> (u32, u32) {
        match self {
            Self::Unified(c) => (c.width, c.height),
            Self::DoubleSphere(m) => (m.camera.width, m.camera.height),
            Self::Eucm(m) => (m.camera.width, m.camera.height),
            Self::KannalaBrandt(m) => (m.camera.width, m.camera.height),
            Self::Scaramuzza(m) => (m.camera.width, m.camera.height),
        }
    }

    /// Whether a pixel lies on the image (pixel centres 0 … size − 1).
    pub fn in_image(&self, px: &Point2<f64>) -> bool {
        super::in_image(self.size(), px)
    }

    /// The projection centre (principal point), pixels.
    pub fn principal_point(&self) -> Point2<f64> {
        match self {
            Self::Unified(c) => c.principal_point(),
            Self::DoubleSphere(m) => Point2::new(m.camera.cx, m.camera.cy),
            Self::Eucm(m) => Point2::new(m.camera.cx, m.camera.cy),
            Self::KannalaBrandt(m) => Point2::new(m.camera.cx, m.camera.cy),
            Self::Scaramuzza(m) => Point2::new(m.camera.centre_col, m.camera.centre_row),
        }
    }

    /// The same camera with its projection centre moved by `offset` pixels (u, v).
    pub fn with_centre_offset(&self, offset: Vector2<f64>) -> Camera {
        let mut c = self.clone();
        let (du, dv) = (offset.x, offset.y);
        match &mut c {
            Self::Unified(c) => (c.u0, c.v0) = (c.u0 + du, c.v0 + dv),
            Self::DoubleSphere(m) => {
                (m.camera.cx, m.camera.cy) = (m.camera.cx + du, m.camera.cy + dv)
            }
            Self::Eucm(m) => (m.camera.cx, m.camera.cy) = (m.camera.cx + du, m.camera.cy + dv),
            Self::KannalaBrandt(m) => {
                (m.camera.cx, m.camera.cy) = (m.camera.cx + du, m.camera.cy + dv)
            }
            Self::Scaramuzza(m) => {
                m.camera.centre_col += du;
                m.camera.centre_row += dv;
            }
        }
        c
    }

    /// The mirror parameter ξ, for the models that have one (unified, double sphere).
    pub fn xi(&self) -> Option<f64> {
        match self {
            Self::Unified(c) => Some(c.xi),
            Self::DoubleSphere(m) => Some(m.camera.xi),
            _ => None,
        }
    }

    /// The same camera with ξ set, `None` for a model without one.
    pub fn with_xi(&self, xi: f64) -> Option<Camera> {
        let mut c = self.clone();
        match &mut c {
            Self::Unified(c) => c.xi = xi,
            Self::DoubleSphere(m) => m.camera.xi = xi,
            _ => return None,
        }
        Some(c)
    }

    /// How the image axes sit on the robot.
    pub fn axes(&self) -> ImageAxes {
        match self {
            Self::Unified(c) => c.axes,
            Self::DoubleSphere(m) => m.axes,
            Self::Eucm(m) => m.axes,
            Self::KannalaBrandt(m) => m.axes,
            Self::Scaramuzza(m) => m.axes,
        }
    }

    /// The same camera on another mount; the identity gives its optical frame.
    pub fn with_axes(&self, axes: ImageAxes) -> Camera {
        let mut c = self.clone();
        match &mut c {
            Self::Unified(c) => c.axes = axes,
            Self::DoubleSphere(m) => m.axes = axes,
            Self::Eucm(m) => m.axes = axes,
            Self::KannalaBrandt(m) => m.axes = axes,
            Self::Scaramuzza(m) => m.axes = axes,
        }
        c
    }

    /// The name of the first parameter out of range, if any.
    pub fn validate(&self) -> Result<(), &'static str> {
        if !self.axes().rotation.is_finite() {
            return Err("the mount's rotation must be finite");
        }
        match self {
            Self::Unified(c) => c.validate(),
            Self::DoubleSphere(m) => m.camera.validate(),
            Self::Eucm(m) => m.camera.validate(),
            Self::KannalaBrandt(m) => m.camera.validate(),
            Self::Scaramuzza(m) => m.camera.validate(),
        }
    }

    /// The camera ready to map many points (see [`Projector`]).
    pub fn projector(&self) -> Projector {
        match self {
            Self::Unified(c) => Projector::Unified(c.projector()),
            other => Projector::Scalar(Box::new(other.clone())),
        }
    }
}

impl CameraModel for Camera {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        each!(self, c => c.project(p))
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        each!(self, c => c.unproject(pixel))
    }

    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        each!(self, c => c.project_jacobian(p))
    }

    fn unproject_jacobian(&self, pixel: &Point2<f64>) -> Option<Matrix3x2<f64>> {
        each!(self, c => c.unproject_jacobian(pixel))
    }
}

/// A [`Camera`] ready to map many points: the unified model's maps in lanes
/// ([`UnifiedProjector`]), the other models' one point at a time.
#[derive(Debug, Clone)]
pub enum Projector {
    Unified(UnifiedProjector),
    Scalar(Box<Camera>),
}

impl Projector {
    /// [`CameraModel::project`] of every point (to rounding), into `out` (cleared first).
    pub fn project_all(&self, points: &[Vector3<f64>], out: &mut Vec<Option<Point2<f64>>>) {
        match self {
            Self::Unified(p) => p.project_all(points, out),
            Self::Scalar(c) => {
                out.clear();
                out.extend(points.iter().map(|p| c.project(p)));
            }
        }
    }

    /// The unit horizontal direction (right, forward) of every pixel's ray, in order, or
    /// `None` where the camera has no ray (or the ray is vertical).
    pub fn for_each_direction(
        &self,
        pixels: &[Option<Point2<f64>>],
        mut each: impl FnMut(Option<Vector2<f64>>),
    ) {
        match self {
            Self::Unified(p) => p.for_each_direction(pixels, each),
            Self::Scalar(c) => {
                for p in pixels {
                    each(p.and_then(|p| {
                        let r = c.unproject(&p)?;
                        let n = r.x.hypot(r.y);
                        (n > 0.0).then(|| Vector2::new(r.x / n, r.y / n))
                    }));
                }
            }
        }
    }

    /// Whether a pixel lies on the image.
    pub fn in_image(&self, px: &Point2<f64>) -> bool {
        match self {
            Self::Unified(p) => p.camera.in_image(px),
            Self::Scalar(c) => c.in_image(px),
        }
    }
}

impl CameraModel for Projector {
    fn project(&self, p: &Vector3<f64>) -> Option<Point2<f64>> {
        match self {
            Self::Unified(u) => u.project(p),
            Self::Scalar(c) => c.project(p),
        }
    }

    fn unproject(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        match self {
            Self::Unified(u) => u.unproject(pixel),
            Self::Scalar(c) => c.unproject(pixel),
        }
    }

    fn project_jacobian(&self, p: &Vector3<f64>) -> Option<Matrix2x3<f64>> {
        match self {
            Self::Unified(u) => u.project_jacobian(p),
            Self::Scalar(c) => c.project_jacobian(p),
        }
    }
}
