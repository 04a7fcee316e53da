//! The figures and page of `omniservo compare`: every law's path from one start side by side,
//! the outcome against a scenario parameter (noise), and the tables as one HTML file.

use crate::figure::{Figure, Glyph, Panel, Series, Style};
use crate::html::{esc, figure, STYLE};
use omniservo::Pose2;
use std::fmt::Write as _;

/// One law's run from a scenario's first start: the true path on the plane.
#[derive(Debug, Clone, PartialEq)]
pub struct LawPath {
    pub law: String,
    pub start: Pose2,
    pub path: Vec<(f64, f64)>,
    /// Reached, or why not (a kind).
    pub outcome: String,
}

/// One law over the scenarios of a group: (x, fraction reached, median final error m of the
/// runs that reached; not finite where none did).
#[derive(Debug, Clone, PartialEq)]
pub struct LawCurve {
    pub law: String,
    pub points: Vec<(f64, f64, f64)>,
}

/// Each law's path in its own panel, on the same axes.
pub fn paths_side_by_side(name: &str, title: &str, runs: &[LawPath]) -> Figure {
    let (mut xs, mut ys) = (vec![0.0], vec![0.0]);
    for r in runs {
        xs.extend(r.path.iter().map(|p| p.0).chain([r.start.x]));
        ys.extend(r.path.iter().map(|p| p.1).chain([r.start.y]));
    }
    let range = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let pad = 0.08 * (hi - lo).max(1.0);
        (lo - pad, hi + pad)
    };
    let (x_range, y_range) = (range(&xs), range(&ys));
    let panels: Vec<Panel> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| Panel {
            title: format!("{} — {}", r.law, r.outcome),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            series: vec![Series {
                name: r.law.clone(),
                points: r.path.clone(),
                color: i,
                style: Style::Line,
            }],
            glyphs: vec![
                Glyph {
                    x: r.start.x,
                    y: r.start.y,
                    phi: r.start.phi,
                    label: String::new(),
                    color: i,
                },
                Glyph::target(),
            ],
            equal_aspect: true,
            x_range: Some(x_range),
            y_range: Some(y_range),
            ..Panel::default()
        })
        .collect();
    let columns = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(columns).max(1) as u32;
    Figure {
        name: name.into(),
        title: title.into(),
        panels,
        columns,
        size: (1200, 420 * rows),
    }
}

/// The fraction reached and the median final error against the group's parameter, a
/// series per law.
pub fn against(name: &str, title: &str, x_label: &str, curves: &[LawCurve]) -> Figure {
    let panel = |title: &str, y_label: &str, pick: fn(&(f64, f64, f64)) -> f64| Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series: curves
            .iter()
            .enumerate()
            .map(|(i, c)| Series {
                name: c.law.clone(),
                points: c
                    .points
                    .iter()
                    .map(|p| (p.0, pick(p)))
                    .filter(|q| q.0.is_finite() && q.1.is_finite())
                    .collect(),
                color: i,
                style: Style::Line,
            })
            .collect(),
        ..Panel::default()
    };
    let mut reached = panel("Reached", "fraction of runs", |p| p.1);
    reached.y_range = Some((0.0, 1.05));
    let error = panel(
        "Final position error, median of the runs reached",
        "cm",
        |p| 100.0 * p.2,
    );
    Figure {
        name: name.into(),
        title: title.into(),
        panels: vec![reached, error],
        columns: 2,
        size: (1200, 480),
    }
}

/// A table: its header and rows of cells (text, escaped when drawn).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// A section of the page: a heading, paragraphs, a table, figures (name, SVG text).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    pub heading: String,
    pub paragraphs: Vec<String>,
    pub table: Option<Table>,
    pub figures: Vec<(String, String)>,
}

/// The page: one self-contained HTML file (inline SVG and style, no scripts).
pub fn page(title: &str, sections: &[Section]) -> String {
    let mut h = String::new();
    let title = esc(title);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{title}</title><style>{STYLE}</style></head><body>\n<h1>{title}</h1>\n"
    );
    for s in sections {
        let _ = writeln!(h, "<h2>{}</h2>", esc(&s.heading));
        for p in &s.paragraphs {
            let _ = writeln!(h, "<p>{}</p>", esc(p));
        }
        if let Some(t) = &s.table {
            h.push_str("<table>\n<tr>");
            for c in &t.header {
                let _ = write!(h, "<th>{}</th>", esc(c));
            }
            h.push_str("</tr>\n");
            for row in &t.rows {
                h.push_str("<tr>");
                for c in row {
                    let _ = write!(h, "<td class=\"l\">{}</td>", esc(c));
                }
                h.push_str("</tr>\n");
            }
            h.push_str("</table>\n");
        }
        for (name, svg) in &s.figures {
            figure(&mut h, "", name, svg);
        }
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every law gets a panel on shared axes that hold every path and the target.
    #[test]
    fn the_paths_share_their_axes() {
        let runs: Vec<LawPath> = ["paper", "robust"]
            .iter()
            .enumerate()
            .map(|(i, law)| LawPath {
                law: law.to_string(),
                start: Pose2::new(i as f64 * 3.0, -8.0, 0.0),
                path: vec![(i as f64 * 3.0, -8.0), (0.0, 0.0)],
                outcome: "reached".into(),
            })
            .collect();
        let fig = paths_side_by_side("paths_grid", "grid", &runs);
        assert_eq!(fig.panels.len(), 2);
        let (x, y) = (
            fig.panels[0].x_range.unwrap(),
            fig.panels[0].y_range.unwrap(),
        );
        assert_eq!(fig.panels[1].x_range, Some(x));
        assert!(
            x.0 < 0.0 && x.1 > 3.0 && y.0 < -8.0 && y.1 > 0.0,
            "{x:?} {y:?}"
        );
    }

    /// A law that reached none of a scenario's runs has no error point there, and its
    /// fraction reached is drawn as it is.
    #[test]
    fn a_scenario_nothing_reached_has_no_error_point() {
        let curve = LawCurve {
            law: "paper".into(),
            points: vec![(0.0, 1.0, 0.003), (1.0, 0.0, f64::INFINITY)],
        };
        let fig = against("against_noise", "noise", "noise (px)", &[curve]);
        assert_eq!(fig.panels[0].series[0].points, [(0.0, 1.0), (1.0, 0.0)]);
        assert_eq!(fig.panels[1].series[0].points.len(), 1);
        assert!((fig.panels[1].series[0].points[0].1 - 0.3).abs() < 1e-12);
    }

    /// The page escapes what it is given and holds every table cell and figure.
    #[test]
    fn the_page_holds_its_sections_escaped() {
        let s = Section {
            heading: "a < b".into(),
            paragraphs: vec!["x & y".into()],
            table: Some(Table {
                header: vec!["law".into()],
                rows: vec![vec!["<paper>".into()]],
            }),
            figures: vec![("f".into(), "<?xml?><svg id=\"f\"></svg>".into())],
        };
        let html = page("compare", &[s]);
        assert!(html.contains("<h2>a &lt; b</h2>") && html.contains("<p>x &amp; y</p>"));
        assert!(html.contains("&lt;paper&gt;") && html.contains("<svg id=\"f\"></svg>"));
        assert!(!html.contains("<?xml"));
    }
}
