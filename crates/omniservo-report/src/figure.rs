/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Dashed,
    Markers,
    /// Hollow circles, drawn over markers they may coincide with.
    Rings,
}

/// A named sequence of (x, y) points in data units.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Index into the figure palette; series of one run share a colour.
    pub color: usize,
    pub style: Style,
}

/// A labelled vertical (x = at) or horizontal (y = at) rule across a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    pub at: f64,
    pub label: String,
}

/// A robot drawn as an oriented triangle at a pose (heading φ, counter-clockwise).
#[derive(Debug, Clone, PartialEq)]
pub struct Glyph {
    pub x: f64,
    pub y: f64,
    pub phi: f64,
    pub label: String,
    pub color: usize,
}

impl Glyph {
    /// The target pose C3, drawn at the origin.
    pub fn target() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            phi: 0.0,
            label: "target".into(),
            color: 6,
        }
    }
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub vertical: Vec<Rule>,
    pub horizontal: Vec<Rule>,
    pub glyphs: Vec<Glyph>,
    /// Same scale on both axes (paths on the plane).
    pub equal_aspect: bool,
    /// Fixed ranges; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// y grows downward (image rows).
    pub y_down: bool,
}

/// Panels on a grid under one title; `name` is the file stem.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub name: String,
    pub title: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
    /// Pixel size of the whole figure.
    pub size: (u32, u32),
}

impl Panel {
    /// The data ranges the panel shows: fixed ones, else the data (series, rules, glyphs)
    /// with a 5 % margin; equal-aspect panels are widened to the panel's pixel aspect.
    pub fn ranges(&self, pixel_aspect: f64) -> ((f64, f64), (f64, f64)) {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for s in &self.series {
            for &(x, y) in &s.points {
                if x.is_finite() && y.is_finite() {
                    xs.push(x);
                    ys.push(y);
                }
            }
        }
        for g in &self.glyphs {
            xs.push(g.x);
            ys.push(g.y);
        }
        xs.extend(self.vertical.iter().map(|r| r.at));
        ys.extend(self.horizontal.iter().map(|r| r.at));
        let mut x = self.x_range.unwrap_or_else(|| padded(&xs));
        let mut y = self.y_range.unwrap_or_else(|| padded(&ys));
        if self.equal_aspect {
            let (w, h) = (x.1 - x.0, y.1 - y.0);
            if w / h < pixel_aspect {
                let grow = (h * pixel_aspect - w) / 2.0;
                x = (x.0 - grow, x.1 + grow);
            } else {
                let grow = (w / pixel_aspect - h) / 2.0;
                y = (y.0 - grow, y.1 + grow);
            }
        }
        (x, y)
    }
}

fn padded(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 * (1.0 + hi.abs()));
    let pad = 0.05 * span;
    if hi - lo < 1e-12 {
        (lo - 1.0, hi + 1.0)
    } else {
        (lo - pad, hi + pad)
    }
}
