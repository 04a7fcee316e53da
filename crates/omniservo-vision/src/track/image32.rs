use image::GrayImage;

/// A float grayscale image with bilinear sampling (pixel centres at integer coordinates).
#[derive(Debug, Clone, PartialEq)]
pub struct Image32 {
    pub width: usize,
    pub height: usize,
    pub data: Vec<f32>,
}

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

    /// Bilinear value at (x, y); the caller keeps (x, y) inside.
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

    /// Central-difference gradient at (x, y), bilinearly interpolated.
    pub fn gradient(&self, x: f64, y: f64) -> (f64, f64) {
        (
            0.5 * (self.sample(x + 1.0, y) - self.sample(x - 1.0, y)),
            0.5 * (self.sample(x, y + 1.0) - self.sample(x, y - 1.0)),
        )
    }

    /// Binomial blur (1 4 6 4 1)/16 in both directions, then every second pixel.
    pub fn half(&self) -> Self {
        let k = [1.0f32, 4.0, 6.0, 4.0, 1.0];
        let (w, h) = (self.width, self.height);
        let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
        let mut tmp = vec![0.0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                let s: f32 = (0..5)
                    .map(|i| k[i] * self.at(clamp(x as isize + i as isize - 2, w), y))
                    .sum();
                tmp[y * w + x] = s / 16.0;
            }
        }
        let (hw, hh) = (w.div_ceil(2), h.div_ceil(2));
        let mut out = vec![0.0f32; hw * hh];
        for y in 0..hh {
            for x in 0..hw {
                let s: f32 = (0..5)
                    .map(|i| k[i] * tmp[clamp(2 * y as isize + i as isize - 2, h) * w + 2 * x])
                    .sum();
                out[y * hw + x] = s / 16.0;
            }
        }
        Self {
            width: hw,
            height: hh,
            data: out,
        }
    }
}

impl Image32 {
    /// Central-difference gradient images (x, y), computed once per level.
    pub fn gradients(&self) -> (Image32, Image32) {
        let (w, h) = (self.width, self.height);
        let mut gx = vec![0.0f32; w * h];
        let mut gy = vec![0.0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                let (xl, xr) = (x.saturating_sub(1), (x + 1).min(w - 1));
                let (yu, yd) = (y.saturating_sub(1), (y + 1).min(h - 1));
                gx[y * w + x] = (self.at(xr, y) - self.at(xl, y)) / (xr - xl).max(1) as f32;
                gy[y * w + x] = (self.at(x, yd) - self.at(x, yu)) / (yd - yu).max(1) as f32;
            }
        }
        let img = |data| Image32 {
            width: w,
            height: h,
            data,
        };
        (img(gx), img(gy))
    }
}

/// One pyramid level: the image and its gradient images.
#[derive(Debug, Clone, PartialEq)]
pub struct Level {
    pub image: Image32,
    pub gx: Image32,
    pub gy: Image32,
}

/// Image pyramid: level 0 is the image, each next level half the size.
#[derive(Debug, Clone, PartialEq)]
pub struct Pyramid {
    pub levels: Vec<Level>,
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
        let levels = v
            .into_iter()
            .map(|image| {
                let (gx, gy) = image.gradients();
                Level { image, gx, gy }
            })
            .collect();
        Self { levels }
    }
}
