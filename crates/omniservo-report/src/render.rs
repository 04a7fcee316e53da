use crate::figure::{Figure, Glyph, Panel, Series, Style};
use crate::font::{ensure_registered, FAMILY};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use thiserror::Error;

/// A figure that could not be drawn or written.
#[derive(Debug, Error)]
#[error("cannot draw figure '{figure}': {reason}")]
pub struct RenderError {
    pub figure: String,
    pub reason: String,
}

/// Colour-blind-safe palette (Okabe–Ito), cycled by series colour index.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(240, 228, 66),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure) -> Result<String, RenderError> {
    ensure_registered();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size).into_drawing_area();
        draw(fig, &root)?;
        root.present().map_err(|e| fail(fig, e))?;
    }
    Ok(out)
}

/// The figure as a PNG file.
pub fn render_png(fig: &Figure, path: &Path) -> Result<(), RenderError> {
    ensure_registered();
    let root = BitMapBackend::new(path, fig.size).into_drawing_area();
    draw(fig, &root)?;
    root.present().map_err(|e| fail(fig, e))
}

fn fail(fig: &Figure, e: impl std::fmt::Display) -> RenderError {
    RenderError {
        figure: fig.name.clone(),
        reason: e.to_string(),
    }
}

fn draw<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), RenderError> {
    root.fill(&WHITE).map_err(|e| fail(fig, e))?;
    let body = root
        .titled(&fig.title, (FAMILY, 22))
        .map_err(|e| fail(fig, e))?;
    let columns = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(columns).max(1);
    for (panel, area) in fig.panels.iter().zip(body.split_evenly((rows, columns))) {
        draw_panel(panel, &area).map_err(|e| fail(fig, e))?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_panel<DB: DrawingBackend>(
    p: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let aspect = (f64::from(w) - 80.0).max(1.0) / (f64::from(h) - 90.0).max(1.0);
    let ((x0, x1), (y0, y1)) = p.ranges(aspect);
    // Image rows grow downward: plot −y and label ticks with +y.
    let flip = if p.y_down { -1.0 } else { 1.0 };
    let (ya, yb) = if p.y_down { (-y1, -y0) } else { (y0, y1) };
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, 16))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, ya..yb)?;
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 14))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(flip * *v))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for s in &p.series {
        draw_series(&mut chart, s, flip)?;
    }
    draw_rules(&mut chart, p, (x0, x1), (ya, yb), flip)?;
    for g in &p.glyphs {
        draw_glyph(&mut chart, g, (x1 - x0).abs(), flip)?;
    }
    if p.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

fn tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        return "0".into();
    }
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    s: &Series,
    flip: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let c = color(s.color);
    let pts: Vec<(f64, f64)> = s
        .points
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|&(x, y)| (x, flip * y))
        .collect();
    let legend =
        move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2));
    let anno = match s.style {
        // Width 1: plotters' bitmap joins of thicker polylines spike on chattering signals.
        Style::Line => chart.draw_series(LineSeries::new(pts, c.stroke_width(1)))?,
        Style::Dashed => chart.draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(1)))?,
        Style::Markers => {
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))?
        }
        Style::Rings => chart.draw_series(
            pts.into_iter()
                .map(|p| Circle::new(p, 6, c.stroke_width(2))),
        )?,
    };
    if !s.name.is_empty() {
        anno.label(s.name.as_str()).legend(legend);
    }
    Ok(())
}

fn draw_rules<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    p: &Panel,
    (x0, x1): (f64, f64),
    (ya, yb): (f64, f64),
    flip: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = BLACK.mix(0.55).stroke_width(1);
    for (k, r) in p.vertical.iter().enumerate() {
        chart.draw_series(DashedLineSeries::new(
            vec![(r.at, ya), (r.at, yb)],
            4,
            4,
            style,
        ))?;
        // Stagger labels so that neighbouring rules stay readable.
        let y = ya + (0.95 - 0.07 * k as f64) * (yb - ya);
        chart.draw_series(std::iter::once(Text::new(
            r.label.clone(),
            (r.at, y),
            (FAMILY, 12),
        )))?;
    }
    for r in &p.horizontal {
        let y = flip * r.at;
        chart.draw_series(DashedLineSeries::new(vec![(x0, y), (x1, y)], 4, 4, style))?;
        let x = x0 + 0.02 * (x1 - x0);
        chart.draw_series(std::iter::once(Text::new(
            r.label.clone(),
            (x, y),
            (FAMILY, 12),
        )))?;
    }
    Ok(())
}

/// An oriented triangle: the tip points along the forward axis (−sin φ, cos φ).
fn draw_glyph<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    g: &Glyph,
    span: f64,
    flip: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let s = 0.025 * span;
    let (f, r) = ((-g.phi.sin(), g.phi.cos()), (g.phi.cos(), g.phi.sin()));
    let at = |a: f64, b: f64| (g.x + a * f.0 + b * r.0, flip * (g.y + a * f.1 + b * r.1));
    let tri = vec![
        at(1.4 * s, 0.0),
        at(-0.6 * s, -0.7 * s),
        at(-0.6 * s, 0.7 * s),
    ];
    let c = color(g.color);
    chart.draw_series(std::iter::once(Polygon::new(
        tri.clone(),
        c.mix(0.5).filled(),
    )))?;
    let mut outline = tri.clone();
    outline.push(tri[0]);
    chart.draw_series(std::iter::once(PathElement::new(
        outline,
        c.stroke_width(2),
    )))?;
    if !g.label.is_empty() {
        let (lx, ly) = at(0.0, 1.2 * s);
        chart.draw_series(std::iter::once(Text::new(
            g.label.clone(),
            (lx, ly),
            (FAMILY, 12),
        )))?;
    }
    Ok(())
}
