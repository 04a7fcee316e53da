use nalgebra::{Point3, Vector3};
use omniservo::Pose2;

use super::room::Room3;
use super::texture::{self, Grays};

/// The room as seen from one robot pose, prepared for many rays: the rotation taken once,
/// the planes and boxes relative to the camera centre, slab tests without branches on the
/// ray's sign. Rays need not be unit vectors. [`Room3::cast`] stays the reference it is
/// tested against.
pub(crate) struct Caster {
    centre: Point3<f64>,
    /// The centre in texture cells ([`texture::in_cells`]).
    centre_cells: [f64; 3],
    /// The robot's (right, forward) axes in world coordinates.
    axes: (f64, f64),
    /// The room's (low, high) planes per axis, relative to the centre.
    walls: [(f64, f64); 3],
    /// Each box's (min, max) corners relative to the centre.
    boxes: Vec<([f64; 3], [f64; 3])>,
    /// Each box's bounding sphere as seen from the camera centre.
    spheres: Vec<Sphere>,
}

/// A bounding sphere seen from the camera centre: the unit direction to its centre and the
/// sine and cosine of its angular radius (widened by [`CONE_MARGIN`]; sin ≥ 1 when the camera
/// is inside it).
struct Sphere {
    dir: Vector3<f64>,
    sin: f64,
    cos: f64,
}

impl Sphere {
    fn new(centre: Vector3<f64>, radius: f64) -> Self {
        let dist = centre.norm();
        let sin = radius / dist + CONE_MARGIN;
        Self {
            dir: centre / dist,
            sin,
            cos: (1.0 - sin * sin).max(0.0).sqrt(),
        }
    }
}

impl Caster {
    pub(crate) fn new(room: &Room3, pose: &Pose2, centre: Point3<f64>) -> Self {
        let (sin, cos) = pose.phi.sin_cos();
        let o = [centre.x, centre.y, centre.z];
        let rel = |p: &Point3<f64>| std::array::from_fn(|k| p[k] - o[k]);
        let (cx, cy) = texture::in_cells((centre.x, centre.y));
        Self {
            centre,
            centre_cells: [cx, cy, texture::in_cells((centre.z, 0.0)).0],
            axes: (cos, sin),
            walls: [
                (room.x.0 - o[0], room.x.1 - o[0]),
                (room.y.0 - o[1], room.y.1 - o[1]),
                (-o[2], room.height - o[2]),
            ],
            boxes: room
                .boxes
                .iter()
                .map(|s| (rel(&s.min), rel(&s.max)))
                .collect(),
            spheres: room
                .boxes
                .iter()
                .map(|s| {
                    let c: [f64; 3] = rel(&nalgebra::center(&s.min, &s.max));
                    Sphere::new(Vector3::from(c), 0.5 * (s.max - s.min).norm())
                })
                .collect(),
        }
    }

    /// The robot's (right, forward) axes in world coordinates: (cos φ, sin φ).
    pub(crate) fn axes(&self) -> (f64, f64) {
        self.axes
    }

    /// A robot-frame ray as a world direction (see `Renderer::to_world`).
    pub(crate) fn world(&self, ray: &Vector3<f64>) -> [f64; 3] {
        let (c, s) = self.axes;
        [ray.x * c - ray.y * s, ray.x * s + ray.y * c, ray.z]
    }

    /// The texture's gray level and cell seen along a robot-frame ray, as
    /// `texture::shade(room.cast(…))` gives them (grays through `grays`).
    #[cfg(test)]
    pub(crate) fn look(&self, ray: &Vector3<f64>, grays: &mut Grays) -> Option<(f64, u64)> {
        self.look_among(ray, u64::MAX, grays)
    }

    /// [`Caster::look`] for a ray known to miss every box whose bit (box k, bit k; boxes past
    /// the 64th are always tried) is clear in `boxes` ([`Caster::boxes_in_cone`]).
    pub(crate) fn look_among(
        &self,
        ray: &Vector3<f64>,
        boxes: u64,
        grays: &mut Grays,
    ) -> Option<(f64, u64)> {
        let (surface, uv) = self.hit_among(ray, boxes)?;
        Some(grays.shade_at(surface, uv))
    }

    /// [`Caster::look_among`] of the rays of four lanes (robot frame, x, y, z by lane; NaN
    /// in a spare lane sees nothing), at once where the CPU allows ([`super::lanes::hits`]).
    pub(crate) fn looks_among(
        &self,
        rays: &super::lanes::Lanes3,
        boxes: u64,
        grays: &mut Grays,
    ) -> [Option<(f64, u64)>; super::lanes::LANES] {
        match super::lanes::hits(&self.lanes_room(), boxes, rays) {
            Some(hits) => std::array::from_fn(|l| {
                let cell = hits.cells.get(l)?;
                let cell = texture::cell(hits.surface[l], cell);
                Some((grays.gray(hits.surface[l], cell), cell.2))
            }),
            None => {
                std::array::from_fn(|l| self.look_among(&super::lanes::ray(rays, l), boxes, grays))
            }
        }
    }

    /// The room as [`super::lanes::hits`] reads it.
    pub(crate) fn lanes_room(&self) -> super::lanes::Room<'_> {
        super::lanes::Room {
            walls: &self.walls,
            boxes: &self.boxes,
            centre: [self.centre.x, self.centre.y, self.centre.z],
            axes: self.axes,
        }
    }

    /// The surface a robot-frame ray meets first among the walls and the boxes of mask
    /// `boxes` (as in [`Caster::look_among`]), and the point's coordinates on it, metres.
    pub(crate) fn hit_among(&self, ray: &Vector3<f64>, boxes: u64) -> Option<(u32, (f64, f64))> {
        let d = self.world(ray);
        // A zero component gives ±∞, which the comparisons below treat as "never".
        let inv = d.map(|x| 1.0 / x);
        let (mut t, mut surface, mut axis) = (f64::INFINITY, 0, 0);
        for (k, (&(lo, hi), &inv)) in self.walls.iter().zip(&inv).enumerate() {
            let (plane, high) = if inv > 0.0 { (hi, 1) } else { (lo, 0) };
            let tk = plane * inv;
            if tk > 1e-9 && tk < t {
                (t, surface, axis) = (tk, 2 * k as u32 + high, k);
            }
        }
        if !t.is_finite() {
            return None;
        }
        let may_meet = |b: usize| boxes.checked_shr(b as u32).is_none_or(|m| m & 1 == 1);
        for (b, (lo, hi)) in self.boxes.iter().enumerate().filter(|(b, _)| may_meet(*b)) {
            if let Some((tb, face)) = enter(lo, hi, &inv, t) {
                (t, surface, axis) = (tb, 6 + 6 * b as u32 + face, face as usize / 2);
            }
        }
        Some((surface, self.uv(axis, &d, t)))
    }

    /// The plane of a surface, for rays known to meet it first ([`super::lanes`]).
    pub(crate) fn face(&self, surface: u32) -> Face {
        let (axis, high, (lo, hi)) = match surface {
            0..6 => {
                let axis = surface as usize / 2;
                (axis, surface % 2 == 1, self.walls[axis])
            }
            _ => {
                let face = (surface - 6) % 6;
                let axis = face as usize / 2;
                let (lo, hi) = &self.boxes[(surface as usize - 6) / 6];
                (axis, face % 2 == 1, (lo[axis], hi[axis]))
            }
        };
        let plane = if high { hi } else { lo };
        let (a, b) = match axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        Face {
            surface,
            order: [axis, a, b],
            plane_cells: texture::in_cells((plane, 0.0)).0,
        }
    }

    /// `face`'s plane as its looks in lanes need it ([`super::lanes`]).
    pub(crate) fn plane(&self, face: &Face) -> super::lanes::Plane {
        let [_, a, b] = face.order;
        super::lanes::Plane {
            offset: face.plane_cells,
            centre: (self.centre_cells[a], self.centre_cells[b]),
        }
    }

    /// The boxes (bit k for box k) that may be seen within the cone of four robot-frame rays
    /// (a block's corners), widened by a margin for the mirror's curvature between them:
    /// where no box but a face's own is in it, rays that meet that face at the corners meet it
    /// everywhere (walls and a box's faces are convex). A room of more than 64 boxes has every
    /// bit set: no shortcut, every ray cast through the whole room.
    pub(crate) fn boxes_in_cone(&self, rays: &[Vector3<f64>; 4]) -> u64 {
        if self.spheres.len() > 64 {
            return u64::MAX;
        }
        let d = rays.map(|r| Vector3::from(self.world(&r)).normalize());
        let axis = (d[0] + d[1] + d[2] + d[3]).normalize();
        let cos_half = d.iter().map(|r| r.dot(&axis)).fold(1.0, f64::min);
        let sin_half = (1.0 - cos_half * cos_half).max(0.0).sqrt();
        self.spheres
            .iter()
            .enumerate()
            .filter(|(_, s)| {
                // Seen iff the angle from the axis to the sphere's centre is less than the
                // cone's half angle plus the sphere's angular radius: cos(angle) > cos(half + s).
                s.sin >= 1.0 || s.dir.dot(&axis) > cos_half * s.cos - sin_half * s.sin
            })
            .fold(0, |mask, (k, _)| mask | 1 << k)
    }

    /// Coordinates on a face perpendicular to `axis` of the point at `t` along `d`.
    fn uv(&self, axis: usize, d: &[f64; 3], t: f64) -> (f64, f64) {
        let p = |k: usize| self.centre[k] + d[k] * t;
        match axis {
            0 => (p(1), p(2)),
            1 => (p(0), p(2)),
            _ => (p(0), p(1)),
        }
    }
}

/// A surface's plane: the surface, the axis it is perpendicular to, its offset from the
/// camera centre along that axis.
pub(crate) struct Face {
    pub(crate) surface: u32,
    /// The axis the face is perpendicular to, then its two in-plane axes in `uv`'s order.
    order: [usize; 3],
    /// The plane's offset in texture cells.
    plane_cells: f64,
}

impl Face {
    /// The axis the face is perpendicular to, then its two in-plane axes.
    pub(crate) fn order(&self) -> [usize; 3] {
        self.order
    }

    /// The gray and key of cell (i, j) of this face.
    pub(crate) fn shade_cell(&self, cell: (i64, i64), grays: &mut Grays) -> (f64, u64) {
        let cell = texture::cell(self.surface, cell);
        (grays.gray(self.surface, cell), cell.2)
    }
}

/// Angular margin (sine) added to a box's bounding sphere in [`Caster::boxes_in_cone`]: the
/// rays between a block's corners leave the cone of its corner rays by far less (0.6°).
const CONE_MARGIN: f64 = 0.01;

/// Entry distance and face of a ray into a box (slab test), if it enters in front of the
/// centre and before `limit`. The slab test of `room::enter_box` on bounds relative to the
/// centre, parallel rays as ±∞ instead of a branch; kept apart on purpose: `Room3::cast` is
/// the reference this file is tested against.
fn enter(lo: &[f64; 3], hi: &[f64; 3], inv: &[f64; 3], limit: f64) -> Option<(f64, u32)> {
    let (mut t0, mut t1, mut face) = (f64::NEG_INFINITY, limit, 0);
    for k in 0..3 {
        let (a, b) = (lo[k] * inv[k], hi[k] * inv[k]);
        let (near, far, f) = if a < b {
            (a, b, 2 * k)
        } else {
            (b, a, 2 * k + 1)
        };
        if near > t0 {
            (t0, face) = (near, f as u32);
        }
        t1 = t1.min(far);
    }
    (t0 <= t1 && t0 > 1e-9 && t0 < limit).then_some((t0, face))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::lanes::{self, LANES};

    /// Rays in lanes (AVX2 here) against the one-ray path: the same surface and cell in every
    /// lane, for rays of every direction (axis-aligned ones and NaN lanes among them), from
    /// poses inside and beside the boxes, with every box or some of them tried.
    #[test]
    fn hits_in_lanes_are_the_hits_one_by_one() {
        if !crate::cpu::lanes_or_note("hits_in_lanes_are_the_hits_one_by_one") {
            // The one-ray path is the reference: `looks_are_the_reference_casts`.
            return;
        }
        let room = Room3::default();
        let mut next = lanes::uniform(3);
        let mut compared = 0;
        for case in 0..4000 {
            let pose = Pose2::from_degrees(20.0 * next(), -7.0 + 28.0 * next(), 360.0 * next());
            let centre = Point3::new(pose.x, pose.y, 1.0 + next());
            let caster = Caster::new(&room, &pose, centre);
            let mut rays: lanes::Lanes3 = std::array::from_fn(|_| std::array::from_fn(|_| next()));
            match case % 5 {
                0 => rays[case % 3][case % LANES] = 0.0,
                1 => (0..3).for_each(|k| rays[k][case % LANES] = f64::NAN),
                _ => {}
            }
            let mask = if case % 3 == 0 {
                u64::MAX
            } else {
                case as u64 * 2654435761
            };
            let Some(hits) = lanes::hits(&caster.lanes_room(), mask, &rays) else {
                continue;
            };
            for l in 0..LANES {
                let ray = lanes::ray(&rays, l);
                let want = caster.hit_among(&ray, mask).map(|(surface, uv)| {
                    let (i, j, _) = texture::cell_at(surface, uv);
                    (surface, (i, j))
                });
                let got = hits.cells.get(l).map(|cell| (hits.surface[l], cell));
                assert_eq!(
                    got, want,
                    "case {case} lane {l}: {pose:?} {ray:?} mask {mask:x}"
                );
                compared += 1;
            }
        }
        assert!(compared > 15_000, "{compared}");
    }
    use crate::render::{texture, Renderer};
    use nalgebra::Point2;
    use omniservo::{CameraModel, CameraPreset};

    /// Every pixel of every preset from generic poses (off the symmetric angles and the boxes'
    /// planes, where a sub-ulp difference decides a tie between two cells): the same gray
    /// and cell as the reference cast.
    #[test]
    fn looks_are_the_reference_casts() {
        let room = Room3::default();
        for preset in CameraPreset::ALL {
            let cam = preset.camera();
            for pose in [
                Pose2::from_degrees(1.3, -6.1, 21.0),
                Pose2::from_degrees(-4.2, -9.7, 133.0),
                Pose2::from_degrees(3.7, 2.1, -67.0),
            ] {
                let centre = Point3::new(pose.x, pose.y, 1.0);
                let caster = Caster::new(&room, &pose, centre);
                let mut grays = Grays::new(room.texture_seed);
                let (mut seen, mut same) = (0, 0);
                for v in 0..cam.height {
                    for u in 0..cam.width {
                        let px = Point2::new(f64::from(u) + 0.25, f64::from(v) - 0.125);
                        let Some(ray) = cam.unproject(&px) else {
                            continue;
                        };
                        let hit = room.cast(&centre, &Renderer::to_world(&pose, &ray));
                        seen += 1;
                        same += usize::from(
                            caster.look(&ray, &mut grays) == hit.map(|h| texture::shade(&h)),
                        );
                    }
                }
                assert!(
                    seen > 200_000 && same == seen,
                    "{preset:?} {pose:?}: {same}/{seen}"
                );
            }
        }
    }
}
