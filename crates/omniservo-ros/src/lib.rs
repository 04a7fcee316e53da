//! omniservo on ROS 2, in pure Rust (ros2-client over RustDDS): the servo node
//! (`omniservo ros`) and a simulated robot (`omniservo ros-sim`) that speaks the same topics.
//! The node's logic ([`servo::ServoNode`]) is free of transport and tested on its own.
//!
//! A camera driver's `sensor_msgs/Image` becomes the gray picture the front end reads, every
//! field checked; a malformed one is refused with its reason:
//!
//! ```
//! use omniservo_ros::convert::{to_gray, ImageError};
//! use omniservo_ros::msgs::{Header, Image};
//!
//! let rgb = Image {
//!     header: Header::default(),
//!     height: 2,
//!     width: 3,
//!     encoding: "rgb8".into(),
//!     is_bigendian: 0,
//!     step: 9,
//!     data: vec![255; 18], // white
//! };
//! let gray = to_gray(&rgb)?;
//! assert_eq!(gray.dimensions(), (3, 2));
//! assert!(gray.pixels().all(|p| p.0 == [255]));
//!
//! let wrong = Image { encoding: "yuv422".into(), ..rgb };
//! assert_eq!(to_gray(&wrong), Err(ImageError::Encoding("yuv422".into())));
//! # Ok::<(), ImageError>(())
//! ```

pub mod bag;
pub mod convert;
pub mod intake;
pub mod logic;
pub mod msgs;
pub mod replay;
pub mod replay_node;
pub mod route_node;
pub mod security;
pub mod servo;
pub mod servo_node;
pub mod sim_node;
pub mod teach_node;
pub mod transport;

pub use logic::NodeLogic;
pub use route_node::{RouteNode, RouteStatus};
pub use servo::{Belief, Phase, ServoNode, ServoParams, Status};
pub use servo_node::{run_node, run_servo, RecordOptions, ServoOptions, ServoReport};
pub use sim_node::{run_sim, SimOptions, SimReport};
pub use teach_node::{TeachNode, TeachStatus};
pub use transport::{Network, RosError};
