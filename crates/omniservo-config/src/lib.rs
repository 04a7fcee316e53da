//! What a robot runs, in one table: the law and its parameters, the estimator and MSAC, the
//! command limits, the pre-motion, the fail-safe, the camera and the image front end
//! (`[robot]` in a TOML file, docs/configuration.md). The simulator's configuration is this
//! plus the world, the faults and the seed; a robot's node reads this alone.
//!
//! ```
//! let text = "[robot]\nlaw = \"robust\"\nestimator = \"msac\"\n[robot.limits]\nv_max = 0.3\n";
//! let robot = omniservo_config::RobotConfig::from_toml(text)?;
//! assert_eq!(robot.limits.v_max, Some(0.3));
//! # Ok::<(), omniservo_config::RobotConfigError>(())
//! ```

mod document;
mod error;
mod moved;
mod premotion;
mod robot;

pub use error::RobotConfigError;
pub use moved::check_moved;
pub use omniservo_calib::CameraConfig;
pub use premotion::PremotionConfig;
pub use robot::{Phi1Source, RobotConfig, ROBOT_LIMITS};
