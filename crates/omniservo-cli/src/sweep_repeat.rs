//! `omniservo sweep repeat ROUTE`: repeats of one route over starts, directions, speeds,
//! image noise and light, in parallel, each finished repeat streamed to `sweep.csv`, then the
//! homing sweep's figures per condition with the cross-track error beside them.

use crate::args::{DirectionArg, SweepRepeatArgs};
use crate::error::CliError;
use crate::repeat_out::{footprints, png, taught_xy};
use crate::route::{image_noise, load_route, positive, route_world, samples};
use crate::sweep::{open_csv, percentile};
use indicatif::{ProgressBar, ProgressStyle};
use omniservo::geometry::wrap_angle;
use omniservo::route::{Direction, TaughtPath};
use omniservo::Pose2;
use omniservo_route::{Route, RouteRun};
use omniservo_sim::repeat::{repeat, RepeatSetup};
use omniservo_sim::repeat_starts::{near_starts, NearStarts};
use omniservo_sim::World;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;

/// Starts per direction at most: a study, not a denial of service.
const MAX_STARTS: usize = 10_000;

/// One repeat's conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
struct Condition {
    direction: Direction,
    speed: f64,
    image_noise: f64,
    illumination: f64,
}

impl Condition {
    fn name(&self) -> String {
        format!(
            "{:?} {} m/s noise {} light {}",
            self.direction, self.speed, self.image_noise, self.illumination
        )
        .to_lowercase()
    }
}

/// One job: a condition and a start (`None`: the route's own start).
#[derive(Debug, Clone, Copy)]
struct Job {
    condition: Condition,
    start: Option<(Pose2, f64)>,
}

/// One finished repeat, as streamed to `sweep.csv`.
#[derive(Debug, Clone, Serialize)]
struct Row {
    direction: String,
    speed: f64,
    image_noise: f64,
    illumination: f64,
    seed: u64,
    /// Whether the start was drawn off the route (it had to join) or is the route's own.
    joined: bool,
    start_x: f64,
    start_y: f64,
    start_phi_deg: f64,
    /// Arc length of the taught point the start was drawn about, m.
    start_along_m: f64,
    outcome: String,
    failure_kind: String,
    failure: String,
    cross_track_rmse_m: f64,
    cross_track_max_m: f64,
    final_position_error_m: f64,
    final_heading_error_deg: f64,
    key_images_passed: usize,
    joined_key: Option<usize>,
    join_error_m: Option<f64>,
    distance_m: f64,
    duration_s: f64,
}

/// The figures of one condition (or of all): the homing sweep's, and the cross-track error.
#[derive(Debug, Clone, Serialize)]
struct Summary {
    runs: usize,
    reached: usize,
    success_rate: f64,
    cross_track_rmse_median_m: f64,
    cross_track_rmse_p90_m: f64,
    cross_track_rmse_max_m: f64,
    cross_track_max_max_m: f64,
    position_error_median_m: f64,
    position_error_p90_m: f64,
    heading_error_median_deg: f64,
    heading_error_p90_deg: f64,
    join_error_max_m: Option<f64>,
    failure_kinds: BTreeMap<String, usize>,
}

#[derive(Serialize)]
struct Table<'a> {
    condition: Condition,
    #[serde(flatten)]
    summary: Summary,
    #[serde(skip)]
    name: &'a str,
}

#[derive(Serialize)]
struct Document<'a> {
    route: String,
    world: &'a str,
    seed: u64,
    summary: Summary,
    conditions: Vec<Table<'a>>,
    runs: &'a [Row],
}

/// `omniservo sweep repeat`.
pub fn run(a: &SweepRepeatArgs) -> Result<(), CliError> {
    let samples = samples(a.samples)?;
    if a.starts > MAX_STARTS {
        return Err(CliError::bad(format!(
            "--starts {}: must be at most {MAX_STARTS}",
            a.starts
        )));
    }
    for &s in &a.speeds {
        positive("--speeds", s, 2.0)?;
    }
    for &s in &a.illumination {
        positive("--illumination", s, 4.0)?;
    }
    for &s in &a.image_noise {
        image_noise(s)?;
    }
    let route = load_route(&a.route)?;
    let world = route_world(&route, a.world.as_deref())?;
    let jobs = jobs(a, &route, &world)?;
    let writer = match &a.out {
        Some(dir) => Some(Mutex::new(open_csv(dir)?)),
        None => None,
    };
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} repeats, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let rows: Vec<Row> = jobs
        .par_iter()
        .map(|job| {
            let r = repeat_row(&route, &world, job, a.seed, samples);
            if let (Ok(r), Some(w)) = (&r, &writer) {
                if let Ok(mut w) = w.lock() {
                    // Streamed and flushed per repeat: an interrupted study keeps what finished.
                    let _ = w.serialize(r).and_then(|_| w.flush().map_err(Into::into));
                }
            }
            bar.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    finish(a, &route, &world, &jobs, &rows)
}

/// Every condition times every start, the conditions in the order given.
fn jobs(a: &SweepRepeatArgs, route: &Route, world: &World) -> Result<Vec<Job>, CliError> {
    let mut out = Vec::new();
    for &d in &a.directions {
        let direction = match d {
            DirectionArg::Forward => Direction::Forward,
            DirectionArg::Reverse => Direction::Reverse,
        };
        let starts: Vec<Option<(Pose2, f64)>> = if a.starts == 0 {
            vec![None]
        } else {
            let path = taught_path(route, direction)?;
            // Not within 5 m of the end (a quarter of a shorter route): a start there has
            // little left to repeat.
            let how = NearStarts {
                end_margin_m: (path.length() / 4.0).min(5.0),
                ..NearStarts::default()
            };
            near_starts(&path, world, a.starts, how, a.seed)
                .map_err(|e| CliError::bad(format!("--starts {}: {e}", a.starts)))?
                .into_iter()
                .map(|s| Some((s.pose, s.along_m)))
                .collect()
        };
        for &speed in &a.speeds {
            for &image_noise in &a.image_noise {
                for &illumination in &a.illumination {
                    let condition = Condition {
                        direction,
                        speed,
                        image_noise,
                        illumination,
                    };
                    out.extend(starts.iter().map(|&start| Job { condition, start }));
                }
            }
        }
    }
    Ok(out)
}

/// The true taught path in the direction of travel (the odometry for a robot's route).
fn taught_path(route: &Route, direction: Direction) -> Result<TaughtPath, CliError> {
    let poses: Vec<Pose2> = (route.taught.as_ref().unwrap_or(&route.odometry).iter())
        .map(|(_, p)| *p)
        .collect();
    let path = TaughtPath::new(&poses).map_err(|e| CliError::bad(e.to_string()))?;
    Ok(match direction {
        Direction::Forward => path,
        Direction::Reverse => path.reversed(),
    })
}

fn repeat_row(
    route: &Route,
    world: &World,
    job: &Job,
    seed: u64,
    samples: u32,
) -> Result<Row, CliError> {
    let c = job.condition;
    let mut setup = RepeatSetup {
        direction: c.direction,
        start: job.start.map(|s| s.0),
        image_noise: c.image_noise,
        illumination: c.illumination,
        seed,
        samples,
        ..RepeatSetup::default()
    };
    setup.params.follower.speed = c.speed;
    let r = repeat(route, world, &setup).map_err(|e| CliError::bad(e.to_string()))?;
    let (start, along) = job.start.unwrap_or_else(|| {
        let s = RouteRun::start_of(route, c.direction);
        let along = match c.direction {
            Direction::Forward => 0.0,
            Direction::Reverse => route.file.length_m,
        };
        (s, along)
    });
    Ok(Row {
        direction: format!("{:?}", c.direction).to_lowercase(),
        speed: c.speed,
        image_noise: c.image_noise,
        illumination: c.illumination,
        seed,
        joined: job.start.is_some(),
        start_x: start.x,
        start_y: start.y,
        start_phi_deg: wrap_angle(start.phi).to_degrees(),
        start_along_m: along,
        outcome: r.outcome.into(),
        failure_kind: r.failure_kind.unwrap_or("").into(),
        failure: r.reason.unwrap_or_default(),
        cross_track_rmse_m: r.cross_track_rmse_m,
        cross_track_max_m: r.cross_track_max_m,
        final_position_error_m: r.final_position_error_m,
        final_heading_error_deg: r.final_heading_error_deg,
        key_images_passed: r.key_images_passed,
        joined_key: r.joined_key,
        join_error_m: r.join_error_m,
        distance_m: r.distance_m,
        duration_s: r.duration_s,
    })
}

/// Percentiles over the repeats that reached the end (a failed repeat's errors mean
/// nothing); the failures by kind beside them.
fn summarize<'a>(rows: impl Iterator<Item = &'a Row>) -> Summary {
    let rows: Vec<&Row> = rows.collect();
    let ok: Vec<&&Row> = rows.iter().filter(|r| r.outcome == "reached").collect();
    let of = |f: fn(&Row) -> f64| ok.iter().map(|r| f(r)).collect::<Vec<f64>>();
    let mut rmse = of(|r| r.cross_track_rmse_m);
    let mut pos = of(|r| r.final_position_error_m);
    let mut head = of(|r| r.final_heading_error_deg.abs());
    let worst = of(|r| r.cross_track_max_m);
    let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
    let joins: Vec<f64> = ok.iter().filter_map(|r| r.join_error_m).collect();
    let mut failure_kinds = BTreeMap::new();
    for r in rows.iter().filter(|r| r.outcome != "reached") {
        *failure_kinds.entry(r.failure_kind.clone()).or_insert(0) += 1;
    }
    Summary {
        runs: rows.len(),
        reached: ok.len(),
        success_rate: ok.len() as f64 / rows.len().max(1) as f64,
        cross_track_rmse_median_m: percentile(&mut rmse, 0.5),
        cross_track_rmse_p90_m: percentile(&mut rmse, 0.9),
        cross_track_rmse_max_m: max(&rmse),
        cross_track_max_max_m: max(&worst),
        position_error_median_m: percentile(&mut pos, 0.5),
        position_error_p90_m: percentile(&mut pos, 0.9),
        heading_error_median_deg: percentile(&mut head, 0.5),
        heading_error_p90_deg: percentile(&mut head, 0.9),
        join_error_max_m: (!joins.is_empty()).then(|| max(&joins)),
        failure_kinds,
    }
}

fn finish(
    a: &SweepRepeatArgs,
    route: &Route,
    world: &World,
    jobs: &[Job],
    rows: &[Row],
) -> Result<(), CliError> {
    let mut conditions: Vec<Condition> = Vec::new();
    for j in jobs {
        if !conditions.contains(&j.condition) {
            conditions.push(j.condition);
        }
    }
    let names: Vec<String> = conditions.iter().map(Condition::name).collect();
    let tables: Vec<Table> = conditions
        .iter()
        .zip(&names)
        .map(|(c, name)| Table {
            condition: *c,
            summary: summarize(
                (jobs.iter().zip(rows))
                    .filter(|(j, _)| j.condition == *c)
                    .map(|(_, r)| r),
            ),
            name,
        })
        .collect();
    let doc = Document {
        route: a.route.display().to_string(),
        world: &world.spec.name,
        seed: a.seed,
        summary: summarize(rows.iter()),
        conditions: tables,
        runs: rows,
    };
    let text =
        serde_json::to_string_pretty(&doc).map_err(|e| CliError::io("cannot encode JSON", e))?;
    if let Some(dir) = &a.out {
        if a.starts > 0 {
            write_starts(dir, route, world, rows)?;
        }
        let path = dir.join("sweep.json");
        std::fs::write(&path, &text)
            .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))?;
    }
    if a.json {
        return crate::output::print_document(&text);
    }
    print_tables(&doc);
    Ok(())
}

/// `starts.png` and `.svg`: the starts over the plan, coloured by outcome.
fn write_starts(dir: &Path, route: &Route, world: &World, rows: &[Row]) -> Result<(), CliError> {
    let at = |ok: bool| -> Vec<(f64, f64)> {
        (rows.iter())
            .filter(|r| r.joined && (r.outcome == "reached") == ok)
            .map(|r| (r.start_x, r.start_y))
            .collect()
    };
    let fig = omniservo_report::route::starts(
        &format!("{}: starts within 1 m of the route", world.spec.name),
        &footprints(world),
        &taught_xy(route),
        &at(true),
        &at(false),
    );
    png(&fig, &dir.join("starts.png"))?;
    let svg = omniservo_report::render_svg(&fig).map_err(|e| CliError::Failed(e.to_string()))?;
    let path = dir.join("starts.svg");
    std::fs::write(&path, svg)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}

/// One line per condition (and the whole study when there are several), then each failure.
fn print_tables(doc: &Document) {
    let cm = |m: f64| 100.0 * m;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "{:<40} {:>4} {:>7}  {:>22}  {:>7}  {:>15}  {:>15}",
        "condition",
        "runs",
        "reached",
        "RMSE cm med/p90/max",
        "max cm",
        "final cm med/p90",
        "final ° med/p90"
    );
    let line = |out: &mut std::io::StdoutLock, name: &str, s: &Summary| {
        let _ = writeln!(
            out,
            "{:<40} {:>4} {:>7}  {:>6.2} {:>6.2} {:>8.2}  {:>7.2}  {:>7.2} {:>7.2}  {:>7.3} {:>7.3}",
            name,
            s.runs,
            s.reached,
            cm(s.cross_track_rmse_median_m),
            cm(s.cross_track_rmse_p90_m),
            cm(s.cross_track_rmse_max_m),
            cm(s.cross_track_max_max_m),
            cm(s.position_error_median_m),
            cm(s.position_error_p90_m),
            s.heading_error_median_deg,
            s.heading_error_p90_deg
        );
    };
    for t in &doc.conditions {
        line(&mut out, t.name, &t.summary);
    }
    if doc.conditions.len() > 1 {
        line(&mut out, "all", &doc.summary);
    }
    if let Some(j) = doc.summary.join_error_max_m {
        let _ = writeln!(out, "join error: at most {:.2} cm", cm(j));
    }
    for r in doc.runs.iter().filter(|r| r.outcome != "reached") {
        let _ = writeln!(
            out,
            "  failed from ({:.2}, {:.2}, {:.0}°), {} {} m/s: {} ({})",
            r.start_x, r.start_y, r.start_phi_deg, r.direction, r.speed, r.failure, r.failure_kind
        );
    }
}
