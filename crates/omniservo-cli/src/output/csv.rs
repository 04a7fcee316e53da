//! `--out DIR`'s time series: one CSV per run, a row per control period (t < 0 is the
//! pre-motion, an empty cell is "no value"), the columns of docs/cli.md.

use crate::error::CliError;
use omniservo::Tensor1D;
use omniservo_sim::{RunResult, Sample};
use std::path::Path;

/// The CSV columns of a run's time series.
pub fn header() -> Vec<&'static str> {
    let mut h = vec![
        "t", "x", "y", "phi", "v", "omega", "xi1", "xi2", "xi1_ref", "xi2_ref", "det", "mode",
    ];
    h.extend(Tensor1D::NAMES);
    h.extend([
        "triplets",
        "safety",
        "miss",
        "belief_x",
        "belief_y",
        "belief_phi",
    ]);
    h
}

fn row(s: &Sample) -> Vec<String> {
    let mut r: Vec<String> = [
        s.t,
        s.pose.x,
        s.pose.y,
        s.pose.phi,
        s.command.v,
        s.command.omega,
        at(s.outputs, 0),
        at(s.outputs, 1),
        at(s.references, 0),
        at(s.references, 1),
        s.det.unwrap_or(f64::NAN),
    ]
    .iter()
    .map(|x| fmt(*x))
    .collect();
    r.push(s.phase.name().to_string());
    let tensor = s.tensor.map_or([f64::NAN; 8], |t| t.0);
    r.extend(tensor.iter().map(|x| fmt(*x)));
    r.push(s.triplets.to_string());
    r.push(s.safety.to_string());
    r.push(s.miss.clone().unwrap_or_default());
    let b = s.belief.map_or([f64::NAN; 3], |p| [p.x, p.y, p.phi]);
    r.extend(b.iter().map(|x| fmt(*x)));
    r
}

/// Element `k` of a pair, NaN (an empty cell) when there is none.
fn at(pair: Option<[f64; 2]>, k: usize) -> f64 {
    pair.map_or(f64::NAN, |p| p[k])
}

/// Empty for NaN (no value), shortest round-trip text otherwise.
fn fmt(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        format!("{x}")
    }
}

/// The file name of run `i`: its index, start and φ1 mode.
pub fn file_name(i: usize, r: &RunResult) -> String {
    format!(
        "run{}_{}_{}_{}_phi1-{}.csv",
        i + 1,
        r.start.x,
        r.start.y,
        (r.start.phi.to_degrees() * 100.0).round() / 100.0,
        r.phi1.name()
    )
}

/// Writes one CSV per run into `dir` (created if needed); returns the file names.
pub fn write_runs(dir: &Path, results: &[RunResult]) -> Result<Vec<String>, CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", dir.display()), e))?;
    results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let name = file_name(i, r);
            write_run(&dir.join(&name), r)?;
            Ok(name)
        })
        .collect()
}

fn write_run(path: &Path, r: &RunResult) -> Result<(), CliError> {
    let err = |e: csv::Error| CliError::io(&format!("cannot write '{}'", path.display()), e);
    let mut w = csv::Writer::from_path(path).map_err(err)?;
    w.write_record(header()).map_err(err)?;
    for s in &r.samples {
        w.write_record(row(s)).map_err(err)?;
    }
    w.flush()
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}
