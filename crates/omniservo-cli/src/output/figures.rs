//! `--out DIR`'s figures: every figure of `omniservo_report::build` written as SVG and PNG
//! under `DIR/figures/`.

use crate::error::CliError;
use omniservo_config::RobotConfig;
use omniservo_record::RunResult;
use omniservo_report::{build, html::FIGURES, render_png, render_svg, Figure};
use rayon::prelude::*;
use std::path::Path;

/// Writes every figure of the runs into `dir/figures/` as SVG and PNG.
pub fn write_all(dir: &Path, runs: &[RunResult], robot: &RobotConfig) -> Result<usize, CliError> {
    let figures = build::all(runs, &context(robot));
    write_figures(dir, &figures)?;
    Ok(figures.len())
}

/// What the figures read of a robot's configuration.
pub fn context(c: &RobotConfig) -> build::Context {
    build::Context {
        law: c.law,
        tau: c.paper.tau,
        threshold: c.paper.threshold,
    }
}

/// Writes figures into `dir/figures/` as SVG and PNG, in parallel.
pub fn write_figures(dir: &Path, figures: &[Figure]) -> Result<(), CliError> {
    let fig_dir = dir.join(FIGURES);
    std::fs::create_dir_all(&fig_dir)
        .map_err(|e| CliError::io(&format!("cannot create '{}'", fig_dir.display()), e))?;
    figures.par_iter().try_for_each(|fig| {
        let svg = render_svg(fig).map_err(|e| CliError::Failed(e.to_string()))?;
        let svg_path = fig_dir.join(format!("{}.svg", fig.name));
        std::fs::write(&svg_path, svg)
            .map_err(|e| CliError::io(&format!("cannot write '{}'", svg_path.display()), e))?;
        render_png(fig, &fig_dir.join(format!("{}.png", fig.name)))
            .map_err(|e| CliError::Failed(e.to_string()))
    })
}
