//! The paper's simulation study: the starts and printed final locations of its Table 1, run
//! with both φ1 modes.

use crate::closed_loop::run;
use crate::config::{Config, Phi1Mode};
use omniservo_record::RunResult;

pub use omniservo_record::PaperCell;

/// Table 1 of the paper: four starts, φ1 known (first block) and φ1 = 0 (second block).
pub const TABLE1: [PaperCell; 8] = [
    cell((5.0, -5.0, 45.0), Phi1Mode::Known, (-0.28, 0.59, 0.10)),
    cell((-5.0, -12.0, -30.0), Phi1Mode::Known, (0.85, 0.71, 0.02)),
    cell((0.0, -8.0, 0.0), Phi1Mode::Known, (0.0, 0.11, 0.0)),
    cell((1.0, -14.0, -6.0), Phi1Mode::Known, (0.91, -0.47, 0.08)),
    cell((5.0, -5.0, 45.0), Phi1Mode::Zero, (-0.51, 0.86, 0.11)),
    cell((-5.0, -12.0, -30.0), Phi1Mode::Zero, (0.77, 0.39, 0.01)),
    cell((0.0, -8.0, 0.0), Phi1Mode::Zero, (0.0, 0.11, 0.0)),
    cell((1.0, -14.0, -6.0), Phi1Mode::Zero, (0.98, -0.25, 0.07)),
];

const fn cell(start: (f64, f64, f64), phi1: Phi1Mode, paper_final: (f64, f64, f64)) -> PaperCell {
    PaperCell {
        start,
        phi1,
        paper_final,
    }
}

/// Runs every cell of Table 1 under `config` (its φ1 mode set per cell).
pub fn paper_study(config: &Config) -> Vec<(PaperCell, RunResult)> {
    TABLE1
        .iter()
        .map(|cell| {
            let mut c = config.clone();
            c.set_phi1_mode(cell.phi1);
            (*cell, run(&c, cell.start_pose()))
        })
        .collect()
}
