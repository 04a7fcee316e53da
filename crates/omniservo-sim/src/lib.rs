//! The simulator: the only place that knows the true pose. It uses it to render measurements
//! and to score the result; the controller sees bearings and tensors only.

pub mod closed_loop;
pub mod config;
pub mod faults;
pub mod floor;
pub mod images;
pub mod measure;
pub mod record;
pub mod recorder;
pub mod scene;
pub mod study;

pub use closed_loop::{accuracy_floor, run, run_keeping, ImageRecord, Outcome, RunResult};
pub use config::{Config, ConfigError, LawKind, Measure, Phi1Mode, SimParams, TensorSource};
pub use faults::Faults;
pub use measure::{Eye, MeasurementModel, View};
pub use record::{Phase, Sample};
pub use recorder::Keep;
pub use scene::{Room, Scene};
pub use study::{paper_study, PaperCell, TABLE1};
