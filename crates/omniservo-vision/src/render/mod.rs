//! Ray casting: a ray per (sub-)pixel through the inverse camera model, intersected with the
//! room's planes and boxes, shaded by a procedural texture.

mod rays;
mod room;
mod texture;

use rays::RayTable;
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

/// Renders [`RenderedScene`]s, deterministic; pixels that straddle a texture edge, an
/// occlusion or the mirror's rim are antialiased with `samples`² rays.
#[derive(Debug, Clone)]
pub struct Renderer {
    pub scene: RenderedScene,
    pub samples: u32,
    table: std::sync::OnceLock<RayTable>,
}

impl Renderer {
    pub fn new(scene: RenderedScene) -> Self {
        Self {
            scene,
            samples: 3,
            table: std::sync::OnceLock::new(),
        }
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

    /// The robot-frame rays through the pixel corners, computed once per camera.
    fn table(&self) -> std::borrow::Cow<'_, RayTable> {
        let cached = self.table.get_or_init(|| RayTable::new(&self.scene.camera));
        if cached.camera == self.scene.camera {
            std::borrow::Cow::Borrowed(cached)
        } else {
            // The scene's camera was changed after the first render: build afresh.
            std::borrow::Cow::Owned(RayTable::new(&self.scene.camera))
        }
    }

    /// What a robot-frame ray from `pose` sees: the texture's gray level and the cell it lies
    /// in (equal cells on all four corners of a pixel mean one uniform gray inside it).
    fn look(&self, pose: &Pose2, ray: &Vector3<f64>) -> Option<(f64, u64)> {
        let hit = self
            .scene
            .room
            .cast(&self.centre(pose), &Self::to_world(pose, ray))?;
        Some(texture::shade(&hit))
    }

    /// Mean texture over `samples`² sub-samples of pixel (u, v): rays interpolated between
    /// the corner rays, or through the exact model at the mirror's rim; 0 where unlit.
    fn supersample(&self, pose: &Pose2, table: &RayTable, u: u32, v: u32) -> f64 {
        let n = self.samples.max(1);
        let corners = table.corners(u, v);
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let a = (f64::from(i) + 0.5) / f64::from(n);
                let b = (f64::from(j) + 0.5) / f64::from(n);
                let ray = match corners {
                    Some([c00, c10, c01, c11]) => Some(
                        (c00 * ((1.0 - a) * (1.0 - b))
                            + c10 * (a * (1.0 - b))
                            + c01 * ((1.0 - a) * b)
                            + c11 * (a * b))
                            .normalize(),
                    ),
                    None => {
                        let px = Point2::new(f64::from(u) + a - 0.5, f64::from(v) + b - 0.5);
                        self.scene.camera.unproject(&px).map(|r| r.into_inner())
                    }
                };
                if let Some((g, _)) = ray.and_then(|r| self.look(pose, &r)) {
                    sum += g;
                }
            }
        }
        // Partly covered pixels at the mirror's rim fade to black.
        sum / f64::from(n * n)
    }

    /// The image seen from `pose`, rows of blocks in parallel, deterministic. Rays go through
    /// the corners of 4×4-pixel blocks first: a block whose four corners see one texture cell
    /// (cells are convex, and far larger than a block) takes its gray; any other block is
    /// resolved pixel by pixel in the same way, and a pixel that straddles an edge, an
    /// occlusion or the mirror's rim is supersampled.
    pub fn render(&self, pose: &Pose2) -> GrayImage {
        let table = self.table();
        let (w, h) = (self.scene.camera.width, self.scene.camera.height);
        let (bw, bh) = (w.div_ceil(BLOCK), h.div_ceil(BLOCK));
        let coarse: Vec<Option<(f64, u64)>> = (0..=bh)
            .into_par_iter()
            .flat_map_iter(|j| {
                let table = &table;
                (0..=bw).map(move |i| {
                    let (u, v) = ((i * BLOCK).min(w), (j * BLOCK).min(h));
                    table.ray(u, v).and_then(|r| self.look(pose, &r))
                })
            })
            .collect();
        let stride = (bw + 1) as usize;
        let bands: Vec<Vec<u8>> = (0..bh)
            .into_par_iter()
            .map(|j| {
                let v0 = j * BLOCK;
                let mut band = vec![0u8; (BLOCK.min(h - v0) * w) as usize];
                for i in 0..bw {
                    let k = j as usize * stride + i as usize;
                    let quad = [
                        coarse[k],
                        coarse[k + 1],
                        coarse[k + stride],
                        coarse[k + stride + 1],
                    ];
                    let block = Block {
                        u0: i * BLOCK,
                        v0,
                        cols: BLOCK.min(w - i * BLOCK),
                        rows: BLOCK.min(h - v0),
                    };
                    match uniform(&quad) {
                        Some(gray) => block.fill(&mut band, w, |_, _| gray),
                        None if quad.iter().all(Option::is_none)
                            && block.all(|u, v| table.dark(u, v)) => {}
                        None => self.resolve(pose, &table, &block, &mut band, w),
                    }
                }
                band
            })
            .collect();
        GrayImage::from_raw(w, h, bands.concat()).expect("buffer has width × height bytes")
    }

    /// A block pixel by pixel: rays through its pixel corners, supersampling where needed.
    fn resolve(&self, pose: &Pose2, table: &RayTable, b: &Block, band: &mut [u8], width: u32) {
        let n = (b.cols + 1) as usize;
        let seen: Vec<Option<(f64, u64)>> = (0..=b.rows)
            .flat_map(|dv| (0..=b.cols).map(move |du| (b.u0 + du, b.v0 + dv)))
            .map(|(u, v)| table.ray(u, v).and_then(|r| self.look(pose, &r)))
            .collect();
        b.fill(band, width, |u, v| {
            let k = (v - b.v0) as usize * n + (u - b.u0) as usize;
            let quad = [seen[k], seen[k + 1], seen[k + n], seen[k + n + 1]];
            match uniform(&quad) {
                Some(gray) => gray,
                None if quad.iter().all(Option::is_none) && table.dark(u, v) => 0.0,
                None => self.supersample(pose, table, u, v),
            }
        });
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

/// Side of the blocks the renderer first tries to fill uniformly, pixels.
const BLOCK: u32 = 4;

/// The gray of four corner looks that all see the same texture cell.
fn uniform(quad: &[Option<(f64, u64)>; 4]) -> Option<f64> {
    let first = quad[0]?;
    quad.iter()
        .all(|q| q.is_some_and(|q| q.1 == first.1))
        .then_some(first.0)
}

/// A rectangle of pixels inside a band of `BLOCK` image rows starting at row `v0`.
struct Block {
    u0: u32,
    v0: u32,
    cols: u32,
    rows: u32,
}

impl Block {
    fn pixels(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (self.v0..self.v0 + self.rows)
            .flat_map(move |v| (self.u0..self.u0 + self.cols).map(move |u| (u, v)))
    }

    fn all(&self, f: impl Fn(u32, u32) -> bool) -> bool {
        self.pixels().all(|(u, v)| f(u, v))
    }

    /// Writes gray levels in [0, 1] into the band (rows `v0`.., `width` pixels each).
    fn fill(&self, band: &mut [u8], width: u32, gray: impl Fn(u32, u32) -> f64) {
        for (u, v) in self.pixels() {
            let k = ((v - self.v0) * width + u) as usize;
            band[k] = (255.0 * gray(u, v)).round().clamp(0.0, 255.0) as u8;
        }
    }
}
