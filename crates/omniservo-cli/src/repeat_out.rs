//! What `omniservo repeat --out DIR` writes: `repeat.csv` (the true pose every period),
//! `result.json`, the figures (plan, cross-track error, matched features; PNG and SVG) and
//! `report.html`, the page a person looks at.

use crate::error::CliError;
use omniservo_report::route::{cross_track, matched_features, plan, Footprint};
use omniservo_report::Figure;
use omniservo_route::Route;
use omniservo_sim::repeat::{RepeatResult, RepeatRow};
use omniservo_sim::World;
use std::path::Path;

pub(crate) fn footprints(world: &World) -> Vec<Footprint> {
    let r = &world.room;
    let mut v: Vec<Footprint> = vec![(r.x, r.y)];
    v.extend(
        r.boxes
            .iter()
            .map(|b| ((b.min.x, b.max.x), (b.min.y, b.max.y))),
    );
    v
}

pub(crate) fn key_glyphs(route: &Route) -> Vec<(f64, f64, f64)> {
    (route.file.key_images.iter())
        .map(|k| (k.pose.x, k.pose.y, k.pose.phi))
        .collect()
}

pub(crate) fn taught_xy(route: &Route) -> Vec<(f64, f64)> {
    let poses = route.taught.as_ref().unwrap_or(&route.odometry);
    poses.iter().map(|(_, p)| (p.x, p.y)).collect()
}

pub(crate) fn png(fig: &Figure, path: &Path) -> Result<(), CliError> {
    omniservo_report::render_png(fig, path)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}

/// Everything `--out` holds; see the module documentation.
pub(crate) fn write_out(
    dir: &Path,
    route: &Route,
    world: &World,
    r: &RepeatResult,
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", dir.display()), e))?;
    write(&dir.join("repeat.csv"), &rows_csv(&r.rows))?;
    let json = serde_json::to_value(r).map_err(|e| CliError::Failed(e.to_string()))?;
    let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::Failed(e.to_string()))?;
    write(&dir.join("result.json"), &format!("{text}\n"))?;
    let title = format!("{} — {:?}", world.spec.name, r.direction);
    let repeated: Vec<(f64, f64)> = r.rows.iter().map(|row| (row.x, row.y)).collect();
    let along = Along::of(&r.rows);
    let figures = [
        plan(
            &title,
            &footprints(world),
            &taught_xy(route),
            Some(&repeated),
            &key_glyphs(route),
        ),
        cross_track(
            &along.series(&r.rows, |row| 100.0 * row.cross_track_m),
            &along.switches,
        ),
        matched_features(
            &along.series(&r.rows, |row| row.tracked as f64),
            &along.used(&r.rows),
            &along.switches,
        ),
    ];
    let mut svgs = Vec::new();
    for fig in &figures {
        png(fig, &dir.join(format!("{}.png", fig.name)))?;
        let svg = omniservo_report::render_svg(fig).map_err(|e| CliError::Failed(e.to_string()))?;
        write(&dir.join(format!("{}.svg", fig.name)), &svg)?;
        svgs.push((fig.name.clone(), svg));
    }
    let page = omniservo_report::route_html::render(
        &format!("omniservo repeat — {title}"),
        &fields(&json),
        &svgs,
    );
    write(&dir.join("report.html"), &page)
}

fn rows_csv(rows: &[RepeatRow]) -> String {
    let mut out = String::from(
        "t,x,y,phi,v,omega,key_image,phase,cross_track_m,believed_cross_track_m,tracked,resected\n",
    );
    for row in rows {
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            row.t,
            row.x,
            row.y,
            row.phi,
            row.v,
            row.omega,
            row.key_image,
            row.phase,
            row.cross_track_m,
            row.believed_cross_track_m,
            row.tracked,
            row.resected.map_or(String::new(), |n| n.to_string())
        );
    }
    out
}

/// The result's fields as the report's table: each JSON field by name, absent ones as –.
fn fields(json: &serde_json::Value) -> Vec<(String, String)> {
    let Some(map) = json.as_object() else {
        return Vec::new();
    };
    map.iter()
        .map(|(k, v)| {
            let value = match v {
                serde_json::Value::Null => "–".to_string(),
                serde_json::Value::String(s) => s.clone(),
                serde_json::Value::Number(n) => match n.as_f64() {
                    Some(x) if n.is_f64() => format!("{x:.6}"),
                    _ => n.to_string(),
                },
                other => other.to_string(),
            };
            (k.clone(), value)
        })
        .collect()
}

/// Distance driven at every period, and where the tracked key image changed.
struct Along {
    distance: Vec<f64>,
    switches: Vec<f64>,
}

impl Along {
    fn of(rows: &[RepeatRow]) -> Self {
        let (mut d, mut distance, mut switches) = (0.0, Vec::new(), Vec::new());
        for (k, row) in rows.iter().enumerate() {
            if let Some(prev) = k.checked_sub(1).map(|j| &rows[j]) {
                d += (row.x - prev.x).hypot(row.y - prev.y);
                if prev.key_image != row.key_image {
                    switches.push(d);
                }
            }
            distance.push(d);
        }
        Self { distance, switches }
    }

    fn series(&self, rows: &[RepeatRow], f: impl Fn(&RepeatRow) -> f64) -> Vec<(f64, f64)> {
        self.distance
            .iter()
            .zip(rows)
            .map(|(d, r)| (*d, f(r)))
            .collect()
    }

    /// Features the resection used, where it gave a pose.
    fn used(&self, rows: &[RepeatRow]) -> Vec<(f64, f64)> {
        (self.distance.iter().zip(rows))
            .filter_map(|(d, r)| r.resected.map(|n| (*d, n as f64)))
            .collect()
    }
}
