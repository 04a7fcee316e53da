use image::GrayImage;
use nalgebra::Point2;
use omniservo::Camera;

/// Where a tracking window lies wholly inside the camera's image of the scene, computed
/// once per camera: corners are looked for only there.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Mask {
    width: u32,
    bits: Vec<bool>,
}

impl Mask {
    pub(crate) fn new(camera: &Camera, half: f64) -> Self {
        let (w, h) = camera.size();
        let inside = omniservo_vision::frontend::window_inside(camera, half);
        let bits = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| inside(f64::from(x), f64::from(y)))
            .collect();
        Self { width: w, bits }
    }

    pub(crate) fn get(&self, x: f64, y: f64) -> bool {
        let (x, y) = (x as usize, y as usize);
        x < self.width as usize
            && self
                .bits
                .get(y * self.width as usize + x)
                .copied()
                .unwrap_or(false)
    }
}

/// The frame's size against the camera's.
pub(crate) fn check_size(
    camera: &Camera,
    image: &GrayImage,
) -> Result<(), omniservo::observation::FrontendError> {
    let want = camera.size();
    if image.dimensions() != want {
        return Err(omniservo::observation::FrontendError::Size {
            which: "current",
            got: image.dimensions(),
            want,
        });
    }
    Ok(())
}

/// A pixel's bearing through `camera`.
pub(crate) fn bearing(camera: &Camera, p: &Point2<f64>) -> Option<omniservo::Bearing> {
    omniservo::Bearing::from_pixel(camera, p)
}

/// Where pixel `p` moves when the robot turns by `dphi` (radians, counter-clockwise) in
/// place, and the local warp of the image there (a finite difference over a pixel): the
/// tracker's guess for a view turned from a key image. A world-fixed ray's robot-frame
/// coordinates (x right, y forward, z up) turn by −dphi.
pub(crate) fn turned(
    camera: &Camera,
    p: &Point2<f64>,
    dphi: f64,
) -> Option<(nalgebra::Vector2<f64>, nalgebra::Matrix2<f64>)> {
    use omniservo::CameraModel;
    let (s, c) = dphi.sin_cos();
    let turn = |q: &Point2<f64>| {
        let r = camera.unproject(q)?;
        let v = nalgebra::Vector3::new(c * r.x + s * r.y, -s * r.x + c * r.y, r.z);
        camera.project(&v)
    };
    let at = turn(p)?;
    let dx = turn(&(p + nalgebra::Vector2::new(1.0, 0.0)))? - at;
    let dy = turn(&(p + nalgebra::Vector2::new(0.0, 1.0)))? - at;
    Some((at - p, nalgebra::Matrix2::from_columns(&[dx, dy])))
}
