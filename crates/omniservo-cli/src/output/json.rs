use crate::error::CliError;
use crate::simulate::Job;
use omniservo::geometry::wrap_angle;
use omniservo::Pose2;
use omniservo_sim::{Config, RunResult};
use serde::Serialize;
use std::path::Path;

/// A pose as the JSON contract spells it.
#[derive(Serialize)]
struct PoseJson {
    x: f64,
    y: f64,
    phi_deg: f64,
}

impl From<Pose2> for PoseJson {
    fn from(p: Pose2) -> Self {
        Self {
            x: p.x,
            y: p.y,
            phi_deg: wrap_angle(p.phi).to_degrees(),
        }
    }
}

#[derive(Serialize)]
struct RunJson {
    start: PoseJson,
    #[serde(rename = "final")]
    final_pose: PoseJson,
    switch_time_s: Option<f64>,
    tracking_mse: Option<f64>,
    outcome: &'static str,
    phi1: &'static str,
    position_error_m: f64,
    heading_error_deg: f64,
    failure: Option<String>,
    /// Table 1's final location for this cell, in metres and degrees, when it is one.
    paper_final: Option<PoseJson>,
    samples: usize,
}

#[derive(Serialize)]
struct Document<'a> {
    runs: Vec<RunJson>,
    config: &'a Config,
}

fn document<'a>(config: &'a Config, jobs: &[Job], results: &[RunResult]) -> Document<'a> {
    let runs = jobs
        .iter()
        .zip(results)
        .map(|(job, r)| RunJson {
            start: r.start.into(),
            final_pose: r.final_pose.into(),
            switch_time_s: r.switch_time,
            tracking_mse: r.tracking_mse.is_finite().then_some(r.tracking_mse),
            outcome: r.outcome.name(),
            phi1: r.phi1.name(),
            position_error_m: r.position_error(),
            heading_error_deg: r.heading_error_deg(),
            failure: r.failure.clone(),
            paper_final: job.paper.map(|c| PoseJson {
                x: c.paper_final.0 / 100.0,
                y: c.paper_final.1 / 100.0,
                phi_deg: c.paper_final.2,
            }),
            samples: r.samples.len(),
        })
        .collect();
    Document { runs, config }
}

/// Prints the one JSON document of `--json` on stdout.
pub fn print(config: &Config, jobs: &[Job], results: &[RunResult]) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(&document(config, jobs, results))
        .map_err(|e| CliError::io("cannot encode JSON", e))?;
    println!("{text}");
    Ok(())
}

/// Writes the same document to a file.
pub fn write_summary(
    path: &Path,
    config: &Config,
    jobs: &[Job],
    results: &[RunResult],
) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(&document(config, jobs, results))
        .map_err(|e| CliError::io("cannot encode JSON", e))?;
    std::fs::write(path, text).map_err(|e| CliError::io(&format!("{}", path.display()), e))
}
