//! `omniservo report DIR`: one self-contained HTML file (inline SVG, inline style, no
//! scripts, nothing fetched) from a folder written by `simulate --out`.

use crate::summary::{RunSummary, Summary};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a report could not be made.
#[derive(Debug, Error)]
pub enum ReportError {
    #[error("cannot read '{path}': {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("'{path}' is not an omniservo summary: {reason}")]
    BadSummary { path: PathBuf, reason: String },
    #[error("cannot write '{path}': {reason}")]
    Write { path: PathBuf, reason: String },
}

/// Folder of figures inside an output folder.
pub const FIGURES: &str = "figures";

/// Reads `dir/summary.json` and `dir/figures/*.svg`, writes `dir/report.html`.
pub fn write_report(dir: &Path) -> Result<PathBuf, ReportError> {
    let summary_path = dir.join("summary.json");
    let text = std::fs::read_to_string(&summary_path).map_err(|e| ReportError::Read {
        path: summary_path.clone(),
        reason: e.to_string(),
    })?;
    let bad = |e: serde_json::Error| ReportError::BadSummary {
        path: summary_path.clone(),
        reason: e.to_string(),
    };
    let mut value: serde_json::Value = serde_json::from_str(&text).map_err(bad)?;
    // The camera read from a calibration file is written for the reader, never read back
    // (the file's name is): a configuration does not take it.
    if let Some(sim) = value
        .pointer_mut("/config/sim")
        .and_then(|s| s.as_object_mut())
    {
        sim.remove("calibrated");
    }
    let summary: Summary = serde_json::from_value(value).map_err(bad)?;
    let figures = read_figures(&dir.join(FIGURES))?;
    let html = render(&summary, &figures);
    let out = dir.join("report.html");
    std::fs::write(&out, html).map_err(|e| ReportError::Write {
        path: out.clone(),
        reason: e.to_string(),
    })?;
    Ok(out)
}

/// (stem, SVG text) of every figure, the shared ones first, then by run.
fn read_figures(dir: &Path) -> Result<Vec<(String, String)>, ReportError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut figs = Vec::new();
    for e in entries.flatten() {
        let path = e.path();
        if path.extension().is_some_and(|x| x == "svg") {
            let stem = path
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let svg = std::fs::read_to_string(&path).map_err(|e| ReportError::Read {
                path: path.clone(),
                reason: e.to_string(),
            })?;
            figs.push((stem, svg));
        }
    }
    figs.sort_by_key(|(stem, _)| order_key(stem));
    Ok(figs)
}

fn order_key(stem: &str) -> (usize, usize, String) {
    let shared = ["paths", "states", "outputs"];
    if let Some(i) = shared.iter().position(|s| *s == stem) {
        return (0, i, String::new());
    }
    let (kind, run) = stem.rsplit_once('_').unwrap_or((stem, "0"));
    (1, run.parse().unwrap_or(usize::MAX), kind.to_string())
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A figure inline: the SVG text without its XML prolog, captioned with the file it came
/// from (`folder` before its name, if any).
pub(crate) fn figure(h: &mut String, folder: &str, name: &str, svg: &str) {
    let body = svg.find("<svg").map_or(svg, |i| &svg[i..]);
    let name = esc(name);
    let _ = writeln!(
        h,
        "<figure id=\"{name}\">{body}<figcaption>{folder}{name}.svg (and .png)</figcaption></figure>"
    );
}

pub(crate) const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:2em auto;max-width:1100px;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\
th{background:#eee}td.l{text-align:left;white-space:nowrap}.failed{color:#b00}.reached{color:#070}\
figure{margin:2em 0}figure svg{max-width:100%;height:auto}pre{background:#f6f6f6;padding:1em;overflow:auto}";

/// The report page.
pub fn render(summary: &Summary, figures: &[(String, String)]) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>omniservo report</title><style>{STYLE}</style></head><body>\n\
         <h1>omniservo report</h1>\n<p>{} run(s). Final location of each run; where the run \
         is a cell of the paper's Table 1, the paper's value stands beside ours.</p>\n",
        summary.runs.len()
    );
    h.push_str(&table(&summary.runs));
    h.push_str("<h2>Figures</h2>\n");
    for (stem, svg) in figures {
        figure(&mut h, &format!("{FIGURES}/"), stem, svg);
    }
    let params = toml::to_string(&without_nulls(&summary.config)).unwrap_or_else(|e| e.to_string());
    let _ = write!(
        h,
        "<h2>Parameters</h2>\n<pre>{}</pre>\n</body></html>\n",
        esc(&params)
    );
    h
}

fn cm(x: f64) -> String {
    format!("{:.2}", x * 100.0)
}

fn table(runs: &[RunSummary]) -> String {
    let mut t = String::from(
        "<table><tr><th>start (m, m, °)</th><th>φ1</th><th>x (cm)</th><th>y (cm)</th><th>φ (°)</th>\
         <th>paper x (cm)</th><th>paper y (cm)</th><th>paper φ (°)</th><th>switch (s)</th>\
         <th>tracking MSE</th><th>outcome</th></tr>\n",
    );
    for r in runs {
        let (px, py, pphi) = r
            .paper_final
            .map_or(("–".into(), "–".into(), "–".into()), |p| {
                (cm(p.x), cm(p.y), format!("{:.2}", p.phi_deg))
            });
        let outcome = match &r.failure {
            Some(f) => format!("{} ({})", r.outcome, esc(f)),
            None => r.outcome.clone(),
        };
        let _ = writeln!(
            t,
            "<tr><td class=\"l\">({}, {}, {:.2})</td><td class=\"l\">{}</td><td>{}</td><td>{}</td>\
             <td>{:.2}</td><td>{px}</td><td>{py}</td><td>{pphi}</td><td>{}</td><td>{}</td>\
             <td class=\"l {}\">{outcome}</td></tr>",
            r.start.x,
            r.start.y,
            r.start.phi_deg,
            esc(&r.phi1),
            cm(r.final_pose.x),
            cm(r.final_pose.y),
            r.final_pose.phi_deg,
            r.switch_time_s.map_or("–".into(), |s| format!("{s:.2}")),
            r.tracking_mse.map_or("–".into(), |m| format!("{m:.1e}")),
            esc(&r.outcome),
        );
    }
    t.push_str("</table>\n");
    t
}

/// A JSON value as TOML can hold it: an absent value (`null`) is left out, as TOML has none.
fn without_nulls(v: &serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match v {
        Value::Object(map) => Value::Object(
            map.iter()
                .filter(|(_, x)| !x.is_null())
                .map(|(k, x)| (k.clone(), without_nulls(x)))
                .collect(),
        ),
        Value::Array(items) => Value::Array(items.iter().map(without_nulls).collect()),
        other => other.clone(),
    }
}
