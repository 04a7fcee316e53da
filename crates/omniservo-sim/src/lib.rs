//! The simulator: the only place that knows the true pose. It uses it to render measurements
//! and to score the result; the controller sees bearings and tensors only.
//!
//! One closed-loop run of the paper's law from Table 1's (0, −8 m, 0°), at 20 Hz:
//!
//! ```
//! use omniservo::Pose2;
//! use omniservo_sim::{run, Config, Outcome};
//!
//! let mut config = Config::default(); // the reference room, the paper's gains
//! config.sim.dt = 0.05;
//! let result = run(&config, Pose2::from_degrees(0.0, -8.0, 0.0));
//! assert_eq!(result.outcome, Outcome::Reached);
//! assert!(result.position_error() < 0.01); // metres
//! assert!(result.switch_time.is_some()); // it switched to the bounded law (16)
//! ```

pub mod closed_loop;
pub mod config;
pub use omniservo_record::failure;
pub mod faults;
pub mod floor;
pub mod images;
pub mod measure;
/// The record of a run (its own crate, `omniservo-record`).
pub use omniservo_record as record;
pub mod recorder;
pub mod repeat;
pub mod repeat_starts;
pub mod scene;
pub mod study;
pub mod teach;
pub mod world;

pub use closed_loop::{accuracy_floor, run, run_keeping};
pub use config::{Config, ConfigError, LawKind, Measure, Phi1Mode, SimParams, TensorSource};
pub use failure::RunFailure;
pub use faults::Faults;
pub use measure::{Eye, MeasurementModel, View};
pub use omniservo_record::{ImageRecord, Outcome, RunResult};
pub use record::{Phase, Sample};
pub use recorder::Keep;
pub use scene::{Room, Scene, SceneKind};
pub use study::{paper_study, PaperCell, TABLE1};
pub use world::{World, WorldFileError};
