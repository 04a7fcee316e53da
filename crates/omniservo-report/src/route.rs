//! The figures of a route and its repeat: the plan (the world's walls and boxes, the taught
//! path, the repeated one, the key images) and the cross-track error along the way.

use crate::{Figure, Glyph, Panel, Series, Style};

/// A wall piece or box seen from above: x and y ranges, metres.
pub type Footprint = ((f64, f64), (f64, f64));

fn outline(((x0, x1), (y0, y1)): Footprint) -> Vec<(f64, f64)> {
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

/// The plan: footprints in grey, the taught path, the repeated path (dashed) when given,
/// a marker per key image (pose x, y, φ), the first and last drawn as robots.
pub fn plan(
    title: &str,
    footprints: &[Footprint],
    taught: &[(f64, f64)],
    repeated: Option<&[(f64, f64)]>,
    keys: &[(f64, f64, f64)],
) -> Figure {
    let mut series: Vec<Series> = footprints
        .iter()
        .map(|f| Series {
            name: String::new(),
            points: outline(*f),
            color: 6,
            style: Style::Line,
        })
        .collect();
    series.push(Series {
        name: "taught".into(),
        points: taught.to_vec(),
        color: 0,
        style: Style::Line,
    });
    if let Some(r) = repeated {
        series.push(Series {
            name: "repeated".into(),
            points: r.to_vec(),
            color: 5,
            style: Style::Dashed,
        });
    }
    series.push(Series {
        name: "key images".into(),
        points: keys.iter().map(|&(x, y, _)| (x, y)).collect(),
        color: 1,
        style: Style::Markers,
    });
    // The start and the end as robots, the only glyphs: at a route's scale a glyph per key
    // image would hide the paths.
    let glyphs = [keys.first(), keys.last()]
        .into_iter()
        .flatten()
        .zip(["start", "end"])
        .map(|(&(x, y, phi), label)| Glyph {
            x,
            y,
            phi,
            label: label.into(),
            color: 2,
        })
        .collect();
    Figure {
        name: "plan".into(),
        title: title.into(),
        panels: vec![Panel {
            title: format!("{} key images", keys.len()),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            series,
            glyphs,
            equal_aspect: true,
            ..Panel::default()
        }],
        columns: 1,
        size: (1200, 900),
    }
}

/// A study's starts over the plan (`omniservo sweep repeat --starts N`): the footprints,
/// the taught path, and each start a marker, green where the repeat joined and finished,
/// vermilion where it failed.
pub fn starts(
    title: &str,
    footprints: &[Footprint],
    taught: &[(f64, f64)],
    reached: &[(f64, f64)],
    failed: &[(f64, f64)],
) -> Figure {
    let mut fig = plan(title, footprints, taught, None, &[]);
    fig.name = "starts".into();
    let panel = &mut fig.panels[0];
    panel.title = format!(
        "{} starts: {} finished",
        reached.len() + failed.len(),
        reached.len()
    );
    panel.series.retain(|s| s.name != "key images");
    panel
        .series
        .push(line("joined and finished", reached, 2, Style::Markers));
    panel.series.push(line("failed", failed, 1, Style::Markers));
    fig
}

/// The key-image switches as markers on `series` (each at the nearest point's value).
fn switch_marks(series: &[(f64, f64)], switches: &[f64]) -> Series {
    let points = switches
        .iter()
        .map(|&d| {
            let near = series
                .iter()
                .min_by(|a, b| (a.0 - d).abs().total_cmp(&(b.0 - d).abs()));
            (d, near.map_or(0.0, |p| p.1))
        })
        .collect();
    Series {
        name: "key image".into(),
        points,
        color: 1,
        style: Style::Markers,
    }
}

/// A figure of one panel against distance driven, the key-image switches marked.
fn along(name: &str, title: &str, y_label: &str, mut series: Vec<Series>, marks: Series) -> Figure {
    series.push(marks);
    Figure {
        name: name.into(),
        title: title.into(),
        panels: vec![Panel {
            title: "markers: key images passed".into(),
            x_label: "distance driven (m)".into(),
            y_label: y_label.into(),
            series,
            ..Panel::default()
        }],
        columns: 1,
        size: (1200, 500),
    }
}

fn line(name: &str, points: &[(f64, f64)], color: usize, style: Style) -> Series {
    Series {
        name: name.into(),
        points: points.to_vec(),
        color,
        style,
    }
}

/// Cross-track error (cm) against distance driven (m), with the key-image switches marked.
pub fn cross_track(distance_error: &[(f64, f64)], switches: &[f64]) -> Figure {
    along(
        "cross_track",
        "Distance from the taught path",
        "cross-track error (cm)",
        vec![line("cross-track", distance_error, 0, Style::Line)],
        switch_marks(distance_error, switches),
    )
}

/// Features against distance driven (m): tracked from the leg's key image into each frame,
/// and used by the frame's resection (none when it gave no pose), key-image switches marked.
pub fn matched_features(tracked: &[(f64, f64)], used: &[(f64, f64)], switches: &[f64]) -> Figure {
    along(
        "features",
        "Matched features",
        "features",
        vec![
            line("tracked from the key image", tracked, 0, Style::Line),
            line("used by the resection", used, 3, Style::Dashed),
        ],
        switch_marks(tracked, switches),
    )
}
