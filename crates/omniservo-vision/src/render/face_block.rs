//! A block whose rays may meet only one face (most blocks that are not uniform): its pixel
//! corners' cells, then its pixels, in one AVX2 pass. The arithmetic is `looks_on`'s and
//! `Renderer::supersample_on`'s, operation for operation and in their order (the rotation
//! as `Caster::world`, no fused multiply-add), so the pixels are theirs; the pass only drops
//! the per-corner `Option`s, the calls between them and the cache lookups of cells already
//! seen at a pixel's corners (#23).

use super::cast::{Caster, Face};
use super::lanes::{Plane, LANES};
use super::rays::{RayTable, WeightLanes};
use super::texture::{self, Grays};
use super::{Block, CORNERS};

/// What a face block needs besides its pixels: the caster (for the rotation and the
/// plane), the face, the ray table (corner rays and sub-sample weights).
pub(super) struct FaceBlock<'a> {
    pub(super) caster: &'a Caster,
    pub(super) face: &'a Face,
    pub(super) table: &'a RayTable,
}

/// A pixel some of whose corners miss the face: `other(u, v, none_hit, grays)` gives its
/// gray (the renderer's general path).
pub(super) type Other<'o> = dyn FnMut(u32, u32, bool, &mut Grays) -> f64 + 'o;

impl FaceBlock<'_> {
    /// Writes block `b`'s pixels into `band` (`width` pixels a row) and returns true; false
    /// when this CPU has no AVX2 or a cell index passes ±2³¹ (the caller then resolves the
    /// block the general way, which rewrites every pixel).
    pub(super) fn render(
        &self,
        b: &Block,
        (band, width): (&mut [u8], u32),
        grays: &mut Grays,
        other: &mut Other,
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::avx2() {
            // SAFETY: the CPU has AVX2.
            return unsafe { avx2::render(self, b, (band, width), grays, other) };
        }
        let _ = (b, band, width, grays, other);
        false
    }
}

/// Corners a block holds, rounded up to whole chunks of lanes.
const PADDED: usize = CORNERS.next_multiple_of(LANES);

// A row of a block's pixels is one vector of keys (`one_key`), its corners bits of a u32.
const _: () = assert!(super::BLOCK as usize <= LANES && PADDED <= 32);

/// A block's pixel corners on the face, row by row: their directions' components (normal,
/// then in-plane, as the face orders them), cells, keys and grays; bit k of `hit` where
/// corner k's ray meets the plane in front.
struct Corners {
    d: [[f64; PADDED]; 3],
    i: [i64; PADDED],
    j: [i64; PADDED],
    keys: [u64; PADDED],
    grays: [f64; PADDED],
    hit: u32,
}

impl Corners {
    fn new() -> Self {
        Self {
            d: [[f64::NAN; PADDED]; 3],
            i: [0; PADDED],
            j: [0; PADDED],
            keys: [0; PADDED],
            grays: [0.0; PADDED],
            hit: 0,
        }
    }

    /// The grays of the corners that meet the plane, `n` a row: a corner's gray is its left
    /// or upper neighbour's when they share a key (cells span many pixels), else the cache's.
    fn shade(&mut self, (n, rows): (usize, usize), surface: u32, grays: &mut Grays) {
        let hit = self.hit;
        let same = |k: usize, q: usize| hit >> q & 1 == 1 && self.keys[q] == self.keys[k];
        for row in 0..rows {
            for k in (row * n..(row + 1) * n).filter(|&k| hit >> k & 1 == 1) {
                self.grays[k] = if k > row * n && same(k, k - 1) {
                    self.grays[k - 1]
                } else if row > 0 && same(k, k - n) {
                    self.grays[k - n]
                } else {
                    grays.gray(surface, (self.i[k], self.j[k], self.keys[k]))
                };
            }
        }
    }

    /// The gray of cell `cell` of `surface`: one of the pixel's corners' (`quad`) when it
    /// is theirs (most sub-samples are), else the cache's.
    fn gray_of(&self, quad: &[usize; 4], surface: u32, cell: (i64, i64), grays: &mut Grays) -> f64 {
        match quad.iter().find(|&&k| (self.i[k], self.j[k]) == cell) {
            Some(&k) => self.grays[k],
            None => grays.gray(surface, texture::cell(surface, cell)),
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::lanes::avx2::{blend, load, meet};
    use super::*;
    use std::arch::x86_64::*;

    /// [`FaceBlock::render`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn render(
        fb: &FaceBlock,
        b: &Block,
        (band, width): (&mut [u8], u32),
        grays: &mut Grays,
        other: &mut Other,
    ) -> bool {
        let plane = fb.caster.plane(fb.face);
        let surface = fb.face.surface;
        let mut c = Corners::new();
        if !corners(fb, &plane, b, &mut c) {
            return false;
        }
        let n = (b.cols + 1) as usize;
        c.shade((n, (b.rows + 1) as usize), surface, grays);
        for r in 0..b.rows as usize {
            let out = &mut band[r * width as usize + b.u0 as usize..];
            let (top, bottom) = (c.hit >> (r * n), c.hit >> ((r + 1) * n));
            // Bit `col`: pixel col's four corners meet the plane, or none does.
            let lit = top & top >> 1 & bottom & bottom >> 1;
            let unlit = !(top | top >> 1 | bottom | bottom >> 1);
            let same = one_key(&c, r * n, n) & lit;
            for (col, out) in out[..b.cols as usize].iter_mut().enumerate() {
                let k = r * n + col;
                let gray = if same >> col & 1 == 1 {
                    c.grays[k]
                } else if lit >> col & 1 == 1 {
                    let quad = [k, k + 1, k + n, k + n + 1];
                    match supersample(&c, &quad, &plane, surface, &fb.table.weights, grays) {
                        Some(g) => g,
                        None => return false,
                    }
                } else {
                    let (u, v) = (b.u0 + col as u32, b.v0 + r as u32);
                    other(u, v, unlit >> col & 1 == 1, grays)
                };
                *out = (255.0 * gray + 0.5) as u8;
            }
        }
        true
    }

    /// Bit p: the corners k + p, k + p + 1, k + n + p and k + n + p + 1 (pixel p of the row
    /// from corner k, `n` corners a row) have one key, for p < [`LANES`].
    #[target_feature(enable = "avx2")]
    fn one_key(c: &Corners, k: usize, n: usize) -> u32 {
        let at = |q: usize| {
            let keys: &[u64; LANES] = c.keys[q..q + LANES].try_into().expect("a chunk");
            // SAFETY: `keys` holds LANES u64s; unaligned load.
            unsafe { _mm256_loadu_si256(keys.as_ptr().cast()) }
        };
        let (a, b, cc, d) = (at(k), at(k + 1), at(k + n), at(k + n + 1));
        let eq = _mm256_and_si256(
            _mm256_and_si256(_mm256_cmpeq_epi64(a, b), _mm256_cmpeq_epi64(a, cc)),
            _mm256_cmpeq_epi64(a, d),
        );
        _mm256_movemask_pd(_mm256_castsi256_pd(eq)) as u32
    }

    /// Fills `c` with the block's pixel corners on the face, [`LANES`] at a time in
    /// `looks_on`'s order; false when an index passes ±2³¹.
    #[target_feature(enable = "avx2")]
    fn corners(fb: &FaceBlock, plane: &Plane, b: &Block, c: &mut Corners) -> bool {
        let n = (b.cols + 1) as usize;
        let count = n * (b.rows + 1) as usize;
        // The robot-frame rays, x, y, z by corner; unlit corners and the padding are NaN,
        // which meet nothing.
        let mut r = [[f64::NAN; PADDED]; 3];
        for row in 0..=b.rows {
            let rays = fb.table.row(b.u0, b.v0 + row, n);
            for (col, ray) in rays.iter().enumerate() {
                let k = row as usize * n + col;
                (r[0][k], r[1][k], r[2][k]) = (ray[0], ray[1], ray[2]);
            }
        }
        let (cos, sin) = fb.caster.axes();
        let (cos, sin) = (_mm256_set1_pd(cos), _mm256_set1_pd(sin));
        let order = fb.face.order();
        for start in (0..count).step_by(LANES) {
            let at = |k: usize| load(r[k][start..start + LANES].try_into().expect("a chunk"));
            let (x, y) = (at(0), at(1));
            // `Caster::world`: x·cos − y·sin, x·sin + y·cos, z.
            let world = [
                _mm256_sub_pd(_mm256_mul_pd(x, cos), _mm256_mul_pd(y, sin)),
                _mm256_add_pd(_mm256_mul_pd(x, sin), _mm256_mul_pd(y, cos)),
                at(2),
            ];
            let d = order.map(|axis| world[axis]);
            for (slot, dk) in d.iter().enumerate() {
                let out: &mut [f64; LANES] = (&mut c.d[slot][start..start + LANES])
                    .try_into()
                    .expect("a chunk");
                // SAFETY: `out` holds LANES doubles; unaligned store.
                unsafe { _mm256_storeu_pd(out.as_mut_ptr(), *dk) };
            }
            let Some(cells) = meet(plane, d[0], d[1], d[2]) else {
                return false;
            };
            c.i[start..start + LANES].copy_from_slice(&cells.i);
            c.j[start..start + LANES].copy_from_slice(&cells.j);
            for l in 0..LANES {
                c.keys[start + l] = texture::cell(fb.face.surface, (cells.i[l], cells.j[l])).2;
            }
            c.hit |= cells.hit << start;
        }
        true
    }

    /// `Renderer::supersample_on` of the pixel whose corners are `quad`: each chunk's
    /// blends, their cells, the grays summed in order; `None` when an index passes ±2³¹.
    #[target_feature(enable = "avx2")]
    fn supersample(
        c: &Corners,
        quad: &[usize; 4],
        plane: &Plane,
        surface: u32,
        weights: &[WeightLanes],
        grays: &mut Grays,
    ) -> Option<f64> {
        let comps: [[f64; 4]; 3] = std::array::from_fn(|slot| quad.map(|q| c.d[slot][q]));
        let (mut sum, mut count) = (0.0, 0);
        for chunk in weights {
            let w = chunk.w.map(|wm| load(&wm));
            let [dn, da, db] = comps.map(|ck| blend(&ck, &w));
            let cells = meet(plane, dn, da, db)?;
            for cell in (0..chunk.live).filter_map(|l| cells.get(l)) {
                sum += c.gray_of(quad, surface, cell, grays);
            }
            count += chunk.live;
        }
        Some(sum / count as f64)
    }
}
