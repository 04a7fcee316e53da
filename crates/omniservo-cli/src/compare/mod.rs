//! `omniservo compare`: every law over the same scenarios — the same starts, seeds, bearings
//! and limits, through the same run object — and what tells them apart: `compare.json`, a
//! table per scenario, the table "which law, when", the paper's claims weighed, figures and
//! `report.html` (docs/peers.md, "Comparing the laws").

mod outputs;
mod scenarios;
mod verdicts;

use crate::args::{CompareArgs, LawArg};
use crate::error::CliError;
use crate::sweep::{row_of, study, summarize, SweepRow, SweepSummary};
use indicatif::{ProgressBar, ProgressStyle};
use omniservo::Pose2;
use omniservo_sim::{run_keeping, Config, Keep, RunResult};
use rayon::prelude::*;
use scenarios::{law_name, Scenario, ScenarioFile};
use serde::Serialize;

/// Every law `compare` runs by default, in its tables' order.
const ALL_LAWS: [LawArg; 5] = [
    LawArg::Paper,
    LawArg::Robust,
    LawArg::Pbvs,
    LawArg::Epipolar,
    LawArg::Homography,
];

/// One law in one scenario: its runs and what they come to.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub law: &'static str,
    pub summary: SweepSummary,
    /// Medians over all runs: metres driven, control effort, seconds of control.
    pub path_median_m: f64,
    pub effort_median: f64,
    pub time_median_s: f64,
    pub runs: Vec<SweepRow>,
    /// The first run's true path, for the figures.
    #[serde(skip)]
    pub path: Path,
}

/// One scenario's cells.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioResult {
    #[serde(flatten)]
    pub scenario: Scenario,
    pub cells: Vec<Cell>,
    /// The first start, the one the paths figure shows.
    #[serde(skip)]
    pub first_start: Option<Pose2>,
}

/// A run to make: which scenario and law, the configuration, the start and seed, and
/// whether its samples are kept (the first of a cell: its path is drawn).
struct Job {
    scenario: usize,
    law: usize,
    config: Config,
    start: Pose2,
    seed: u64,
    keep: Keep,
}

/// `omniservo compare`.
pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    if args.print_scenarios {
        crate::outln!("{}", scenarios::BUILT_IN.trim_end());
        return Ok(());
    }
    let out = args
        .out
        .as_deref()
        .ok_or_else(|| CliError::bad("--out DIR is required (where compare.json goes)"))?;
    let file = ScenarioFile::load(args.scenarios.as_deref())?;
    let laws: Vec<LawArg> = match args.laws.is_empty() {
        true => ALL_LAWS.to_vec(),
        false => args.laws.clone(),
    };
    let chosen: Vec<&Scenario> = file
        .scenarios
        .iter()
        .filter(|s| args.only.is_empty() || args.only.contains(&s.name))
        .collect();
    if let Some(n) = args
        .only
        .iter()
        .find(|n| !file.scenarios.iter().any(|s| &s.name == *n))
    {
        return Err(CliError::bad(format!("--only {n}: no such scenario")));
    }
    let (jobs, mut results) = plan(&chosen, &laws)?;
    let rows = execute(&jobs);
    for (job, (row, path)) in jobs.iter().zip(rows) {
        let cell = &mut results[job.scenario].cells[job.law];
        if let Some(path) = path {
            cell.path = path;
        }
        cell.runs.push(row);
    }
    for cell in results.iter_mut().flat_map(|r| r.cells.iter_mut()) {
        finish(cell);
    }
    let claims = verdicts::weigh(&file.claims, &results);
    outputs::write(out, &results, &claims, &laws)?;
    outputs::print(&results, &claims);
    Ok(())
}

/// The runs of every scenario and law, and the empty results they fill.
fn plan(
    chosen: &[&Scenario],
    laws: &[LawArg],
) -> Result<(Vec<Job>, Vec<ScenarioResult>), CliError> {
    let mut jobs = Vec::new();
    let mut results = Vec::new();
    for (si, s) in chosen.iter().enumerate() {
        let mut cells = Vec::new();
        let mut first_start = None;
        for &law in laws.iter().filter(|l| s.runs(**l)) {
            let sweep = s.sweep_for(law)?;
            let (config, list) =
                study(&sweep).map_err(|e| CliError::bad(format!("scenario '{}': {e}", s.name)))?;
            first_start = first_start.or(list.first().copied());
            let li = cells.len();
            for (k, &start) in list.iter().enumerate() {
                for j in 0..sweep.seeds {
                    let mut c = config.clone();
                    c.sim.seed = config.sim.seed + j;
                    let keep = match k == 0 && j == 0 {
                        true => Keep::Everything,
                        false => Keep::Scores,
                    };
                    let seed = c.sim.seed;
                    jobs.push(Job {
                        scenario: si,
                        law: li,
                        config: c,
                        start,
                        seed,
                        keep,
                    });
                }
            }
            cells.push(Cell {
                law: law_name(law),
                summary: summarize(&[]),
                path_median_m: f64::NAN,
                effort_median: f64::NAN,
                time_median_s: f64::NAN,
                runs: Vec::new(),
                path: Vec::new(),
            });
        }
        results.push(ScenarioResult {
            scenario: (*s).clone(),
            cells,
            first_start,
        });
    }
    Ok((jobs, results))
}

/// A true path on the plane, (x, y) metres.
type Path = Vec<(f64, f64)>;

/// Every run, in parallel, in the jobs' order: its row, and its path when kept.
fn execute(jobs: &[Job]) -> Vec<(SweepRow, Option<Path>)> {
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let rows = jobs
        .par_iter()
        .map(|j| {
            let r: RunResult = run_keeping(&j.config, j.start, j.keep);
            let path = (j.keep == Keep::Everything)
                .then(|| r.samples.iter().map(|s| (s.pose.x, s.pose.y)).collect());
            bar.inc(1);
            (row_of(&j.config, j.start, j.seed, &r), path)
        })
        .collect();
    bar.finish_and_clear();
    rows
}

/// A cell's summary and medians from its runs.
fn finish(cell: &mut Cell) {
    cell.summary = summarize(&cell.runs);
    let median = |f: fn(&SweepRow) -> f64| {
        let mut v: Vec<f64> = cell.runs.iter().map(f).collect();
        crate::sweep::percentile(&mut v, 0.5)
    };
    cell.path_median_m = median(|r| r.path_m);
    cell.effort_median = median(|r| r.effort);
    cell.time_median_s = median(|r| r.duration_s);
}
