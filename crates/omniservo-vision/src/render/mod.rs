//! Ray casting: a ray per (sub-)pixel through the inverse camera model, intersected with the
//! room's planes and boxes, shaded by a procedural texture.

mod room;
mod texture;

pub use room::{Hit, Room3, Slab};
pub use texture::texture;

use image::GrayImage;
use nalgebra::{Point2, Point3, Vector3};
use omniservo::{CameraModel, Pose2, UnifiedCamera};
use rayon::prelude::*;

/// A room to render and the camera that looks at it.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedScene {
    pub room: Room3,
    pub camera: UnifiedCamera,
    /// Camera centre above the floor, metres.
    pub camera_height: f64,
}

/// Renders [`RenderedScene`]s: `samples`² rays per pixel (antialiasing), deterministic.
#[derive(Debug, Clone)]
pub struct Renderer {
    pub scene: RenderedScene,
    pub samples: u32,
}

impl Renderer {
    pub fn new(scene: RenderedScene) -> Self {
        Self { scene, samples: 3 }
    }

    /// The camera centre in the world at a robot pose.
    pub fn centre(&self, pose: &Pose2) -> Point3<f64> {
        Point3::new(pose.x, pose.y, self.scene.camera_height)
    }

    /// A robot-frame ray as a world direction.
    pub fn to_world(pose: &Pose2, ray: &Vector3<f64>) -> Vector3<f64> {
        let (r, f) = (pose.right_axis(), pose.forward_axis());
        Vector3::new(ray.x * r.x + ray.y * f.x, ray.x * r.y + ray.y * f.y, ray.z)
    }

    /// The scene point seen through a pixel, if the pixel is inside the mirror.
    pub fn hit(&self, pose: &Pose2, pixel: &Point2<f64>) -> Option<Hit> {
        let ray = self.scene.camera.unproject(pixel)?;
        self.scene
            .room
            .cast(&self.centre(pose), &Self::to_world(pose, &ray))
    }

    /// Mean texture over the pixel's sub-samples, 0 outside the valid image region.
    fn shade(&self, pose: &Pose2, u: u32, v: u32) -> u8 {
        let n = self.samples.max(1);
        let mut sum = 0.0;
        let mut count = 0;
        for i in 0..n {
            for j in 0..n {
                let du = (f64::from(i) + 0.5) / f64::from(n) - 0.5;
                let dv = (f64::from(j) + 0.5) / f64::from(n) - 0.5;
                let px = Point2::new(f64::from(u) + du, f64::from(v) + dv);
                if let Some(h) = self.hit(pose, &px) {
                    sum += texture(&h);
                    count += 1;
                }
            }
        }
        if count == 0 {
            0
        } else {
            // Partly covered pixels at the mirror's rim fade to black.
            (255.0 * sum / f64::from(n * n)).round().clamp(0.0, 255.0) as u8
        }
    }

    /// The image seen from `pose`, rows in parallel.
    pub fn render(&self, pose: &Pose2) -> GrayImage {
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        let rows: Vec<Vec<u8>> = (0..h)
            .into_par_iter()
            .map(|v| (0..w).map(|u| self.shade(pose, u, v)).collect())
            .collect();
        GrayImage::from_raw(w, h, rows.concat()).expect("buffer has width × height bytes")
    }

    /// Where the scene point seen at `pixel` from `from` appears from `to`: the exact image
    /// motion. `None` outside the mirror, out of the image, or when the point is hidden.
    pub fn motion(&self, from: &Pose2, to: &Pose2, pixel: &Point2<f64>) -> Option<Point2<f64>> {
        let hit = self.hit(from, pixel)?;
        let c = self.centre(to);
        let d = hit.point - c;
        // Visible only if nothing is closer along the ray from the new centre.
        let back = self.scene.room.cast(&c, &d)?;
        if (back.point - hit.point).norm() > 1e-6 * (1.0 + d.norm()) {
            return None;
        }
        let local = to.to_local(&Point2::new(hit.point.x, hit.point.y));
        self.scene
            .camera
            .project(&Vector3::new(local.x, local.y, d.z))
    }
}
