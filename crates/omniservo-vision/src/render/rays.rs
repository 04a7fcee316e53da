use nalgebra::{Point2, Vector3};
use omniservo::{CameraModel, UnifiedCamera};
use rayon::prelude::*;

/// The robot-frame unit rays through every pixel corner (u − ½, v − ½) of a camera, `None`
/// outside the mirror: the inverse camera model evaluated once instead of per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RayTable {
    pub camera: UnifiedCamera,
    rays: Vec<Option<Vector3<f64>>>,
    /// Pixels none of whose sub-samples can be lit (all corners and the centre unlit, and
    /// the centre farther than two pixels from any lit corner's pixel).
    dark: Vec<bool>,
}

impl RayTable {
    pub fn new(camera: &UnifiedCamera) -> Self {
        let (w, h) = (camera.width, camera.height);
        let rays: Vec<Option<Vector3<f64>>> = (0..=h)
            .into_par_iter()
            .flat_map_iter(|v| {
                (0..=w).map(move |u| {
                    let px = Point2::new(f64::from(u) - 0.5, f64::from(v) - 0.5);
                    camera.unproject(&px).map(|r| r.into_inner())
                })
            })
            .collect();
        let stride = (w + 1) as usize;
        let lit = |u: i64, v: i64| {
            (0..=w as i64).contains(&u)
                && (0..=h as i64).contains(&v)
                && rays[v as usize * stride + u as usize].is_some()
        };
        // A pixel is dark when no corner within two pixels is lit: the mirror's rim is smooth
        // at that scale, so no sub-sample of it can be.
        let dark = (0..h as i64)
            .flat_map(|v| (0..w as i64).map(move |u| (u, v)))
            .map(|(u, v)| !(-2..=3).any(|dv| (-2..=3).any(|du| lit(u + du, v + dv))))
            .collect();
        Self {
            camera: *camera,
            rays,
            dark,
        }
    }

    /// The ray through corner (u − ½, v − ½).
    pub fn ray(&self, u: u32, v: u32) -> Option<Vector3<f64>> {
        self.rays[v as usize * (self.camera.width + 1) as usize + u as usize]
    }

    /// The four corner rays of pixel (u, v) (top-left, top-right, bottom-left, bottom-right)
    /// when all are inside the mirror.
    pub fn corners(&self, u: u32, v: u32) -> Option<[Vector3<f64>; 4]> {
        Some([
            self.ray(u, v)?,
            self.ray(u + 1, v)?,
            self.ray(u, v + 1)?,
            self.ray(u + 1, v + 1)?,
        ])
    }

    /// Whether pixel (u, v) is certainly unlit.
    pub fn dark(&self, u: u32, v: u32) -> bool {
        self.dark[v as usize * self.camera.width as usize + u as usize]
    }
}
