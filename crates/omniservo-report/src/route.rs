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

/// Cross-track error (cm) against distance driven (m), with the key-image switches marked.
pub fn cross_track(distance_error: &[(f64, f64)], switches: &[f64]) -> Figure {
    let marks = switches
        .iter()
        .map(|&d| {
            let near = distance_error
                .iter()
                .min_by(|a, b| (a.0 - d).abs().total_cmp(&(b.0 - d).abs()));
            (d, near.map_or(0.0, |p| p.1))
        })
        .collect();
    Figure {
        name: "cross_track".into(),
        title: "Distance from the taught path".into(),
        panels: vec![Panel {
            title: "markers: key images passed".into(),
            x_label: "distance driven (m)".into(),
            y_label: "cross-track error (cm)".into(),
            series: vec![
                Series {
                    name: "cross-track".into(),
                    points: distance_error.to_vec(),
                    color: 0,
                    style: Style::Line,
                },
                Series {
                    name: "key image".into(),
                    points: marks,
                    color: 1,
                    style: Style::Markers,
                },
            ],
            ..Panel::default()
        }],
        columns: 1,
        size: (1200, 500),
    }
}

/// Features against distance driven (m): tracked from the leg's key image into each frame,
/// and used by the frame's resection (none when it gave no pose), key-image switches marked.
pub fn matched_features(tracked: &[(f64, f64)], used: &[(f64, f64)], switches: &[f64]) -> Figure {
    let marks = switches
        .iter()
        .map(|&d| {
            let near = tracked
                .iter()
                .min_by(|a, b| (a.0 - d).abs().total_cmp(&(b.0 - d).abs()));
            (d, near.map_or(0.0, |p| p.1))
        })
        .collect();
    let series = |name: &str, points: &[(f64, f64)], color, style| Series {
        name: name.into(),
        points: points.to_vec(),
        color,
        style,
    };
    Figure {
        name: "features".into(),
        title: "Matched features".into(),
        panels: vec![Panel {
            title: "markers: key images passed".into(),
            x_label: "distance driven (m)".into(),
            y_label: "features".into(),
            series: vec![
                series("tracked from the key image", tracked, 0, Style::Line),
                series("used by the resection", used, 3, Style::Dashed),
                Series {
                    name: "key image".into(),
                    points: marks,
                    color: 1,
                    style: Style::Markers,
                },
            ],
            ..Panel::default()
        }],
        columns: 1,
        size: (1200, 500),
    }
}
