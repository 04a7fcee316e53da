//! ROS 2 bags, read and written without ROS: rosbag2's two storages, MCAP and SQLite (`.db3`),
//! as files or as a rosbag2 folder, every message handed over in log-time order with its
//! topic and type. A fault in a bag (truncated, corrupt, a wrong type) is an error naming the
//! bag and the record; what was read before it has been handed over already.

mod cdr;
mod db3;
mod mcap_file;
pub mod record;
pub mod schema;

pub use cdr::{decode, encode};
pub use record::{RecordTopics, Recorder};

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// One message of a bag, borrowed while it is visited.
#[derive(Debug, Clone, Copy)]
pub struct BagMessage<'a> {
    pub topic: &'a str,
    /// The ROS 2 type, as `package/msg/Type`.
    pub type_name: &'a str,
    /// When the recorder received it, nanoseconds (rosbag2's `timestamp`, MCAP's `log_time`).
    pub log_time_ns: u64,
    /// CDR bytes with their 4-byte encapsulation header.
    pub data: &'a [u8],
}

/// What is wrong with a bag, naming it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BagError {
    #[error("bag '{bag}': {reason}")]
    Open { bag: PathBuf, reason: String },
    /// A record that cannot be read: the bag is truncated or corrupt there.
    #[error("bag '{bag}': after {read} messages: {reason}")]
    Record {
        bag: PathBuf,
        read: usize,
        reason: String,
    },
    /// A topic's content is not what it must be.
    #[error("bag '{bag}': topic {topic}: {reason}")]
    Topic {
        bag: PathBuf,
        topic: String,
        reason: String,
    },
}

/// The storage files of a bag: the file itself, or a rosbag2 folder's `.mcap` / `.db3` files
/// in split order (`name_0`, `name_1`, … by their number, not as text).
pub fn storage_files(bag: &Path) -> Result<Vec<PathBuf>, BagError> {
    let open = |reason: String| BagError::Open {
        bag: bag.to_path_buf(),
        reason,
    };
    if !bag.is_dir() {
        if !bag.exists() {
            return Err(open("no such file or folder".into()));
        }
        return Ok(vec![bag.to_path_buf()]);
    }
    if let Some(mode) = compression_mode(bag) {
        return Err(open(format!(
            "compressed by rosbag2 per {mode} (metadata.yaml): `ros2 bag decompress` it first"
        )));
    }
    let entries = std::fs::read_dir(bag).map_err(|e| open(e.to_string()))?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| storage_kind(p).is_some())
        .collect();
    if files.is_empty() {
        return Err(open("a folder without .mcap or .db3 files".into()));
    }
    files.sort_by_key(|p| split_index(p));
    Ok(files)
}

/// rosbag2's whole-file or per-message compression, from the folder's metadata.yaml (a line
/// scan: the key is flat and unique there). MCAP's own chunk compression is not this.
fn compression_mode(bag: &Path) -> Option<String> {
    let text = std::fs::read_to_string(bag.join("metadata.yaml")).ok()?;
    text.lines().find_map(|l| {
        let mode = l.trim().strip_prefix("compression_mode:")?.trim();
        let mode = mode.trim_matches(|c| c == '"' || c == '\'');
        matches!(mode.to_ascii_lowercase().as_str(), "file" | "message")
            .then(|| mode.to_lowercase())
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Storage {
    Mcap,
    Sqlite,
}

fn storage_kind(path: &Path) -> Option<Storage> {
    match path.extension()?.to_str()? {
        "mcap" => Some(Storage::Mcap),
        "db3" => Some(Storage::Sqlite),
        _ => None,
    }
}

/// rosbag2 numbers the files of a split bag `<name>_<k>.<ext>`.
fn split_index(path: &Path) -> (u64, PathBuf) {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let k = stem
        .rsplit_once('_')
        .and_then(|(_, k)| k.parse().ok())
        .unwrap_or(0);
    (k, path.to_path_buf())
}

/// Visits every message of the bag in order (file by file, each in log-time order) until the
/// visitor breaks or a record fails. The count of messages visited is returned.
pub fn visit(
    bag: &Path,
    visitor: &mut dyn FnMut(BagMessage<'_>) -> ControlFlow<()>,
) -> Result<usize, BagError> {
    let mut count = 0;
    for file in storage_files(bag)? {
        let flow = match storage_kind(&file) {
            Some(Storage::Sqlite) => db3::visit(&file, &mut count, visitor)?,
            // A single file of another extension is tried as MCAP, which checks its magic.
            _ => mcap_file::visit(&file, &mut count, visitor)?,
        };
        if flow.is_break() {
            break;
        }
    }
    Ok(count)
}

/// `sensor_msgs/msg/Image` for `sensor_msgs/Image` too (ROS 1 style names in old bags);
/// borrowed when the name is already in that form.
pub fn normalize_type(name: &str) -> std::borrow::Cow<'_, str> {
    match name.split_once('/') {
        Some((package, kind)) if !kind.contains('/') => format!("{package}/msg/{kind}").into(),
        _ => name.into(),
    }
}

/// The topics a bag declares, with their types, messages or not (rosbag2's `topics` table,
/// the MCAP summary's channels; a truncated MCAP file declares none).
pub fn declared_topics(bag: &Path) -> Result<Vec<(String, String)>, BagError> {
    let mut out = Vec::new();
    for file in storage_files(bag)? {
        out.extend(match storage_kind(&file) {
            Some(Storage::Sqlite) => db3::declared(&file)?,
            _ => mcap_file::declared(&file)?,
        });
    }
    out.sort();
    out.dedup();
    Ok(out)
}
