//! The one JSON document of `--json` and `summary.json`: the runs, their outcomes beside
//! the paper's values, and the configuration they ran with (docs/cli.md, "The contract").

use crate::error::CliError;
use crate::simulate::Job;
use omniservo_record::RunResult;
use omniservo_report::{RunSummary, Summary};
use std::path::Path;

/// The document of `--json` and `summary.json` (docs/cli.md, "The contract").
pub fn document(
    config: &impl serde::Serialize,
    jobs: &[Job],
    results: &[RunResult],
    csv: &[String],
) -> Summary {
    let runs = jobs
        .iter()
        .zip(results)
        .enumerate()
        .map(|(i, (job, r))| RunSummary {
            csv: csv.get(i).cloned(),
            ..RunSummary::new(r, job.paper.as_ref())
        })
        .collect();
    Summary {
        runs,
        // A configuration always encodes (serde_json writes a non-finite number as null).
        config: serde_json::to_value(config).unwrap_or_default(),
    }
}

fn encode(doc: &Summary) -> Result<String, CliError> {
    serde_json::to_string_pretty(doc).map_err(|e| CliError::io("cannot encode JSON", e))
}

/// Prints the one JSON document of `--json` on stdout.
pub fn print(doc: &Summary) -> Result<(), CliError> {
    super::print_document(&encode(doc)?)
}

/// Writes the document to a file.
pub fn write(path: &Path, doc: &Summary) -> Result<(), CliError> {
    std::fs::write(path, encode(doc)?)
        .map_err(|e| CliError::io(&format!("cannot write '{}'", path.display()), e))
}
