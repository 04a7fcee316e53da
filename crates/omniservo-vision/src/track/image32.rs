use image::GrayImage;

/// A float grayscale image with bilinear sampling (pixel centres at integer coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct Image32 {
    pub width: usize,
    pub height: usize,
    pub data: Vec<f32>,
}

/// The binomial kernel (1 4 6 4 1)/16 of the pyramid.
const KERNEL: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];

impl Image32 {
    #[inline(always)]
    pub fn from_gray(img: &GrayImage) -> Self {
        Self {
            width: img.width() as usize,
            height: img.height() as usize,
            data: img.as_raw().iter().map(|&v| f32::from(v)).collect(),
        }
    }

    fn at(&self, x: usize, y: usize) -> f32 {
        self.data[y * self.width + x]
    }

    /// Whether (x, y) can be sampled with a margin of `m` pixels.
    pub fn inside(&self, x: f64, y: f64, m: f64) -> bool {
        x >= m && y >= m && x <= (self.width - 1) as f64 - m && y <= (self.height - 1) as f64 - m
    }

    /// Bilinear value at (x, y); coordinates outside are clamped to the border.
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        let (x0, y0) = (x.floor().max(0.0), y.floor().max(0.0));
        let (ix, iy) = (
            (x0 as usize).min(self.width - 2),
            (y0 as usize).min(self.height - 2),
        );
        let (fx, fy) = (x - ix as f64, y - iy as f64);
        let a = f64::from(self.at(ix, iy));
        let b = f64::from(self.at(ix + 1, iy));
        let c = f64::from(self.at(ix, iy + 1));
        let d = f64::from(self.at(ix + 1, iy + 1));
        a * (1.0 - fx) * (1.0 - fy) + b * fx * (1.0 - fy) + c * (1.0 - fx) * fy + d * fx * fy
    }

    /// Samples the n × n grid (x + i, y + j) with one set of bilinear weights into `out`; the
    /// caller keeps the grid at least one pixel inside the border.
    #[inline(always)]
    pub(crate) fn window(&self, x: f64, y: f64, n: usize, out: &mut [f32]) {
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let (w00, w10, w01, w11) = (
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        );
        let (x0, y0, w) = (x0 as usize, y0 as usize, self.width);
        for (j, row) in out.chunks_exact_mut(n).take(n).enumerate() {
            let top = &self.data[(y0 + j) * w + x0..(y0 + j) * w + x0 + n + 1];
            let bottom = &self.data[(y0 + j + 1) * w + x0..(y0 + j + 1) * w + x0 + n + 1];
            for (i, o) in row.iter_mut().enumerate() {
                *o = w00 * top[i] + w10 * top[i + 1] + w01 * bottom[i] + w11 * bottom[i + 1];
            }
        }
    }

    /// Binomial blur in both directions, then every second pixel (the pyramid's next level),
    /// row by row: the vertical pass over whole rows at the even rows only, then the
    /// horizontal pass over that row's even and odd columns.
    #[inline(always)]
    pub fn half(&self) -> Self {
        let (w, h) = (self.width, self.height);
        let (hw, hh) = (w.div_ceil(2), h.div_ceil(2));
        let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
        let mut out = Self {
            width: hw,
            height: hh,
            data: vec![0.0f32; hw * hh],
        };
        // The vertically blurred row, split into its even and odd columns so that the
        // horizontal pass reads them contiguously: out[i] = k0 (e[i-1] + e[i+1]) +
        // k1 (o[i-1] + o[i]) + k2 e[i], with the border clamped.
        let (mut even, mut odd) = (vec![0.0f32; hw + 1], vec![0.0f32; hw + 1]);
        for (yo, line) in out.data.chunks_exact_mut(hw).enumerate() {
            let row = |i: usize| {
                let y = clamp(2 * yo as isize + i as isize - 2, h);
                &self.data[y * w..(y + 1) * w]
            };
            let blur = |a: f32, b: f32, c: f32, d: f32, e: f32| {
                KERNEL[0] * (a + e) + KERNEL[1] * (b + d) + KERNEL[2] * c
            };
            let (r0, r1, r2, r3, r4) = (row(0), row(1), row(2), row(3), row(4));
            let pairs = (r0.chunks_exact(2).zip(r1.chunks_exact(2))).zip(
                r2.chunks_exact(2)
                    .zip(r3.chunks_exact(2))
                    .zip(r4.chunks_exact(2)),
            );
            for ((((a, b), ((c, d), e)), ev), od) in pairs.zip(&mut even).zip(&mut odd) {
                *ev = blur(a[0], b[0], c[0], d[0], e[0]);
                *od = blur(a[1], b[1], c[1], d[1], e[1]);
            }
            if w % 2 == 1 {
                let x = w - 1;
                even[hw - 1] = blur(r0[x], r1[x], r2[x], r3[x], r4[x]);
            }
            // Clamped border: column −1 and −2 are column 0, column w and w + 1 are w − 1.
            let last = if w % 2 == 1 {
                even[hw - 1]
            } else {
                odd[hw - 1]
            };
            if w % 2 == 1 {
                (odd[hw - 1], even[hw]) = (last, last);
            } else {
                even[hw] = last;
            }
            let e0 = even[0];
            line[0] = blur(e0, e0, e0, odd[0], even[1]);
            let inner = (even.windows(3).zip(odd.windows(2))).zip(&mut line[1..]);
            for ((e, o), out) in inner {
                *out = blur(e[0], o[0], e[1], o[1], e[2]);
            }
        }
        out
    }
}

/// Image pyramid: level 0 is the image, each next level half the size.
#[derive(Debug, Clone, PartialEq)]
pub struct Pyramid {
    pub levels: Vec<Image32>,
}

impl Pyramid {
    pub fn new(img: &GrayImage, levels: usize) -> Pyramid {
        Pyramid {
            levels: build(img, levels),
        }
    }
}

/// The pyramid's levels, compiled for AVX2 too (the blur loops vectorize 8 wide).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
fn build(img: &GrayImage, levels: usize) -> Vec<Image32> {
    let mut v = vec![Image32::from_gray(img)];
    while v.len() < levels.max(1) {
        let last = &v[v.len() - 1];
        if last.width.div_ceil(2) < 16 || last.height.div_ceil(2) < 16 {
            break;
        }
        v.push(last.half());
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blur straight from its definition: 5 × 5 binomial weights, the border clamped.
    fn half_by_definition(img: &Image32) -> Vec<f32> {
        let (w, h) = (img.width as isize, img.height as isize);
        let mut out = Vec::new();
        for yo in 0..img.height.div_ceil(2) as isize {
            for xo in 0..img.width.div_ceil(2) as isize {
                let mut v = 0.0f64;
                for (j, kj) in KERNEL.iter().enumerate() {
                    for (i, ki) in KERNEL.iter().enumerate() {
                        let y = (2 * yo + j as isize - 2).clamp(0, h - 1);
                        let x = (2 * xo + i as isize - 2).clamp(0, w - 1);
                        v += f64::from(kj * ki) * f64::from(img.at(x as usize, y as usize));
                    }
                }
                out.push(v as f32);
            }
        }
        out
    }

    #[test]
    fn half_is_the_clamped_binomial_blur_at_even_pixels() {
        for (w, h) in [(37, 24), (36, 25), (1, 1), (2, 3), (64, 48)] {
            let data = (0..w * h).map(|k| ((k * 7919) % 251) as f32).collect();
            let img = Image32 {
                width: w,
                height: h,
                data,
            };
            let half = img.half();
            assert_eq!((half.width, half.height), (w.div_ceil(2), h.div_ceil(2)));
            for (a, b) in half.data.iter().zip(half_by_definition(&img)) {
                assert!((a - b).abs() < 1e-3, "{w}×{h}: {a} vs {b}");
            }
        }
    }
}
