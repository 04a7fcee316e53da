//! `omniservo sweep`: many closed-loop runs over starts and seeds, in parallel, each finished
//! run streamed to CSV at once, then a summary beside the accuracy floor.

use crate::args::{StartSet, SweepArgs, SweepCommand};
use crate::error::CliError;
use crate::shard::Shard;
use crate::simulate::{build_config, start_pose};
use indicatif::{ProgressBar, ProgressStyle};
use omniservo::Pose2;
use omniservo_sim::{accuracy_floor, run_keeping, Config, Keep, Outcome, RunResult};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::sync::Mutex;

/// One finished run, as streamed to `sweep.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepRow {
    pub start_x: f64,
    pub start_y: f64,
    pub start_phi_deg: f64,
    pub seed: u64,
    pub final_x: f64,
    pub final_y: f64,
    pub final_phi_deg: f64,
    pub position_error_m: f64,
    pub heading_error_deg: f64,
    pub outcome: String,
    pub failure: String,
    pub switch_time_s: Option<f64>,
    /// Distance of the best pose fitting the noisy target image (3D points known).
    pub floor_m: Option<f64>,
    /// Control time from the end of the pre-motion until the loop stopped, seconds.
    pub duration_s: f64,
    /// The failure's cause as a stable name ([`omniservo_sim::RunFailure::kind`], or
    /// `outside_tolerance`); empty for a run that reached the target. Last, so that
    /// outputs without it (older shards) still read.
    #[serde(default)]
    pub failure_kind: String,
    /// Metres the robot drove, pre-motion included (after the older columns, so that
    /// outputs without it still read).
    #[serde(default)]
    pub path_m: f64,
    /// The control effort ∫ (v² + ω²) dt.
    #[serde(default)]
    pub effort: f64,
}

/// The kind of a run that ended of itself, outside the success tolerance.
pub const OUTSIDE_TOLERANCE: &str = "outside_tolerance";

/// The study's figures.
#[derive(Debug, Clone, Serialize)]
pub struct SweepSummary {
    pub runs: usize,
    pub reached: usize,
    pub success_rate: f64,
    pub position_error_median_m: f64,
    pub position_error_p90_m: f64,
    pub heading_error_median_deg: f64,
    pub heading_error_p90_deg: f64,
    pub floor_median_m: Option<f64>,
    pub floor_p90_m: Option<f64>,
    /// Failure reasons (numbers as `#`) and how many runs each ended.
    pub failures: BTreeMap<String, usize>,
    /// The same by cause ([`SweepRow::failure_kind`]): what to group by.
    pub failure_kinds: BTreeMap<String, usize>,
}

#[derive(Serialize)]
struct Document<'a> {
    summary: &'a SweepSummary,
    runs: &'a [SweepRow],
    config: &'a Config,
    /// Which slice of a study this is (`--shard`); absent for a whole study.
    #[serde(skip_serializing_if = "Option::is_none")]
    shard: Option<Shard>,
}

/// The starts of a named set (docs/results.md).
pub fn starts(set: StartSet, config: &Config) -> Vec<Pose2> {
    match set {
        StartSet::Table1 => omniservo_sim::TABLE1[..4]
            .iter()
            .map(|c| c.start_pose())
            .collect(),
        StartSet::Grid => {
            let mut v = Vec::new();
            for x in [-6.0, -3.0, 0.0, 3.0, 6.0] {
                for y in [-15.0, -10.0, -5.0] {
                    for k in 0..7 {
                        v.push(Pose2::from_degrees(x, y, -45.0 + 15.0 * k as f64));
                    }
                }
            }
            v
        }
        StartSet::Wide => wide(config),
    }
}

/// Distances 2–20 m in every direction (steps of 30°), every heading in steps of 30°, kept
/// where the start is inside the room with a 1 m margin.
fn wide(config: &Config) -> Vec<Pose2> {
    let room = config.sim.room;
    let mut v = Vec::new();
    for d in [2.0, 5.0, 10.0, 15.0, 20.0] {
        for a in 0..12 {
            let ang = f64::from(a) * 30f64.to_radians();
            let (x, y) = (d * ang.sin(), -d * ang.cos());
            let inside = x > room.x_min + 1.0
                && x < room.x_max - 1.0
                && y > room.y_min + 1.0
                && y < room.y_max - 1.0;
            if inside {
                for h in 0..12 {
                    v.push(Pose2::from_degrees(x, y, -180.0 + 30.0 * f64::from(h)));
                }
            }
        }
    }
    v
}

fn row(config: &Config, start: Pose2, seed: u64) -> SweepRow {
    row_of(
        config,
        start,
        seed,
        &run_keeping(config, start, Keep::Scores),
    )
}

/// The row of run `r` of `config` from `start` with `seed`.
pub(crate) fn row_of(config: &Config, start: Pose2, seed: u64, r: &RunResult) -> SweepRow {
    let f = r.final_pose;
    SweepRow {
        start_x: start.x,
        start_y: start.y,
        start_phi_deg: (start.phi.to_degrees() * 1e6).round() / 1e6,
        seed,
        final_x: f.x,
        final_y: f.y,
        final_phi_deg: omniservo::geometry::wrap_angle(f.phi).to_degrees(),
        position_error_m: r.position_error(),
        heading_error_deg: r.heading_error_deg(),
        outcome: r.outcome.name().to_string(),
        failure: match (&r.failure, r.outcome) {
            (Some(f), _) => f.to_string(),
            (None, Outcome::Failed) => "outside the success tolerance".into(),
            (None, Outcome::Reached) => String::new(),
        },
        switch_time_s: r.switch_time,
        floor_m: accuracy_floor(config).map(|p| p.distance_to_origin()),
        duration_s: r.samples.last().map_or(0.0, |s| s.t.max(0.0)),
        failure_kind: match (&r.failure, r.outcome) {
            (Some(f), _) => f.kind().into(),
            (None, Outcome::Failed) => OUTSIDE_TOLERANCE.into(),
            (None, Outcome::Reached) => String::new(),
        },
        path_m: r.motion.path_m,
        effort: r.motion.effort,
    }
}

/// A failure reason as a cause: the clauses that say when it happened ("at t = 12.3 s",
/// "(after 10 consecutive misses)") are dropped and any other number becomes `#`, so that
/// runs failing for one cause at different times count together.
fn reason_key(reason: &str) -> String {
    let number = |tok: &str| {
        let core = tok.trim_matches(|c: char| "(),:;°".contains(c));
        !core.is_empty() && core.parse::<f64>().is_ok()
    };
    let tokens: Vec<&str> = reason.split(' ').collect();
    let mut key: Vec<String> = Vec::with_capacity(tokens.len());
    let mut i = 0;
    while i < tokens.len() {
        let when = match tokens[i..] {
            ["at", "t", "=", t, "s", ..] if number(t) => 5,
            ["(after", n, "consecutive", "misses)", ..] if number(n) => 4,
            _ => 0,
        };
        if when > 0 {
            i += when;
            continue;
        }
        let tok = tokens[i];
        key.push(if number(tok) {
            let core = tok.trim_matches(|c: char| "(),:;°".contains(c));
            tok.replace(core, "#")
        } else {
            tok.to_string()
        });
        i += 1;
    }
    key.join(" ")
}

pub(crate) fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

pub fn summarize(rows: &[SweepRow]) -> SweepSummary {
    let mut pos: Vec<f64> = rows.iter().map(|r| r.position_error_m).collect();
    let mut head: Vec<f64> = rows.iter().map(|r| r.heading_error_deg).collect();
    let mut floor: Vec<f64> = rows.iter().filter_map(|r| r.floor_m).collect();
    let reached = rows.iter().filter(|r| r.outcome == "reached").count();
    let mut failures = BTreeMap::new();
    let mut failure_kinds = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.failure.is_empty()) {
        *failures.entry(reason_key(&r.failure)).or_insert(0) += 1;
        *failure_kinds.entry(r.failure_kind.clone()).or_insert(0) += 1;
    }
    let floor_median = (!floor.is_empty()).then(|| percentile(&mut floor, 0.5));
    let floor_p90 = (!floor.is_empty()).then(|| percentile(&mut floor, 0.9));
    SweepSummary {
        runs: rows.len(),
        reached,
        success_rate: reached as f64 / rows.len().max(1) as f64,
        position_error_median_m: percentile(&mut pos, 0.5),
        position_error_p90_m: percentile(&mut pos, 0.9),
        heading_error_median_deg: percentile(&mut head, 0.5),
        heading_error_p90_deg: percentile(&mut head, 0.9),
        floor_median_m: floor_median,
        floor_p90_m: floor_p90,
        failures,
        failure_kinds,
    }
}

/// A sweep's configuration and starts from its flags, each checked: one `--phi1`, a seed
/// count in range, `--start` inside the room (added to `--starts`' set, or alone, or Table 1
/// when neither is given).
pub fn study(args: &SweepArgs) -> Result<(Config, Vec<Pose2>), CliError> {
    if args.sim.phi1.len() > 1 {
        return Err(CliError::bad(format!(
            "--phi1 takes one value in sweep, got {}",
            args.sim.phi1.len()
        )));
    }
    let config = build_config(&args.sim)?;
    if args.seeds == 0 || args.seeds > 1_000_000 {
        return Err(CliError::bad(format!(
            "--seeds {}: must be 1 ..= 1000000",
            args.seeds
        )));
    }
    let extra = args
        .sim
        .start
        .map(|s| start_pose("--start", s, &config))
        .transpose()?;
    let mut start_list = match (args.starts, extra) {
        (Some(set), _) => starts(set, &config),
        (None, Some(_)) => Vec::new(),
        (None, None) => starts(StartSet::Table1, &config),
    };
    start_list.extend(extra);
    Ok((config, start_list))
}

/// `omniservo sweep` (and `sweep merge`).
pub fn run_sweep(args: &SweepArgs) -> Result<(), CliError> {
    match &args.merge {
        Some(SweepCommand::Merge(m)) => return crate::shard::merge(m),
        Some(SweepCommand::Repeat(r)) => return crate::sweep_repeat::run(r),
        None => {}
    }
    let (config, start_list) = study(args)?;
    let first = config.sim.seed;
    let mut jobs: Vec<(Pose2, u64)> = start_list
        .iter()
        .flat_map(|&s| (0..args.seeds).map(move |k| (s, first + k)))
        .collect();
    let shard = args.shard.map(|s| Shard {
        runs: jobs.len(),
        ..s
    });
    if let Some(s) = shard {
        jobs = jobs
            .into_iter()
            .enumerate()
            .filter_map(|(i, job)| s.owns(i).then_some(job))
            .collect();
    }
    let writer = match &args.sim.out {
        Some(dir) => Some(Mutex::new(open_csv(dir)?)),
        None => None,
    };
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let rows: Vec<SweepRow> = jobs
        .par_iter()
        .map(|&(start, seed)| {
            let mut c = config.clone();
            c.sim.seed = seed;
            let r = row(&c, start, seed);
            if let Some(w) = &writer {
                if let Ok(mut w) = w.lock() {
                    // Streamed and flushed per run, so an interrupted sweep keeps what finished.
                    let _ = w.serialize(&r).and_then(|_| w.flush().map_err(Into::into));
                }
            }
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    finish_study(
        &rows,
        &config,
        shard,
        args.sim.out.as_deref(),
        args.sim.json,
    )
}

/// A study's rows (in the study's order) to its summary, `sweep.json` and figures under
/// `out`, and the summary (or the JSON) on stdout.
pub fn finish_study(
    rows: &[SweepRow],
    config: &Config,
    shard: Option<Shard>,
    out: Option<&Path>,
    json: bool,
) -> Result<(), CliError> {
    let summary = summarize(rows);
    let doc = Document {
        summary: &summary,
        runs: rows,
        config,
        shard,
    };
    let text =
        serde_json::to_string_pretty(&doc).map_err(|e| CliError::io("cannot encode JSON", e))?;
    if let Some(dir) = out {
        write_figures(dir, rows)?;
        let path = dir.join("sweep.json");
        std::fs::write(&path, &text)
            .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))?;
    }
    if json {
        crate::output::print_document(&text)?;
    } else {
        print_summary(&summary);
    }
    Ok(())
}

/// The basin map and error distributions, SVG and PNG, into `dir/figures/`.
fn write_figures(dir: &Path, rows: &[SweepRow]) -> Result<(), CliError> {
    use omniservo_report::sweep::{basin, error_distribution, SweepPoint};
    let points: Vec<SweepPoint> = rows
        .iter()
        .map(|r| SweepPoint {
            start: Pose2::from_degrees(r.start_x, r.start_y, r.start_phi_deg),
            position_error_m: r.position_error_m,
            heading_error_deg: r.heading_error_deg,
            reached: r.outcome == "reached",
            floor_m: r.floor_m,
        })
        .collect();
    crate::output::figures::write_figures(dir, &[basin(&points), error_distribution(&points)])
}

/// `dir/sweep.csv`, created with its folder and locked for as long as the writer lives: two
/// studies streaming into one folder interleaved their rows mid-line, so the second is
/// refused (before it empties the first's file).
pub fn open_csv(dir: &Path) -> Result<csv::Writer<std::fs::File>, CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", dir.display()), e))?;
    let path = dir.join("sweep.csv");
    let cannot = |e: std::io::Error| CliError::io(&format!("cannot write '{}'", path.display()), e);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(cannot)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(CliError::bad(format!(
                "--out {}: another sweep is writing this folder",
                dir.display()
            )))
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(cannot(e)),
    }
    file.set_len(0).map_err(cannot)?;
    Ok(csv::Writer::from_writer(file))
}

fn print_summary(s: &SweepSummary) {
    let cm = |m: f64| m * 100.0;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(
        out,
        "{} runs, {} reached ({:.1} %)",
        s.runs,
        s.reached,
        100.0 * s.success_rate
    );
    let _ = writeln!(
        out,
        "final position error: median {:.2} cm, 90th percentile {:.2} cm",
        cm(s.position_error_median_m),
        cm(s.position_error_p90_m)
    );
    let _ = writeln!(
        out,
        "final heading error:  median {:.3}°, 90th percentile {:.3}°",
        s.heading_error_median_deg, s.heading_error_p90_deg
    );
    if let (Some(m), Some(p)) = (s.floor_median_m, s.floor_p90_m) {
        let ratio = |a: f64, b: f64| {
            if b > 1e-6 {
                format!("{:.1}×", a / b)
            } else {
                "-".into()
            }
        };
        let _ = writeln!(
            out,
            "accuracy floor:       median {:.2} cm, 90th percentile {:.2} cm (achieved/floor {} and {})",
            cm(m),
            cm(p),
            ratio(s.position_error_median_m, m),
            ratio(s.position_error_p90_m, p)
        );
    }
    for (reason, n) in &s.failures {
        let _ = writeln!(out, "  {n} × {reason}");
    }
}

#[cfg(test)]
mod tests {
    use super::reason_key;

    #[test]
    fn a_failure_key_names_the_cause_not_the_time() {
        assert_eq!(
            reason_key("the robot left the room at t = 12.34 s"),
            "the robot left the room"
        );
        assert_eq!(
            reason_key("no estimate: only 3 triplets (after 101 consecutive misses)"),
            "no estimate: only # triplets"
        );
        assert_eq!(
            reason_key("the stop rule never fired"),
            "the stop rule never fired"
        );
        assert_eq!(
            reason_key("median bearing difference 65.14° over 30 correspondences (limit 1°)"),
            "median bearing difference #° over # correspondences (limit #°)"
        );
    }
}
