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

    /// Binomial blur in both directions, then every second pixel (the pyramid's next level).
    /// The vertical pass comes first, on whole rows (vectorized) and only at the even rows
    /// kept, so the strided horizontal pass sees half the image.
    pub fn half(&self) -> Self {
        let (w, h) = (self.width, self.height);
        let (hw, hh) = (w.div_ceil(2), h.div_ceil(2));
        let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
        let mut tmp = vec![0.0f32; w * hh];
        for (yo, line) in tmp.chunks_exact_mut(w).enumerate() {
            let row = |i: usize| {
                let y = clamp(2 * yo as isize + i as isize - 2, h);
                &self.data[y * w..(y + 1) * w]
            };
            let (r0, r1, r2, r3, r4) = (row(0), row(1), row(2), row(3), row(4));
            for (x, o) in line.iter_mut().enumerate() {
                *o = KERNEL[0] * (r0[x] + r4[x]) + KERNEL[1] * (r1[x] + r3[x]) + KERNEL[2] * r2[x];
            }
        }
        let mut out = vec![0.0f32; hw * hh];
        for (row, line) in tmp.chunks_exact(w).zip(out.chunks_exact_mut(hw)) {
            let at = |x: usize| {
                (0..5)
                    .map(|i| KERNEL[i] * row[clamp(x as isize + i as isize - 2, w)])
                    .sum()
            };
            let inner = (w.saturating_sub(3) / 2).max(1);
            line[0] = at(0);
            for (xo, o) in line.iter_mut().enumerate().take(inner).skip(1) {
                let r = &row[2 * xo - 2..2 * xo + 3];
                *o = KERNEL[0] * (r[0] + r[4]) + KERNEL[1] * (r[1] + r[3]) + KERNEL[2] * r[2];
            }
            for (xo, o) in line.iter_mut().enumerate().skip(inner) {
                *o = at(2 * xo);
            }
        }
        Self {
            width: hw,
            height: hh,
            data: out,
        }
    }
}

/// Image pyramid: level 0 is the image, each next level half the size.
#[derive(Debug, Clone, PartialEq)]
pub struct Pyramid {
    pub levels: Vec<Image32>,
}

impl Pyramid {
    pub fn new(img: &GrayImage, levels: usize) -> Self {
        let mut v = vec![Image32::from_gray(img)];
        while v.len() < levels.max(1) {
            let next = v[v.len() - 1].half();
            if next.width < 16 || next.height < 16 {
                break;
            }
            v.push(next);
        }
        Self { levels: v }
    }
}
