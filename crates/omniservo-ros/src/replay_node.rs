//! `omniservo replay BAG --route DIR` and `--teach DIR`: a bag through a node's logic
//! ([`NodeLogic`]: a route's repeat, or teaching) with the calls the live loop
//! (`servo_node.rs`) makes — each image, each order, each odometry message, in the bag's
//! order — so that a recording of the live node replays to the same commands.

use crate::bag::{self, BagError, BagMessage};
use crate::convert::from_rep103;
use crate::logic::NodeLogic;
use crate::msgs::Odometry;
use crate::replay::{bad, decode_image, listing};
use omniservo::{Pose2, Velocity};
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;

/// The topics of a replay.
#[derive(Debug, Clone)]
pub struct NodeReplayOptions {
    pub image_topic: String,
    /// std_msgs/String orders ("stop", …), as the live node takes them.
    pub command_topic: String,
    /// nav_msgs/Odometry, given to the logic (a teaching node records it) and kept.
    pub odom_topic: String,
    /// Images stamped earlier are skipped, seconds.
    pub start_stamp: Option<f64>,
}

/// What the logic did with one image (or one order): the command, and the status after it.
#[derive(Debug, Clone)]
pub struct NodeRow {
    pub stamp: f64,
    pub command: Option<Velocity>,
    pub phase: &'static str,
    /// The status as the status topic carries it (JSON).
    pub status: String,
}

/// A whole replay: its rows, the bag's odometry, and whatever stopped it early.
#[derive(Debug, Clone, Default)]
pub struct NodeReplay {
    pub rows: Vec<NodeRow>,
    /// (stamp, pose) in our axes (REP 103 converted).
    pub odometry: Vec<(f64, Pose2)>,
    pub images: usize,
    pub error: Option<BagError>,
}

/// Feeds the bag through `logic`; see the module documentation.
pub fn replay_node<L: NodeLogic>(
    bag_path: &Path,
    logic: &mut L,
    opt: &NodeReplayOptions,
) -> NodeReplay {
    let mut pass = Pass {
        bag: bag_path,
        opt,
        logic,
        last_stamp: None,
        topics: BTreeMap::new(),
        out: NodeReplay::default(),
    };
    let mut fault = None;
    let visited = bag::visit(bag_path, &mut |m| match pass.message(m) {
        Ok(()) => ControlFlow::Continue(()),
        Err(e) => {
            fault = Some(e);
            ControlFlow::Break(())
        }
    });
    let error = fault.or(visited.err()).or_else(|| pass.nothing_to_replay());
    let mut out = pass.out;
    out.error = error;
    out
}

/// The state of one pass over the bag.
struct Pass<'a, L> {
    bag: &'a Path,
    opt: &'a NodeReplayOptions,
    logic: &'a mut L,
    last_stamp: Option<f64>,
    topics: BTreeMap<String, (String, usize)>,
    out: NodeReplay,
}

impl<L: NodeLogic> Pass<'_, L> {
    fn message(&mut self, m: BagMessage<'_>) -> Result<(), BagError> {
        let kind = bag::normalize_type(m.type_name);
        let seen = self
            .topics
            .entry(m.topic.to_string())
            .or_insert_with(|| (kind.to_string(), 0));
        seen.1 += 1;
        let index = seen.1;
        let bad = |reason: &str| bad(self.bag, m.topic, index, reason);
        if m.topic == self.opt.image_topic {
            let size = self.logic.image_size();
            let (img, stamp) = decode_image(self.bag, m.topic, size, &kind, m.data, index)?;
            if self.opt.start_stamp.is_some_and(|s| stamp < s) {
                return Ok(());
            }
            self.out.images += 1;
            // A gap in the bag's stamps, as the live node's watchdog would have seen it.
            if self.logic.is_moving() {
                for v in self.logic.watchdog(stamp) {
                    self.push(stamp, Some(v));
                }
            }
            self.last_stamp = Some(stamp);
            let command = self.logic.on_image(&img, stamp);
            self.push(stamp, command);
        } else if m.topic == self.opt.command_topic && kind == "std_msgs/msg/String" {
            let order: String = bag::decode(m.data).map_err(|e| bad(&e))?;
            match order.trim() {
                "stop" => {
                    let stamp = self.last_stamp.unwrap_or(0.0);
                    if let Some(v) = self.logic.stop(stamp, "stop requested") {
                        self.push(stamp, Some(v));
                    }
                }
                other => {
                    // The live node logs an order it does not know and goes on: so does this.
                    let _ = self.logic.order(other);
                }
            }
        } else if m.topic == self.opt.odom_topic && kind == "nav_msgs/msg/Odometry" {
            let o: Odometry = bag::decode(m.data).map_err(|e| bad(&e))?;
            let (stamp, pose) = (o.header.stamp.seconds(), from_rep103(&o.pose.pose));
            self.logic.odometry(stamp, pose);
            self.out.odometry.push((stamp, pose));
        }
        Ok(())
    }

    fn push(&mut self, stamp: f64, command: Option<Velocity>) {
        self.out.rows.push(NodeRow {
            stamp,
            command,
            phase: self.logic.phase_name(),
            status: self.logic.status_json(),
        });
    }

    /// Why the bag gave the logic nothing to do, if it did not.
    fn nothing_to_replay(&self) -> Option<BagError> {
        let topic = &self.opt.image_topic;
        let reason = match self.topics.get(topic) {
            None => format!("not in the bag (topics: {})", listing(&self.topics)),
            Some(_) if self.out.images == 0 => "no image to replay".into(),
            Some(_) => return None,
        };
        Some(BagError::Topic {
            bag: self.bag.to_path_buf(),
            topic: topic.clone(),
            reason,
        })
    }
}
