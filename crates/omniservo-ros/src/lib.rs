//! omniservo on ROS 2, in pure Rust (ros2-client over RustDDS): the servo node
//! (`omniservo ros`) and a simulated robot (`omniservo ros-sim`) that speaks the same topics.
//! The node's logic ([`servo::ServoNode`]) is free of transport and tested on its own.

pub mod convert;
pub mod msgs;
pub mod servo;
pub mod servo_node;
pub mod sim_node;
pub mod transport;

pub use servo::{Phase, ServoNode, ServoParams, Status};
pub use servo_node::{run_servo, ServoOptions, ServoReport};
pub use sim_node::{run_sim, SimOptions, SimReport};
pub use transport::{Network, RosError};
