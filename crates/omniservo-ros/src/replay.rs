//! `omniservo replay`: a bag's camera images fed through the servo node in the bag's own time
//! (their header stamps), as fast as they decode — what the node would have commanded, image
//! by image. The orders the node got ("teach", "stop") replay at their place; odometry, when
//! the bag has it, is kept beside the node's belief, never given to it.

use crate::bag::{self, record::TARGET_TOPIC, BagError, BagMessage};
use crate::convert::{compressed_to_gray, from_rep103, to_gray, ImageError};
use crate::msgs::{CompressedImage, Image, Odometry};
use crate::servo::{Phase, ServoNode, Status};
use image::GrayImage;
use omniservo::run::Period;
use omniservo::{Pose2, Velocity};
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

const IMAGE: &str = "sensor_msgs/msg/Image";
const COMPRESSED: &str = "sensor_msgs/msg/CompressedImage";

/// Where the target image comes from.
#[derive(Debug, Clone)]
pub enum TargetSource {
    /// A picture given by the user.
    Image(GrayImage),
    /// The bag's image with this stamp (seconds); it is not replayed as a current view.
    Stamp(f64),
    /// What the recording holds: its target channel, or a "teach" order.
    Recorded,
}

/// The topics and choices of a replay.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    pub image_topic: String,
    /// std_msgs/String orders, as `omniservo ros` takes them.
    pub command_topic: String,
    pub odom_topic: String,
    pub target: TargetSource,
    /// Images stamped earlier are skipped, seconds.
    pub start_stamp: Option<f64>,
}

/// What the node did with one image (or one order).
#[derive(Debug, Clone)]
pub struct ReplayRow {
    pub stamp: f64,
    pub command: Option<Velocity>,
    pub status: Status,
    /// The run's period behind the row (none for an image before the target, or a resend).
    pub period: Option<Period>,
}

/// A whole replay: its rows and whatever stopped it early.
#[derive(Debug, Clone, Default)]
pub struct Replay {
    pub rows: Vec<ReplayRow>,
    /// The bag's odometry (REP 103) in our target frame: (stamp, pose).
    pub odometry: Vec<(f64, Pose2)>,
    /// Images decoded and given to the node.
    pub images: usize,
    /// The fault that ended the replay before the bag's end; the rows before it are kept.
    pub error: Option<BagError>,
}

/// Feeds the bag through `node`; see the module documentation.
pub fn replay(bag_path: &Path, mut node: ServoNode, opt: &ReplayOptions) -> Replay {
    let mut out = Replay::default();
    let mut skip = None;
    match &opt.target {
        TargetSource::Image(img) => node.set_target(img.clone()),
        TargetSource::Stamp(t) => match find_target(bag_path, opt, *t, node.image_size()) {
            Ok(img) => {
                node.set_target(img);
                skip = Some(*t);
            }
            Err(e) => {
                out.error = Some(e);
                return out;
            }
        },
        TargetSource::Recorded => {}
    }
    let mut run = Run {
        bag: bag_path.to_path_buf(),
        opt,
        node,
        skip_stamp: skip,
        last_stamp: None,
        topics: BTreeMap::new(),
        out,
    };
    let mut fault = None;
    let visited = bag::visit(bag_path, &mut |m| match run.message(m) {
        Ok(()) => ControlFlow::Continue(()),
        Err(e) => {
            fault = Some(e);
            ControlFlow::Break(())
        }
    });
    let mut out = run.finish(fault.or(visited.err()));
    if let TargetSource::Stamp(t) = opt.target {
        out.odometry = relative_to(&out.odometry, t);
    }
    out
}

/// The state of one pass over the bag.
struct Run<'a> {
    bag: PathBuf,
    opt: &'a ReplayOptions,
    node: ServoNode,
    skip_stamp: Option<f64>,
    last_stamp: Option<f64>,
    /// Every topic seen: (type, messages).
    topics: BTreeMap<String, (String, usize)>,
    out: Replay,
}

impl Run<'_> {
    fn message(&mut self, m: BagMessage<'_>) -> Result<(), BagError> {
        let kind = bag::normalize_type(m.type_name);
        // The tally of topics: a string allocated once per topic, not per message.
        let index = match self.topics.get_mut(m.topic) {
            Some(seen) => {
                seen.1 += 1;
                seen.1
            }
            None => {
                let first = (kind.to_string(), 1);
                self.topics.insert(m.topic.to_string(), first);
                1
            }
        };
        if m.topic == self.opt.image_topic {
            let size = self.node.image_size();
            let (img, stamp) = decode_image(&self.bag, m.topic, size, &kind, m.data, index)?;
            self.image(img, stamp)
        } else if m.topic == TARGET_TOPIC && matches!(self.opt.target, TargetSource::Recorded) {
            let size = self.node.image_size();
            let (img, _) = decode_image(&self.bag, m.topic, size, &kind, m.data, index)?;
            self.node.set_target(img);
            Ok(())
        } else if m.topic == self.opt.command_topic && kind == "std_msgs/msg/String" {
            let order: String = bag::decode(m.data).map_err(|e| self.bad(m.topic, index, &e))?;
            self.order(order.trim());
            Ok(())
        } else if m.topic == self.opt.odom_topic && kind == "nav_msgs/msg/Odometry" {
            let o: Odometry = bag::decode(m.data).map_err(|e| self.bad(m.topic, index, &e))?;
            let pose = from_rep103(&o.pose.pose);
            self.out.odometry.push((o.header.stamp.seconds(), pose));
            Ok(())
        } else {
            Ok(())
        }
    }

    fn image(&mut self, img: GrayImage, stamp: f64) -> Result<(), BagError> {
        if self.skip_stamp.is_some_and(|t| same_stamp(t, stamp))
            || self.opt.start_stamp.is_some_and(|s| stamp < s)
        {
            return Ok(());
        }
        self.out.images += 1;
        // A gap in the bag's stamps, as the live node's watchdog would have seen it.
        for period in self.node.watchdog(stamp) {
            self.push(period.stamp, period.command, Some(period));
        }
        self.last_stamp = Some(stamp);
        let command = self.node.on_image(&img, stamp);
        let period = self.node.take_period();
        self.push(stamp, command, period);
        Ok(())
    }

    fn order(&mut self, order: &str) {
        match order {
            "teach" if matches!(self.opt.target, TargetSource::Recorded) => self.node.teach(),
            "stop" => {
                let stamp = self.last_stamp.unwrap_or(0.0);
                let command = self.node.stop(stamp, "stop requested");
                let period = self.node.take_period();
                if command.is_some() {
                    self.push(stamp, command, period);
                }
            }
            _ => {}
        }
    }

    fn push(&mut self, stamp: f64, command: Option<Velocity>, period: Option<Period>) {
        self.out.rows.push(ReplayRow {
            stamp,
            command,
            status: self.node.status().clone(),
            period,
        });
    }

    fn bad(&self, topic: &str, index: usize, reason: &str) -> BagError {
        bad(&self.bag, topic, index, reason)
    }

    /// The replay, with the fault that ended it, or the reason the bag gave the node nothing.
    fn finish(mut self, fault: Option<BagError>) -> Replay {
        self.out.error = fault.or_else(|| self.nothing_to_replay());
        self.out
    }

    fn nothing_to_replay(&self) -> Option<BagError> {
        let topic = &self.opt.image_topic;
        let error = |reason: String| {
            Some(BagError::Topic {
                bag: self.bag.clone(),
                topic: topic.clone(),
                reason,
            })
        };
        let declared = || bag::declared_topics(&self.bag).unwrap_or_default();
        match self.topics.get(topic) {
            None if declared().iter().any(|(t, _)| t == topic) => {
                error("no messages: the bag declares the topic but holds none of it".into())
            }
            None => error(format!("not in the bag (topics: {})", self.listing())),
            Some(_) if self.out.images == 0 => error("no image to replay".into()),
            Some(_) if self.out.rows.iter().all(|r| r.command.is_none()) => {
                error(match self.node.phase() {
                    Phase::WaitingForTarget => {
                        "no target: the bag holds none (give --target FILE or --target-stamp T)"
                            .into()
                    }
                    phase => format!("no command from any image (the node stayed in {phase:?})"),
                })
            }
            Some(_) => None,
        }
    }

    fn listing(&self) -> String {
        listing(&self.topics)
    }
}

/// The topics a pass saw, with their types and counts, for an error.
pub(crate) fn listing(topics: &BTreeMap<String, (String, usize)>) -> String {
    if topics.is_empty() {
        return "none".into();
    }
    topics
        .iter()
        .map(|(t, (kind, n))| format!("{t} [{kind}, {n}]"))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn bad(bag: &Path, topic: &str, index: usize, reason: &str) -> BagError {
    BagError::Topic {
        bag: bag.to_path_buf(),
        topic: topic.to_string(),
        reason: format!("message {index}: {reason}"),
    }
}

/// The picture and stamp of an image message of either type, checked against the camera.
pub(crate) fn decode_image(
    bag: &Path,
    topic: &str,
    size: (u32, u32),
    kind: &str,
    data: &[u8],
    index: usize,
) -> Result<(GrayImage, f64), BagError> {
    let (img, stamp) = match kind {
        IMAGE => {
            let msg: Image = bag::decode(data).map_err(|e| bad(bag, topic, index, &e))?;
            (to_gray(&msg), msg.header.stamp.seconds())
        }
        COMPRESSED => {
            let msg: CompressedImage = bag::decode(data).map_err(|e| bad(bag, topic, index, &e))?;
            (compressed_to_gray(&msg), msg.header.stamp.seconds())
        }
        other => {
            return Err(BagError::Topic {
                bag: bag.to_path_buf(),
                topic: topic.to_string(),
                reason: format!("type {other}, not {IMAGE} or {COMPRESSED}"),
            })
        }
    };
    let img = img
        .and_then(|g| check_size(g, size))
        .map_err(|e| bad(bag, topic, index, &format!("stamp {stamp} s: {e}")))?;
    Ok((img, stamp))
}

/// Stamps are nanoseconds in the bag: equal to a microsecond is the same instant.
fn same_stamp(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-6
}

fn check_size(img: GrayImage, want: (u32, u32)) -> Result<GrayImage, ImageError> {
    if img.dimensions() != want {
        return Err(ImageError::Dimensions {
            got: img.dimensions(),
            want,
        });
    }
    Ok(img)
}

/// The image stamped `t` on the image topic (a first pass over the bag).
fn find_target(
    bag_path: &Path,
    opt: &ReplayOptions,
    t: f64,
    size: (u32, u32),
) -> Result<GrayImage, BagError> {
    let mut found = None;
    let mut range: Option<(f64, f64)> = None;
    let mut fault = None;
    let mut index = 0;
    let visited = bag::visit(bag_path, &mut |m| {
        if m.topic != opt.image_topic {
            return ControlFlow::Continue(());
        }
        index += 1;
        let kind = bag::normalize_type(m.type_name);
        match decode_image(bag_path, m.topic, size, &kind, m.data, index) {
            Ok((img, stamp)) => {
                range = Some(range.map_or((stamp, stamp), |(a, b)| (a.min(stamp), b.max(stamp))));
                if same_stamp(stamp, t) {
                    found = Some(img);
                    return ControlFlow::Break(());
                }
                ControlFlow::Continue(())
            }
            Err(e) => {
                fault = Some(e);
                ControlFlow::Break(())
            }
        }
    });
    if let Some(e) = fault.or(visited.err()) {
        return Err(e);
    }
    found.ok_or_else(|| BagError::Topic {
        bag: bag_path.to_path_buf(),
        topic: opt.image_topic.clone(),
        reason: match range {
            Some((a, b)) => {
                format!("no image stamped {t} s for the target (images from {a} to {b} s)")
            }
            None => format!("no image stamped {t} s for the target: the topic has no image"),
        },
    })
}

/// Odometry re-expressed in the frame of the odometry pose nearest the target's stamp.
fn relative_to(odometry: &[(f64, Pose2)], t: f64) -> Vec<(f64, Pose2)> {
    let Some(&(_, target)) = odometry
        .iter()
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
    else {
        return Vec::new();
    };
    odometry
        .iter()
        .map(|&(s, p)| {
            let local = target.to_local(&p.position());
            (
                s,
                Pose2 {
                    x: local.x,
                    y: local.y,
                    phi: p.phi - target.phi,
                },
            )
        })
        .collect()
}
