use nalgebra::{Point3, Vector3};

/// An axis-aligned box standing in the room (a crate, a cupboard, a panel), metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slab {
    pub min: Point3<f64>,
    pub max: Point3<f64>,
}

/// The textured 3D room of the renderer: floor (z = 0), ceiling, four walls, and boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct Room3 {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub height: f64,
    pub boxes: Vec<Slab>,
    /// Which textures cover the surfaces (0: the reference room's).
    pub texture_seed: u64,
}

/// Where a ray meets the scene: the point, which surface, and texture coordinates on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub point: Point3<f64>,
    pub t: f64,
    /// Surface id: walls 0–3, floor 4, ceiling 5, box k face f at 6 + 6k + f.
    pub surface: u32,
    /// Coordinates on the surface, metres.
    pub uv: (f64, f64),
    /// The room's texture seed.
    pub seed: u64,
}

impl Default for Room3 {
    /// The reference room of docs/method.md (x ∈ [−12, 12] m, y ∈ [−22, 8] m), 4 m high, with
    /// boxes and a panel at different depths, clear of the Table 1 paths.
    fn default() -> Self {
        let b = |a: [f64; 3], c: [f64; 3]| Slab {
            min: Point3::new(a[0], a[1], a[2]),
            max: Point3::new(c[0], c[1], c[2]),
        };
        Self {
            x: (-12.0, 12.0),
            y: (-22.0, 8.0),
            height: 4.0,
            boxes: vec![
                b([-8.0, -18.0, 0.0], [-6.0, -16.0, 1.5]),
                b([5.0, -13.0, 0.0], [7.0, -11.5, 2.0]),
                b([-3.0, 3.0, 0.0], [-1.0, 5.0, 1.2]),
                b([2.0, -20.0, 0.5], [6.0, -19.8, 2.5]),
                b([-11.5, -6.0, 0.0], [-10.5, -2.0, 3.0]),
            ],
            texture_seed: 0,
        }
    }
}

/// Entry distance and face of a ray into a box (slab test with the ray's inverse direction
/// `inv`, zero components marked by `None`), if it enters in front of the origin and before
/// `limit`.
fn enter_box(o: &Point3<f64>, inv: &[Option<f64>; 3], s: &Slab, limit: f64) -> Option<(f64, u32)> {
    let (mut t0, mut t1, mut face) = (f64::NEG_INFINITY, limit, 0);
    for k in 0..3 {
        let Some(inv) = inv[k] else {
            if o[k] < s.min[k] || o[k] > s.max[k] {
                return None;
            }
            continue;
        };
        let (a, b) = ((s.min[k] - o[k]) * inv, (s.max[k] - o[k]) * inv);
        let (near, far, f) = if a < b {
            (a, b, 2 * k)
        } else {
            (b, a, 2 * k + 1)
        };
        if near > t0 {
            (t0, face) = (near, f as u32);
        }
        t1 = t1.min(far);
        if t0 > t1 {
            return None;
        }
    }
    (t0 > 1e-9).then_some((t0, face))
}

/// The two coordinates spanning a face perpendicular to `axis`.
fn face_uv(p: &Point3<f64>, axis: usize) -> (f64, f64) {
    match axis {
        0 => (p.y, p.z),
        1 => (p.x, p.z),
        _ => (p.x, p.y),
    }
}

impl Room3 {
    /// The first surface a ray from inside the room meets.
    pub fn cast(&self, o: &Point3<f64>, d: &Vector3<f64>) -> Option<Hit> {
        let d = d.try_normalize(1e-15)?;
        let inv: [Option<f64>; 3] =
            std::array::from_fn(|k| (d[k].abs() > 1e-15).then(|| 1.0 / d[k]));
        let (mut t, mut surface, mut axis) = self.exit(o, &inv)?;
        for (k, s) in self.boxes.iter().enumerate() {
            if let Some((tb, face)) = enter_box(o, &inv, s, t) {
                if tb < t {
                    (t, surface, axis) = (tb, 6 + 6 * k as u32 + face, face as usize / 2);
                }
            }
        }
        let point = o + d * t;
        Some(Hit {
            point,
            t,
            surface,
            uv: face_uv(&point, axis),
            seed: self.texture_seed,
        })
    }

    /// Where the ray leaves the room's box (walls, floor, ceiling): distance, surface, axis.
    fn exit(&self, o: &Point3<f64>, inv: &[Option<f64>; 3]) -> Option<(f64, u32, usize)> {
        let bounds = [self.x, self.y, (0.0, self.height)];
        let mut best: Option<(f64, u32, usize)> = None;
        for (k, (lo, hi)) in bounds.iter().enumerate() {
            let Some(inv) = inv[k] else { continue };
            let (plane, high) = if inv > 0.0 { (*hi, 1) } else { (*lo, 0) };
            let t = (plane - o[k]) * inv;
            if t > 1e-9 && best.is_none_or(|b| t < b.0) {
                // Walls 0–3 (x low, x high, y low, y high), floor 4, ceiling 5.
                best = Some((t, 2 * k as u32 + high, k));
            }
        }
        best
    }
}
