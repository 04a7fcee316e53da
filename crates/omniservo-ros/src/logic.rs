//! What the node's loop (`servo_node.rs`) asks of the robot side it runs, whatever that is:
//! homing on a target image ([`crate::ServoNode`]) or repeating a route
//! ([`crate::RouteNode`]). Images with stamps in, commands and a JSON status out.

use image::GrayImage;
use omniservo::Velocity;

/// The robot side of a node; see the module documentation.
pub trait NodeLogic {
    /// The image size the camera model expects.
    fn image_size(&self) -> (u32, u32);
    /// The status topic's phase name.
    fn phase_name(&self) -> &'static str;
    /// Whether the robot is being driven (the image watchdog is armed).
    fn is_moving(&self) -> bool;
    /// Done or stopped: nothing more goes to the wheels.
    fn is_finished(&self) -> bool;
    /// Why it stopped, or why the last image gave nothing.
    fn reason(&self) -> Option<String>;
    /// The status as the status topic carries it.
    fn status_json(&self) -> String;
    /// One image taken at `stamp` seconds: the command to send, if any.
    fn on_image(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity>;
    /// The commands a gap in the images leaves due at `now` (stamp time).
    fn watchdog(&mut self, now: f64) -> Vec<Velocity>;
    /// Stops for good on a user's request: one zero command, then silence.
    fn stop(&mut self, stamp: f64, reason: &str) -> Option<Velocity>;
    /// An order from the order topic other than "stop"; `Err`: the orders it knows.
    fn order(&mut self, order: &str) -> Result<(), &'static str>;
    /// An odometry message: its stamp and pose, our axes (a node that teaches records it).
    fn odometry(&mut self, _stamp: f64, _pose: omniservo::Pose2) {}
}

impl NodeLogic for crate::ServoNode {
    fn image_size(&self) -> (u32, u32) {
        crate::ServoNode::image_size(self)
    }
    fn phase_name(&self) -> &'static str {
        self.phase().name()
    }
    fn is_moving(&self) -> bool {
        self.phase().is_moving()
    }
    fn is_finished(&self) -> bool {
        self.phase().is_finished()
    }
    fn reason(&self) -> Option<String> {
        self.status().reason.clone()
    }
    fn status_json(&self) -> String {
        serde_json::to_string(self.status()).unwrap_or_default()
    }
    fn on_image(&mut self, img: &GrayImage, stamp: f64) -> Option<Velocity> {
        crate::ServoNode::on_image(self, img, stamp)
    }
    fn watchdog(&mut self, now: f64) -> Vec<Velocity> {
        (crate::ServoNode::watchdog(self, now).iter())
            .filter_map(|p| p.command)
            .collect()
    }
    fn stop(&mut self, stamp: f64, reason: &str) -> Option<Velocity> {
        crate::ServoNode::stop(self, stamp, reason)
    }
    fn order(&mut self, order: &str) -> Result<(), &'static str> {
        match order {
            "teach" => {
                self.teach();
                Ok(())
            }
            _ => Err("teach, stop"),
        }
    }
}
