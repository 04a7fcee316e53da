//! Ray casting: a ray per (sub-)pixel through the inverse camera model, intersected with the
//! room's planes and boxes, shaded by a procedural texture.

mod cast;
mod face_block;
mod lanes;
mod rays;
mod room;
mod texture;
mod world;

use cast::Caster;
use rays::RayTable;
pub use room::{Hit, Room3, Slab};
pub use texture::texture;
use texture::Grays;
pub use world::{Bounds, BoxSpec, Door, Wall, WorldError, WorldSpec, MAX_BOXES, WORLD_VERSION};

use image::GrayImage;
use nalgebra::{Point2, Point3, Vector3};
use omniservo::{Camera, CameraModel, Pose2};
use rayon::prelude::*;

/// A room to render and the camera that looks at it.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedScene {
    pub room: Room3,
    pub camera: Camera,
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
    /// Whether blocks on one face take the one-pass path ([`face_block`]); off, every block
    /// takes the general one: the same pixels, which a test checks.
    face_blocks: bool,
}

impl Renderer {
    pub fn new(scene: RenderedScene) -> Self {
        Self {
            scene,
            samples: 3,
            table: std::sync::OnceLock::new(),
            face_blocks: true,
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
        let n = self.samples.max(1);
        let cached = self
            .table
            .get_or_init(|| RayTable::new(&self.scene.camera, n));
        if cached.camera == self.scene.camera && cached.samples == n {
            std::borrow::Cow::Borrowed(cached)
        } else {
            // The scene's camera or the sampling was changed after the first render.
            std::borrow::Cow::Owned(RayTable::new(&self.scene.camera, n))
        }
    }

    /// Mean texture over `samples`² sub-samples of pixel (u, v) whose corners see `quad`:
    /// rays interpolated between the corner rays, or through the exact model at the mirror's
    /// rim; 0 where unlit. With `surface`, the sub-samples are known to meet it first; else
    /// they may meet only the boxes of mask `boxes` ([`Caster::boxes_in_cone`]).
    fn supersample(
        &self,
        caster: &Caster,
        table: &RayTable,
        (u, v): (u32, u32),
        surface: Option<u32>,
        boxes: u64,
        grays: &mut Grays,
    ) -> f64 {
        let n = self.samples.max(1);
        let corners = table.corners(u, v);
        if let (Some(c), Some(s)) = (corners, surface) {
            return Self::supersample_on(
                caster,
                &caster.face(s),
                &c.map(|r| caster.world(&r)),
                &table.weights,
                grays,
            );
        }
        let rim = match corners {
            Some(_) => None,
            None => table.rim(u, v),
        };
        // A pixel with an unlit corner is at the rim, whose sub-sample rays the table holds
        // (every such pixel that is not dark).
        let ray = |k: usize| match (corners, rim) {
            (Some(c), _) => {
                let (a, b) = sub_sample(n, k);
                Some(Vector3::from(bilinear(&c.map(|r| r.into()), a, b)))
            }
            (None, rays) => rays.and_then(|r| r[k]),
        };
        let mut sum = 0.0;
        looks_among(caster, (n * n) as usize, boxes, grays, ray, |_, seen| {
            if let Some((g, _)) = seen {
                sum += g;
            }
        });
        // Partly covered pixels at the mirror's rim fade to black.
        sum / f64::from(n * n)
    }

    /// [`Renderer::supersample`] of a pixel whose sub-samples all meet `face`, from its
    /// corners' world directions and the sub-samples' bilinear `weights`: each sub-sample's
    /// blend, then its cell on the face's plane ([`lanes`]), [`lanes::LANES`] sub-samples at a time
    /// (their grays summed in order, as one by one).
    fn supersample_on(
        caster: &Caster,
        face: &cast::Face,
        corners: &[[f64; 3]; 4],
        weights: &[rays::WeightLanes],
        grays: &mut Grays,
    ) -> f64 {
        let c = face.order().map(|k| corners.map(|corner| corner[k]));
        let plane = caster.plane(face);
        let (mut sum, mut count) = (0.0, 0);
        for chunk in weights {
            let cells = lanes::cells_of_blends(&plane, &c, &chunk.w);
            for cell in (0..chunk.live).filter_map(|l| cells.get(l)) {
                sum += face.shade_cell(cell, grays).0;
            }
            count += chunk.live;
        }
        sum / count as f64
    }

    /// The image seen from `pose`, rows of blocks in parallel, deterministic. Rays go through
    /// the corners of 4×4-pixel blocks first: a block whose four corners see one texture cell
    /// (cells are convex, and far larger than a block) takes its gray; any other block is
    /// resolved pixel by pixel in the same way, and a pixel that straddles an edge, an
    /// occlusion or the mirror's rim is supersampled.
    pub fn render(&self, pose: &Pose2) -> GrayImage {
        let table = self.table();
        let caster = Caster::new(&self.scene.room, pose, self.centre(pose));
        let (w, h) = self.scene.camera.size();
        let (bw, bh) = (w.div_ceil(BLOCK), h.div_ceil(BLOCK));
        let coarse: Vec<Option<(f64, u64)>> = (0..=bh)
            .into_par_iter()
            .flat_map_iter(|j| {
                let mut grays = Grays::new(self.scene.room.texture_seed);
                let mut row = vec![None; (bw + 1) as usize];
                let v = (j * BLOCK).min(h);
                let ray = |i: usize| table.ray((i as u32 * BLOCK).min(w), v);
                looks_among(&caster, row.len(), u64::MAX, &mut grays, ray, |i, look| {
                    row[i] = look
                });
                row
            })
            .collect();
        let stride = (bw + 1) as usize;
        let bands: Vec<Vec<u8>> = (0..bh)
            .into_par_iter()
            .map(|j| {
                let v0 = j * BLOCK;
                let mut band = vec![0u8; (BLOCK.min(h - v0) * w) as usize];
                let mut grays = Grays::new(self.scene.room.texture_seed);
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
                        None => {
                            let out = (&mut band[..], w);
                            self.resolve(&caster, &table, &block, &quad, out, &mut grays)
                        }
                    }
                }
                band
            })
            .collect();
        GrayImage::from_raw(w, h, bands.concat()).expect("buffer has width × height bytes")
    }

    /// A block pixel by pixel: rays through its pixel corners, supersampling where needed.
    /// Rays in the block may meet only the boxes in the cone of its corner rays
    /// ([`Caster::boxes_in_cone`]); where none but a surface's own box is there, rays whose
    /// corners all meet that surface meet only its plane: the block's, or a pixel's. A block
    /// on one face takes the one-pass path where the CPU has it ([`face_block`]).
    fn resolve(
        &self,
        caster: &Caster,
        table: &RayTable,
        b: &Block,
        quad: &Quad,
        (band, width): (&mut [u8], u32),
        grays: &mut Grays,
    ) {
        let rays = [
            table.ray(b.u0, b.v0),
            table.ray(b.u0 + b.cols, b.v0),
            table.ray(b.u0, b.v0 + b.rows),
            table.ray(b.u0 + b.cols, b.v0 + b.rows),
        ];
        let boxes = match rays {
            [Some(a), Some(b), Some(c), Some(d)] => caster.boxes_in_cone(&[a, b, c, d]),
            _ => u64::MAX,
        };
        // The surface whose plane alone rays meeting it at a pixel's or block's corners meet.
        let alone = |quad: &Quad| one_surface(quad).filter(|&s| boxes & !own_box(s) == 0);
        let surface = alone(quad);
        let n = (b.cols + 1) as usize;
        let face = surface.map(|s| caster.face(s));
        if let Some(face) = face.as_ref().filter(|_| self.face_blocks) {
            let mut other = |u, v, none_hit: bool, grays: &mut Grays| {
                if none_hit && table.dark(u, v) {
                    0.0
                } else {
                    self.supersample(caster, table, (u, v), None, boxes, grays)
                }
            };
            let fast = face_block::FaceBlock {
                caster,
                face,
                table,
            };
            if fast.render(b, (&mut *band, width), grays, &mut other) {
                return;
            }
        }
        let mut seen = [None; CORNERS];
        match &face {
            Some(f) => looks_on(caster, f, table, b, grays, &mut seen),
            None => {
                let ray = |k: usize| table.ray(b.u0 + (k % n) as u32, b.v0 + (k / n) as u32);
                let count = n * (b.rows + 1) as usize;
                looks_among(caster, count, boxes, grays, ray, |k, look| seen[k] = look);
            }
        }
        b.fill(band, width, |u, v| {
            let k = (v - b.v0) as usize * n + (u - b.u0) as usize;
            let quad = [seen[k], seen[k + 1], seen[k + n], seen[k + n + 1]];
            match uniform(&quad) {
                Some(gray) => gray,
                None if quad.iter().all(Option::is_none) && table.dark(u, v) => 0.0,
                None => self.supersample(caster, table, (u, v), alone(&quad), boxes, grays),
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

/// What `count` robot-frame rays (`ray(k)`, `None` outside the mirror) see, trying the
/// boxes of mask `boxes` only ([`Caster::looks_among`], [`lanes::LANES`] at a time): `out(k,
/// look)` for each k in order.
fn looks_among(
    caster: &Caster,
    count: usize,
    boxes: u64,
    grays: &mut Grays,
    ray: impl Fn(usize) -> Option<Vector3<f64>>,
    mut out: impl FnMut(usize, Option<(f64, u64)>),
) {
    for start in (0..count).step_by(lanes::LANES) {
        let live = lanes::LANES.min(count - start);
        let mut rays = [[f64::NAN; lanes::LANES]; 3];
        for (l, k) in (start..start + live).enumerate() {
            if let Some(r) = ray(k) {
                (rays[0][l], rays[1][l], rays[2][l]) = (r.x, r.y, r.z);
            }
        }
        let looks = caster.looks_among(&rays, boxes, grays);
        for (l, look) in looks.into_iter().enumerate().take(live) {
            out(start + l, look);
        }
    }
}

/// What the pixel corners of block `b` see (row by row, `b.cols + 1` a row) when they are
/// known to meet `face` first: their cells on its plane ([`lanes`]), [`lanes::LANES`] at a time.
fn looks_on(
    caster: &Caster,
    face: &cast::Face,
    table: &RayTable,
    b: &Block,
    grays: &mut Grays,
    seen: &mut [Option<(f64, u64)>; CORNERS],
) {
    let (n, order, plane) = ((b.cols + 1) as usize, face.order(), caster.plane(face));
    let count = n * (b.rows + 1) as usize;
    for start in (0..count).step_by(lanes::LANES) {
        // Spare lanes and corners outside the mirror hold NaN directions, which meet nothing.
        let mut d = [[f64::NAN; lanes::LANES]; 3];
        let live = lanes::LANES.min(count - start);
        for l in 0..live {
            let k = start + l;
            if let Some(r) = table.ray(b.u0 + (k % n) as u32, b.v0 + (k / n) as u32) {
                let w = caster.world(&r);
                for (dk, &axis) in d.iter_mut().zip(&order) {
                    dk[l] = w[axis];
                }
            }
        }
        let cells = lanes::cells(&plane, &d);
        for (l, out) in seen[start..start + live].iter_mut().enumerate() {
            *out = cells.get(l).map(|c| face.shade_cell(c, grays));
        }
    }
}

/// Side of the blocks the renderer first tries to fill uniformly, pixels.
const BLOCK: u32 = 4;

/// Pixel corners of a block.
const CORNERS: usize = ((BLOCK + 1) * (BLOCK + 1)) as usize;

/// What the four corners of a pixel or block see: gray and texture cell, `None` if unlit.
type Quad = [Option<(f64, u64)>; 4];

/// The gray of four corner looks that all see the same texture cell.
fn uniform(quad: &Quad) -> Option<f64> {
    let first = quad[0]?;
    quad.iter()
        .all(|q| q.is_some_and(|q| q.1 == first.1))
        .then_some(first.0)
}

/// The sub-sample offsets (a, b) ∈ (0, 1)² of an n × n supersampling, row by row.
fn sub_samples(n: u32) -> impl Iterator<Item = (f64, f64)> {
    (0..(n * n) as usize).map(move |k| sub_sample(n, k))
}

/// Sub-sample k of [`sub_samples`].
fn sub_sample(n: u32, k: usize) -> (f64, f64) {
    let at = |i: u32| (f64::from(i) + 0.5) / f64::from(n);
    (at(k as u32 / n), at(k as u32 % n))
}

/// The weights at (a, b) of four corners (top-left, top-right, bottom-left, bottom-right)
/// in their bilinear blend.
fn bilinear_weights(a: f64, b: f64) -> [f64; 4] {
    [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b]
}

/// The bilinear blend at (a, b) of four corners.
fn bilinear(c: &[[f64; 3]; 4], a: f64, b: f64) -> [f64; 3] {
    let w = bilinear_weights(a, b);
    std::array::from_fn(|k| c[0][k] * w[0] + c[1][k] * w[1] + c[2][k] * w[2] + c[3][k] * w[3])
}

/// The mask bit of the box a surface belongs to, 0 for a wall (or a box past the mask's 64).
fn own_box(surface: u32) -> u64 {
    texture::box_of(surface).map_or(0, |k| 1u64.checked_shl(k as u32).unwrap_or(0))
}

/// The surface all four corner looks see, if they see one.
fn one_surface(quad: &Quad) -> Option<u32> {
    let first = texture::surface(quad[0]?.1);
    quad.iter()
        .all(|q| q.is_some_and(|q| texture::surface(q.1) == first))
        .then_some(first)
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
    fn fill(&self, band: &mut [u8], width: u32, mut gray: impl FnMut(u32, u32) -> f64) {
        for (u, v) in self.pixels() {
            let k = ((v - self.v0) * width + u) as usize;
            // Round half up (grays are ≥ 0; `as` saturates): no libm call per pixel.
            band[k] = (255.0 * gray(u, v) + 0.5) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use omniservo::CameraPreset;

    /// The image as the definition reads, pixel by pixel without shortcuts: a pixel whose
    /// four corner rays see one texture cell takes its gray, any other the mean of its
    /// sub-samples, every ray cast through the whole room by [`Room3::cast`].
    fn reference(r: &Renderer, pose: &Pose2) -> GrayImage {
        let table = r.table();
        let look = |ray: &Vector3<f64>| {
            let hit = r
                .scene
                .room
                .cast(&r.centre(pose), &Renderer::to_world(pose, ray))?;
            Some(texture::shade(&hit))
        };
        let n = r.samples;
        let (w, h) = r.scene.camera.size();
        GrayImage::from_fn(w, h, |u, v| {
            let rays =
                [(u, v), (u + 1, v), (u, v + 1), (u + 1, v + 1)].map(|(u, v)| table.ray(u, v));
            let quad = rays.map(|r| r.and_then(|r| look(&r)));
            let gray = match (uniform(&quad), table.corners(u, v)) {
                (Some(g), _) => g,
                (None, _) if quad.iter().all(Option::is_none) && table.dark(u, v) => 0.0,
                (None, corners) => {
                    let sum: f64 = sub_samples(n)
                        .enumerate()
                        .filter_map(|(k, (a, b))| match corners {
                            Some(c) => look(&Vector3::from(bilinear(&c.map(Into::into), a, b))),
                            None => table
                                .rim(u, v)
                                .and_then(|rays| rays[k])
                                .and_then(|r| look(&r)),
                        })
                        .map(|(g, _)| g)
                        .sum();
                    sum / f64::from(n * n)
                }
            };
            image::Luma([(255.0 * gray + 0.5) as u8])
        })
    }

    /// How many pixels of the frame from `pose` differ from the reference image.
    fn off_reference(r: &Renderer, pose: &Pose2) -> usize {
        let (fast, slow) = (r.render(pose), reference(r, pose));
        fast.pixels()
            .zip(slow.pixels())
            .filter(|(a, b)| a != b)
            .count()
    }

    /// Blocks on one face rendered in one pass ([`face_block`]) or the general way: the same
    /// pixels, from generic and symmetric poses, inside a box's cone and far from any.
    #[test]
    fn face_blocks_are_the_general_path() {
        let mut r = Renderer::new(RenderedScene {
            room: Room3::default(),
            camera: CameraPreset::Hyper.camera().into(),
            camera_height: 1.0,
        });
        for samples in [2, 3] {
            r.samples = samples;
            for pose in [
                Pose2::from_degrees(5.0, -5.0, 45.0),
                Pose2::ORIGIN,
                Pose2::from_degrees(-4.2, -9.7, 133.0),
            ] {
                let fast = r.render(&pose);
                r.face_blocks = false;
                let general = r.render(&pose);
                r.face_blocks = true;
                let differ = fast.pixels().zip(general.pixels()).filter(|(a, b)| a != b);
                assert_eq!(differ.count(), 0, "{samples} {pose:?}");
            }
        }
    }

    /// A room of 70 boxes (more than the shortcut's mask holds): the reference image still.
    #[test]
    fn a_room_of_many_boxes_renders_the_reference_image() {
        let mut room = Room3::default();
        for k in 0..65 {
            let x = -11.0 + 0.3 * f64::from(k);
            room.boxes.push(Slab {
                min: nalgebra::Point3::new(x, 6.0, 0.0),
                max: nalgebra::Point3::new(x + 0.1, 6.2, 0.5 + 0.02 * f64::from(k)),
            });
        }
        let mut r = Renderer::new(RenderedScene {
            room,
            camera: CameraPreset::Hyper.camera().into(),
            camera_height: 1.0,
        });
        r.samples = 2;
        assert_eq!(off_reference(&r, &Pose2::from_degrees(1.3, -6.1, 21.0)), 0);
    }

    /// The renderer's shortcuts (uniform 4×4 blocks, rays that meet one plane, boxes out of
    /// a block's cone) change no pixel of the reference image from generic poses (at
    /// symmetric ones, a sub-ulp difference may decide a ray exactly on a cell's edge).
    #[test]
    fn the_shortcuts_render_the_reference_image() {
        for preset in [CameraPreset::Hyper, CameraPreset::Para] {
            let mut r = Renderer::new(RenderedScene {
                room: Room3::default(),
                camera: preset.camera().into(),
                camera_height: 1.0,
            });
            for samples in [2, 3] {
                r.samples = samples;
                for pose in [
                    Pose2::from_degrees(1.3, -6.1, 21.0),
                    Pose2::from_degrees(-4.2, -9.7, 133.0),
                ] {
                    let differ = off_reference(&r, &pose);
                    assert!(
                        differ == 0,
                        "{preset:?} {samples} {pose:?}: {differ} pixels differ"
                    );
                }
            }
        }
    }
}
