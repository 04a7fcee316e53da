//! Looks on one face four rays at a time: where rays known to meet a face first meet its
//! plane, and the texture cells there (`texture::cell_in_cells`), with AVX2 where the CPU has
//! it. Each lane runs the scalar path's operations in its order (no fused multiply-add; ⌊x⌋
//! exact either way), so both give the same cells. Hand-written: no crate intersects rays with
//! planes in lanes, and `wide` compiles to 128-bit halves without a target CPU.

/// Rays looked up together.
pub(crate) const LANES: usize = 4;

/// The x, y and z components of [`LANES`] rays, each by lane.
pub(crate) type Lanes3 = [[f64; LANES]; 3];

/// Lane `l`'s ray.
pub(crate) fn ray(rays: &Lanes3, l: usize) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(rays[0][l], rays[1][l], rays[2][l])
}

/// A face's plane as its looks need it: the offset along its normal from the camera centre
/// and the centre's coordinates in the plane, all in texture cells.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    pub(crate) offset: f64,
    pub(crate) centre: (f64, f64),
}

/// The cells seen in four lanes: indices along the face's two in-plane axes, lane l's valid
/// where bit l of `hit` is set (its ray meets the plane in front).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Cells {
    pub(crate) i: [i64; LANES],
    pub(crate) j: [i64; LANES],
    pub(crate) hit: u32,
}

impl Cells {
    /// Lane `l`'s cell, if its ray meets the plane.
    pub(crate) fn get(&self, l: usize) -> Option<(i64, i64)> {
        (self.hit >> l & 1 == 1).then(|| (self.i[l], self.j[l]))
    }
}

/// The cells that directions with components `d` (along the face's normal, then its two
/// in-plane axes; each by lane) see on `plane`.
pub(crate) fn cells(plane: &Plane, d: &Lanes3) -> Cells {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has AVX2.
        if let Some(cells) = unsafe { avx2::cells(plane, d) } {
            return cells;
        }
    }
    scalar(plane, d)
}

/// [`cells`] of the bilinear blends of four corner directions: `c[k][m]` corner m's
/// component along axis k (normal, a, b), `w[m][l]` corner m's weight in lane l; each
/// component c0·w0 + c1·w1 + c2·w2 + c3·w3 in that order.
pub(crate) fn cells_of_blends(plane: &Plane, c: &[[f64; 4]; 3], w: &[[f64; LANES]; 4]) -> Cells {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::avx2() {
        // SAFETY: the CPU has AVX2.
        if let Some(cells) = unsafe { avx2::cells_of_blends(plane, c, w) } {
            return cells;
        }
    }
    let d = c.map(|ck| {
        std::array::from_fn(|l| {
            ck[0] * w[0][l] + ck[1] * w[1][l] + ck[2] * w[2][l] + ck[3] * w[3][l]
        })
    });
    scalar(plane, &d)
}

/// The room as looks through it in lanes need it: its walls' (low, high) planes per axis and
/// its boxes' (min, max) corners, relative to the camera centre; the centre; the robot's
/// (cos, sin) axes. `Caster` holds them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Room<'a> {
    pub(crate) walls: &'a [(f64, f64); 3],
    pub(crate) boxes: &'a [([f64; 3], [f64; 3])],
    pub(crate) centre: [f64; 3],
    pub(crate) axes: (f64, f64),
}

/// What four rays see: each lane's surface and texture cell, valid where bit l of `hit` is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Hits {
    pub(crate) surface: [u32; LANES],
    pub(crate) cells: Cells,
}

/// `Caster::look_among` of four robot-frame rays (`r`: x, y, z by lane) up to the gray: the
/// surfaces and cells they see, trying the boxes of mask `boxes` only; with AVX2 where the
/// CPU has it, else `None` (as where a cell index passes ±2³¹): the caller then looks one
/// ray at a time.
pub(crate) fn hits(room: &Room, boxes: u64, r: &Lanes3) -> Option<Hits> {
    #[cfg(target_arch = "x86_64")]
    if room.boxes.len() <= 64 && crate::cpu::avx2() {
        // SAFETY: the CPU has AVX2.
        return unsafe { avx2::hits(room, boxes, r) };
    }
    let _ = (room, boxes, r);
    None
}

/// [`cells`] one lane at a time: the reference the AVX2 path equals.
fn scalar(plane: &Plane, [dn, da, db]: &[[f64; LANES]; 3]) -> Cells {
    let mut cells = Cells {
        i: [0; LANES],
        j: [0; LANES],
        hit: 0,
    };
    for l in 0..LANES {
        let t = plane.offset / dn[l];
        if t > 0.0 && t < f64::INFINITY {
            cells.i[l] = super::texture::floor(plane.centre.0 + da[l] * t);
            cells.j[l] = super::texture::floor(plane.centre.1 + db[l] * t);
            cells.hit |= 1 << l;
        }
    }
    cells
}

#[cfg(target_arch = "x86_64")]
pub(super) mod avx2 {
    use super::{Cells, Hits, Plane, Room, LANES};
    use std::arch::x86_64::*;

    /// Four values as a vector (lane l = `x[l]`).
    #[target_feature(enable = "avx2")]
    pub(in crate::render) fn load(x: &[f64; LANES]) -> __m256d {
        _mm256_setr_pd(x[0], x[1], x[2], x[3])
    }

    /// [`super::cells`] with AVX2; `None` where an index is beyond ±2³¹ (the scalar path
    /// then answers).
    #[target_feature(enable = "avx2")]
    pub(super) fn cells(plane: &Plane, [dn, da, db]: &[[f64; LANES]; 3]) -> Option<Cells> {
        meet(plane, load(dn), load(da), load(db))
    }

    /// [`super::cells_of_blends`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn cells_of_blends(
        plane: &Plane,
        c: &[[f64; 4]; 3],
        w: &[[f64; LANES]; 4],
    ) -> Option<Cells> {
        let w = [load(&w[0]), load(&w[1]), load(&w[2]), load(&w[3])];
        meet(plane, blend(&c[0], &w), blend(&c[1], &w), blend(&c[2], &w))
    }

    /// One component of the bilinear blends: ck[0]·w[0] + ck[1]·w[1] + ck[2]·w[2] + ck[3]·w[3]
    /// in that order, lane by lane.
    #[target_feature(enable = "avx2")]
    pub(in crate::render) fn blend(ck: &[f64; 4], w: &[__m256d; 4]) -> __m256d {
        let term = |m: usize| _mm256_mul_pd(_mm256_set1_pd(ck[m]), w[m]);
        _mm256_add_pd(
            _mm256_add_pd(_mm256_add_pd(term(0), term(1)), term(2)),
            term(3),
        )
    }

    /// The plane's parameter t = offset / dn, the in-plane points centre + d·t, their floors.
    #[target_feature(enable = "avx2")]
    pub(in crate::render) fn meet(
        plane: &Plane,
        dn: __m256d,
        da: __m256d,
        db: __m256d,
    ) -> Option<Cells> {
        let t = _mm256_div_pd(_mm256_set1_pd(plane.offset), dn);
        let front = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GT_OQ>(t, _mm256_setzero_pd()),
            _mm256_cmp_pd::<_CMP_LT_OQ>(t, _mm256_set1_pd(f64::INFINITY)),
        );
        let hit = _mm256_movemask_pd(front) as u32;
        // Lanes that miss hold 0, as in the scalar path; those that meet need indices that
        // fit in i32.
        let at = |centre: f64, d: __m256d| {
            let x = _mm256_add_pd(_mm256_set1_pd(centre), _mm256_mul_pd(d, t));
            _mm256_and_pd(_mm256_floor_pd(x), front)
        };
        let (i, j) = (at(plane.centre.0, da), at(plane.centre.1, db));
        if !fit(i, j, hit) {
            return None;
        }
        Some(Cells {
            i: lanes(_mm256_cvttpd_epi32(i)),
            j: lanes(_mm256_cvttpd_epi32(j)),
            hit,
        })
    }

    /// [`super::hits`] with AVX2: the walls' planes, then each box of the mask by its slab
    /// test, lane by lane as `Caster::look_among` (ties kept by the first, NaN compares
    /// false, `f64::min` as `min(far, t1)`), then the hit's in-plane point in cells.
    #[target_feature(enable = "avx2")]
    pub(super) fn hits(room: &Room, boxes: u64, r: &[[f64; LANES]; 3]) -> Option<Hits> {
        let (c, s) = (_mm256_set1_pd(room.axes.0), _mm256_set1_pd(room.axes.1));
        let (x, y) = (load(&r[0]), load(&r[1]));
        let d = [
            _mm256_sub_pd(_mm256_mul_pd(x, c), _mm256_mul_pd(y, s)),
            _mm256_add_pd(_mm256_mul_pd(x, s), _mm256_mul_pd(y, c)),
            load(&r[2]),
        ];
        let one = _mm256_set1_pd(1.0);
        let inv = d.map(|dk| _mm256_div_pd(one, dk));
        let (zero, eps) = (_mm256_setzero_pd(), _mm256_set1_pd(1e-9));
        let mut t = _mm256_set1_pd(f64::INFINITY);
        // Surface and axis of each lane's hit, as exact small integers in f64 lanes.
        let (mut surface, mut axis) = (zero, zero);
        for (k, (&(lo, hi), &inv)) in room.walls.iter().zip(&inv).enumerate() {
            let high = _mm256_cmp_pd::<_CMP_GT_OQ>(inv, zero);
            let plane = _mm256_blendv_pd(_mm256_set1_pd(lo), _mm256_set1_pd(hi), high);
            let tk = _mm256_mul_pd(plane, inv);
            let nearer = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(tk, eps),
                _mm256_cmp_pd::<_CMP_LT_OQ>(tk, t),
            );
            let wall = _mm256_add_pd(_mm256_set1_pd(2.0 * k as f64), _mm256_and_pd(high, one));
            t = _mm256_blendv_pd(t, tk, nearer);
            surface = _mm256_blendv_pd(surface, wall, nearer);
            axis = _mm256_blendv_pd(axis, _mm256_set1_pd(k as f64), nearer);
        }
        // A lane that meets no wall sees nothing (boxes are inside the room).
        let valid = _mm256_cmp_pd::<_CMP_LT_OQ>(t, _mm256_set1_pd(f64::INFINITY));
        let hit = _mm256_movemask_pd(valid) as u32;
        if hit == 0 {
            return Some(Hits {
                surface: [0; LANES],
                cells: Cells {
                    i: [0; LANES],
                    j: [0; LANES],
                    hit,
                },
            });
        }
        for (b, (lo, hi)) in room.boxes.iter().enumerate() {
            if boxes >> b & 1 == 0 {
                continue;
            }
            let (mut t0, mut t1) = (_mm256_set1_pd(f64::NEG_INFINITY), t);
            let mut face = zero;
            for k in 0..3 {
                let a = _mm256_mul_pd(_mm256_set1_pd(lo[k]), inv[k]);
                let bk = _mm256_mul_pd(_mm256_set1_pd(hi[k]), inv[k]);
                let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(a, bk);
                let near = _mm256_blendv_pd(bk, a, lt);
                let far = _mm256_blendv_pd(a, bk, lt);
                let f = _mm256_blendv_pd(
                    _mm256_set1_pd(2.0 * k as f64 + 1.0),
                    _mm256_set1_pd(2.0 * k as f64),
                    lt,
                );
                let later = _mm256_cmp_pd::<_CMP_GT_OQ>(near, t0);
                t0 = _mm256_blendv_pd(t0, near, later);
                face = _mm256_blendv_pd(face, f, later);
                // f64::min(t1, far): t1 where far is NaN (t1 never is).
                t1 = _mm256_min_pd(far, t1);
            }
            let enters = _mm256_and_pd(
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_LE_OQ>(t0, t1),
                    _mm256_cmp_pd::<_CMP_GT_OQ>(t0, eps),
                ),
                _mm256_cmp_pd::<_CMP_LT_OQ>(t0, t),
            );
            let own = _mm256_add_pd(_mm256_set1_pd(6.0 + 6.0 * b as f64), face);
            t = _mm256_blendv_pd(t, t0, enters);
            surface = _mm256_blendv_pd(surface, own, enters);
            axis = _mm256_blendv_pd(
                axis,
                _mm256_floor_pd(_mm256_mul_pd(face, _mm256_set1_pd(0.5))),
                enters,
            );
        }
        // The hit's point, and its coordinates on the surface (axis 0: y, z; 1: x, z; 2: x, y).
        let p = std::array::from_fn::<_, 3, _>(|k| {
            _mm256_add_pd(_mm256_set1_pd(room.centre[k]), _mm256_mul_pd(d[k], t))
        });
        let a = _mm256_blendv_pd(p[0], p[1], _mm256_cmp_pd::<_CMP_EQ_OQ>(axis, zero));
        let b = _mm256_blendv_pd(
            p[2],
            p[1],
            _mm256_cmp_pd::<_CMP_EQ_OQ>(axis, _mm256_set1_pd(2.0)),
        );
        let cell = _mm256_set1_pd(crate::render::texture::CELL);
        let i = _mm256_and_pd(_mm256_floor_pd(_mm256_div_pd(a, cell)), valid);
        let j = _mm256_and_pd(_mm256_floor_pd(_mm256_div_pd(b, cell)), valid);
        if !fit(i, j, hit) {
            return None;
        }
        let surface = lanes(_mm256_cvttpd_epi32(_mm256_and_pd(surface, valid)));
        Some(Hits {
            surface: surface.map(|s| s as u32),
            cells: Cells {
                i: lanes(_mm256_cvttpd_epi32(i)),
                j: lanes(_mm256_cvttpd_epi32(j)),
                hit,
            },
        })
    }

    /// Whether the cell indices `i`, `j` of the lanes in mask `hit` fit in i32.
    #[target_feature(enable = "avx2")]
    fn fit(i: __m256d, j: __m256d, hit: u32) -> bool {
        let limit = _mm256_set1_pd(2_147_483_647.0);
        let small = |x: __m256d| {
            let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
            _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(abs, limit)) as u32
        };
        small(i) & small(j) & hit == hit
    }

    /// The four i32 lanes of `x`, widened.
    #[target_feature(enable = "avx2")]
    fn lanes(x: __m128i) -> [i64; LANES] {
        [
            i64::from(_mm_cvtsi128_si32(x)),
            i64::from(_mm_extract_epi32::<1>(x)),
            i64::from(_mm_extract_epi32::<2>(x)),
            i64::from(_mm_extract_epi32::<3>(x)),
        ]
    }
}

/// Deterministic numbers uniform in [−½, ½) (a 64-bit LCG) for the renderer's tests.
#[cfg(test)]
pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Directions of every kind (in front, behind, parallel, NaN, far out, on cell edges):
    /// the dispatched path (AVX2 here) sees the cells the scalar reference sees, lane by lane.
    #[test]
    fn lanes_see_the_scalar_cells() {
        // Without AVX2 the dispatched path is the scalar one: the comparison checks nothing.
        crate::cpu::lanes_or_note("lanes_see_the_scalar_cells");
        let mut next = uniform(7);
        let specials = [0.0, -0.0, f64::NAN, 1e-300, -1e-12, 1e12, 0.5, 2.0];
        for case in 0..20_000 {
            let plane = Plane {
                offset: 10.0 * next(),
                centre: (30.0 * next(), 30.0 * next()),
            };
            let mut d: [[f64; LANES]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| next()));
            if case % 7 == 0 {
                d[0][case % LANES] = specials[case % specials.len()];
            }
            assert_eq!(
                cells(&plane, &d),
                scalar(&plane, &d),
                "{case}: {plane:?} {d:?}"
            );
            let c: [[f64; 4]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| next()));
            let w: [[f64; LANES]; 4] =
                std::array::from_fn(|_| std::array::from_fn(|_| next() + 0.5));
            let blended = c.map(|ck| {
                std::array::from_fn(|l| {
                    ck[0] * w[0][l] + ck[1] * w[1][l] + ck[2] * w[2][l] + ck[3] * w[3][l]
                })
            });
            assert_eq!(
                cells_of_blends(&plane, &c, &w),
                scalar(&plane, &blended),
                "{case}"
            );
        }
    }

    /// A lane whose index passes i32 falls back to the scalar floor instead of wrapping.
    #[test]
    fn far_cells_are_not_wrapped() {
        let plane = Plane {
            offset: 1.0,
            centre: (0.0, 0.0),
        };
        let d = [
            [1e-12, 1.0, 1.0, 1.0],
            [1.0, 0.5, -0.5, 2.5],
            [-1.0, 0.25, 0.75, -2.5],
        ];
        let got = cells(&plane, &d);
        assert_eq!(got, scalar(&plane, &d));
        assert_eq!(got.get(0), Some((1_000_000_000_000, -1_000_000_000_000)));
        assert_eq!(got.get(3), Some((2, -3)));
    }
}
