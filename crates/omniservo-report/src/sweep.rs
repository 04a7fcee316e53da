//! Figures of a sweep: the basin map and the error distributions.

use crate::figure::{Figure, Glyph, Panel, Series, Style};
use omniservo::Pose2;

/// One sweep run as the figures need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    pub start: Pose2,
    pub position_error_m: f64,
    pub heading_error_deg: f64,
    pub reached: bool,
    pub floor_m: Option<f64>,
}

/// Colour classes of the basin map, with their legend names.
const CLASSES: [(&str, usize); 4] = [
    ("reached, < 1 cm", 2),
    ("reached, 1–5 cm", 5),
    ("failed, < 50 cm", 4),
    ("failed, ≥ 50 cm", 1),
];

fn class(p: &SweepPoint) -> usize {
    match (p.reached, p.position_error_m) {
        (true, e) if e < 0.01 => 0,
        (true, _) => 1,
        (false, e) if e < 0.5 => 2,
        _ => 3,
    }
}

/// Where a start's glyph is drawn: pushed 0.6 m along its heading, so that the headings tried
/// at one position fan out around it instead of piling up.
fn petal(q: &SweepPoint) -> (f64, f64) {
    let f = q.start.forward_axis();
    (q.start.x + 0.6 * f.x, q.start.y + 0.6 * f.y)
}

/// The basin map: every start drawn as an oriented robot, coloured by outcome and final error,
/// the target at the origin.
pub fn basin(points: &[SweepPoint]) -> Figure {
    let mut p = Panel {
        title: "Starts coloured by outcome and final position error".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        equal_aspect: true,
        ..Panel::default()
    };
    for (k, (name, color)) in CLASSES.iter().enumerate() {
        let members: Vec<(f64, f64)> = points.iter().filter(|q| class(q) == k).map(petal).collect();
        let n = members.len();
        p.series.push(Series {
            name: format!("{name} ({n})"),
            points: members,
            color: *color,
            style: Style::Markers,
        });
    }
    for q in points {
        let (x, y) = petal(q);
        p.glyphs.push(Glyph {
            x,
            y,
            phi: q.start.phi,
            label: String::new(),
            color: CLASSES[class(q)].1,
        });
    }
    p.glyphs.push(Glyph::target());
    Figure {
        name: "basin".into(),
        title: "Basin of the control law".into(),
        panels: vec![p],
        columns: 1,
        size: (1000, 1000),
    }
}

/// Empirical distribution: (value, fraction of runs ≤ value).
fn cdf(mut v: Vec<f64>) -> Vec<(f64, f64)> {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    v.iter()
        .enumerate()
        .map(|(i, x)| (*x, (i + 1) as f64 / n))
        .collect()
}

/// Cumulative distributions of the final position error (beside the accuracy floor, when
/// known) and of the final heading error. Errors are clipped at 1 m and 10° for legibility.
pub fn error_distribution(points: &[SweepPoint]) -> Figure {
    let pos: Vec<f64> = points
        .iter()
        .map(|p| (100.0 * p.position_error_m).min(100.0))
        .collect();
    let floor: Vec<f64> = points
        .iter()
        .filter_map(|p| p.floor_m)
        .map(|f| 100.0 * f)
        .collect();
    let head: Vec<f64> = points
        .iter()
        .map(|p| p.heading_error_deg.min(10.0))
        .collect();
    let mut a = Panel {
        title: "Final position error".into(),
        x_label: "error (cm, clipped at 100)".into(),
        y_label: "fraction of runs".into(),
        y_range: Some((0.0, 1.02)),
        ..Panel::default()
    };
    a.series.push(Series {
        name: "achieved".into(),
        points: cdf(pos),
        color: 0,
        style: Style::Line,
    });
    if !floor.is_empty() {
        let name = "accuracy floor (best fit to the target image)".into();
        a.series.push(Series {
            name,
            points: cdf(floor),
            color: 1,
            style: Style::Dashed,
        });
    }
    let mut b = Panel {
        title: "Final heading error".into(),
        x_label: "error (°, clipped at 10)".into(),
        y_label: "fraction of runs".into(),
        y_range: Some((0.0, 1.02)),
        ..Panel::default()
    };
    b.series.push(Series {
        name: "achieved".into(),
        points: cdf(head),
        color: 0,
        style: Style::Line,
    });
    Figure {
        name: "errors".into(),
        title: "Error distributions".into(),
        panels: vec![a, b],
        columns: 2,
        size: (1200, 550),
    }
}
