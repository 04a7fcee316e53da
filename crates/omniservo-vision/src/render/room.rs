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
}

impl Default for Room3 {
    /// The reference room of DESIGN.md (x ∈ [−12, 12] m, y ∈ [−22, 8] m), 4 m high, with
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
        }
    }
}

/// Entry distance of a ray into a box (slab test), if it enters in front of the origin.
fn enter_box(o: &Point3<f64>, d: &Vector3<f64>, s: &Slab) -> Option<(f64, usize)> {
    let (mut t0, mut t1, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if o[k] < s.min[k] || o[k] > s.max[k] {
                return None;
            }
            continue;
        }
        let (a, b) = ((s.min[k] - o[k]) / d[k], (s.max[k] - o[k]) / d[k]);
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        if near > t0 {
            (t0, axis) = (near, k);
        }
        t1 = t1.min(far);
    }
    (t0 <= t1 && t0 > 1e-9).then(|| {
        let face = 2 * axis + usize::from(d[axis] < 0.0);
        (t0, face)
    })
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
        let mut best = self.exit(o, &d)?;
        for (k, s) in self.boxes.iter().enumerate() {
            if let Some((t, face)) = enter_box(o, &d, s) {
                if t < best.t {
                    let point = o + d * t;
                    best = Hit {
                        point,
                        t,
                        surface: 6 + 6 * k as u32 + face as u32,
                        uv: face_uv(&point, face / 2),
                    };
                }
            }
        }
        Some(best)
    }

    /// Where the ray leaves the room's box (walls, floor, ceiling).
    fn exit(&self, o: &Point3<f64>, d: &Vector3<f64>) -> Option<Hit> {
        let bounds = [self.x, self.y, (0.0, self.height)];
        let mut best: Option<(f64, usize, bool)> = None;
        for (k, (lo, hi)) in bounds.iter().enumerate() {
            let (plane, high) = if d[k] > 1e-15 {
                (*hi, true)
            } else if d[k] < -1e-15 {
                (*lo, false)
            } else {
                continue;
            };
            let t = (plane - o[k]) / d[k];
            if t > 1e-9 && best.is_none_or(|b| t < b.0) {
                best = Some((t, k, high));
            }
        }
        let (t, k, high) = best?;
        let point = o + d * t;
        let surface = match (k, high) {
            (0, false) => 0,
            (0, true) => 1,
            (1, false) => 2,
            (1, true) => 3,
            (_, false) => 4,
            (_, true) => 5,
        };
        Some(Hit {
            point,
            t,
            surface,
            uv: face_uv(&point, k),
        })
    }
}
