//! `omniservo ros --record OUT.mcap`: what the servo node received and sent, as an MCAP bag
//! with rosbag2's conventions (profile `ros2`, `ros2msg` schemas, CDR, each channel's QoS in
//! its `offered_qos_profiles`), which `ros2 bag`, Foxglove and rosbags open, and which
//! `omniservo replay` feeds back to the same commands.

use super::{encode, schema};
use crate::msgs::{Header, Image, Odometry, Time, Twist};
use mcap::records::MessageHeader;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// The topic the target image is recorded on, so that a recorded run replays on its own.
pub const TARGET_TOPIC: &str = "/omniservo/target";

/// The node's topics, recorded under their own names.
#[derive(Debug, Clone)]
pub struct RecordTopics {
    pub image: String,
    pub cmd_vel: String,
    pub status: String,
    pub command: String,
    pub odom: String,
}

/// How many messages went to each kind of channel.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct RecordCounts {
    pub images: usize,
    pub commands: usize,
    pub status: usize,
    pub odometry: usize,
    pub orders: usize,
}

/// An open recording; see the module documentation.
pub struct Recorder {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    channels: Channels,
    sequence: u32,
    image_every: usize,
    images_seen: usize,
    counts: RecordCounts,
    /// The first write error: recording stops, the node goes on, the error is reported.
    failed: Option<String>,
}

struct Channels {
    image: u16,
    target: u16,
    cmd_vel: u16,
    status: u16,
    command: u16,
    odom: u16,
}

impl Recorder {
    /// A new bag at `path` (replaced if it exists); every `image_every`-th image is kept.
    pub fn create(path: &Path, topics: &RecordTopics, image_every: usize) -> Result<Self, String> {
        let file =
            File::create(path).map_err(|e| format!("cannot create '{}': {e}", path.display()))?;
        let options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("omniservo ", env!("CARGO_PKG_VERSION")));
        let mut writer = options
            .create(BufWriter::new(file))
            .map_err(|e| e.to_string())?;
        let mut add = |topic: &str, kind: &str, reliable: bool, depth: u32| {
            let definition = schema::of(kind).expect("a type the recorder knows");
            let schema = writer.add_schema(kind, "ros2msg", definition.as_bytes())?;
            let mut meta = BTreeMap::new();
            meta.insert(
                "offered_qos_profiles".to_string(),
                schema::qos_yaml(reliable, depth),
            );
            writer.add_channel(schema, topic, "cdr", &meta)
        };
        let channels = (|| -> mcap::McapResult<Channels> {
            Ok(Channels {
                image: add(&topics.image, "sensor_msgs/msg/Image", false, 2)?,
                target: add(TARGET_TOPIC, "sensor_msgs/msg/Image", true, 1)?,
                cmd_vel: add(&topics.cmd_vel, "geometry_msgs/msg/Twist", true, 10)?,
                status: add(&topics.status, "std_msgs/msg/String", true, 10)?,
                command: add(&topics.command, "std_msgs/msg/String", true, 10)?,
                odom: add(&topics.odom, "nav_msgs/msg/Odometry", true, 10)?,
            })
        })()
        .map_err(|e| e.to_string())?;
        Ok(Self {
            path: path.to_path_buf(),
            writer,
            channels,
            sequence: 0,
            image_every: image_every.max(1),
            images_seen: 0,
            counts: RecordCounts::default(),
            failed: None,
        })
    }

    /// An image the node took off its topic (every `image_every`-th is written).
    pub fn image(&mut self, msg: &Image) {
        self.images_seen += 1;
        if (self.images_seen - 1).is_multiple_of(self.image_every) {
            let ch = self.channels.image;
            self.write(ch, msg.header.stamp, &encode(msg));
            self.counts.images += 1;
        }
    }

    /// The target image the node servos to.
    pub fn target(&mut self, img: &image::GrayImage) {
        let msg = crate::convert::from_gray(img, Header::default());
        let ch = self.channels.target;
        self.write(ch, now(), &encode(&msg));
    }

    pub fn command(&mut self, twist: &Twist) {
        let ch = self.channels.cmd_vel;
        self.write(ch, now(), &encode(twist));
        self.counts.commands += 1;
    }

    pub fn status(&mut self, text: &str) {
        let ch = self.channels.status;
        self.write(ch, now(), &encode(&text.to_string()));
        self.counts.status += 1;
    }

    /// An order received on the command topic ("teach", "stop").
    pub fn order(&mut self, text: &str) {
        let ch = self.channels.command;
        self.write(ch, now(), &encode(&text.to_string()));
        self.counts.orders += 1;
    }

    pub fn odometry(&mut self, msg: &Odometry) {
        let ch = self.channels.odom;
        self.write(ch, msg.header.stamp, &encode(msg));
        self.counts.odometry += 1;
    }

    fn write(&mut self, channel_id: u16, publish: Time, data: &[u8]) {
        if self.failed.is_some() {
            return;
        }
        let log_time = nanos(now());
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: nanos(publish),
        };
        self.sequence = self.sequence.wrapping_add(1);
        if let Err(e) = self.writer.write_to_known_channel(&header, data) {
            self.failed = Some(e.to_string());
        }
    }

    /// Writes the summary and closes the bag: what it holds, or the first write error.
    pub fn finish(mut self) -> Result<RecordCounts, String> {
        let closing = self.writer.finish().map(|_| ());
        let error = self
            .failed
            .take()
            .or_else(|| closing.err().map(|e| e.to_string()));
        match error {
            Some(e) => Err(format!("recording '{}': {e}", self.path.display())),
            None => Ok(self.counts),
        }
    }
}

fn now() -> Time {
    let t = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap_or_default();
    Time {
        sec: i32::try_from(t.as_secs()).unwrap_or(i32::MAX),
        nanosec: t.subsec_nanos(),
    }
}

fn nanos(t: Time) -> u64 {
    u64::try_from(t.sec).unwrap_or(0) * 1_000_000_000 + u64::from(t.nanosec)
}
