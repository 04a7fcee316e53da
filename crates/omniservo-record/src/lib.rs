//! The record of a run, read without the simulator: its samples period by period, its
//! result (where it ended, how, and why not, typed), the law it ran. The simulator writes it;
//! the report, the CSV and the replay read it.

pub mod failure;
mod motion;
mod result;
mod sample;

pub use failure::RunFailure;
pub use motion::MotionScore;
pub use result::{ImageRecord, LawKind, Outcome, PaperCell, Phi1Mode, RunResult};
pub use sample::{Phase, Sample};
