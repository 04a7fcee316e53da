//! MCAP storage (rosbag2's default since Iron): every message of the file through the `mcap`
//! crate's streaming reader, chunks decompressed (zstd, lz4) as it goes.

use super::{BagError, BagMessage};
use std::ops::ControlFlow;
use std::path::Path;

pub(super) fn visit(
    file: &Path,
    count: &mut usize,
    visitor: &mut dyn FnMut(BagMessage<'_>) -> ControlFlow<()>,
) -> Result<ControlFlow<()>, BagError> {
    let bytes = std::fs::read(file).map_err(|e| BagError::Open {
        bag: file.to_path_buf(),
        reason: e.to_string(),
    })?;
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| BagError::Open {
        bag: file.to_path_buf(),
        reason: format!("not an MCAP file: {e}"),
    })?;
    for message in stream {
        let m = message.map_err(|e| match e {
            mcap::McapError::BadMagic => BagError::Open {
                bag: file.to_path_buf(),
                reason: "not an MCAP file (bad magic number)".into(),
            },
            e => BagError::Record {
                bag: file.to_path_buf(),
                read: *count,
                reason: e.to_string(),
            },
        })?;
        let channel = &m.channel;
        if channel.message_encoding != "cdr" {
            return Err(BagError::Topic {
                bag: file.to_path_buf(),
                topic: channel.topic.clone(),
                reason: format!("message encoding '{}', not CDR", channel.message_encoding),
            });
        }
        let type_name = channel.schema.as_ref().map_or("", |s| s.name.as_str());
        *count += 1;
        let flow = visitor(BagMessage {
            topic: &channel.topic,
            type_name,
            log_time_ns: m.log_time,
            data: &m.data,
        });
        if flow.is_break() {
            return Ok(flow);
        }
    }
    Ok(ControlFlow::Continue(()))
}

pub(super) fn declared(file: &Path) -> Result<Vec<(String, String)>, BagError> {
    let bytes = std::fs::read(file).map_err(|e| BagError::Open {
        bag: file.to_path_buf(),
        reason: e.to_string(),
    })?;
    let summary = mcap::Summary::read(&bytes).ok().flatten();
    Ok(summary
        .map(|s| {
            s.channels
                .values()
                .map(|c| {
                    let kind = c.schema.as_ref().map_or("", |s| s.name.as_str());
                    (c.topic.clone(), super::normalize_type(kind).into_owned())
                })
                .collect()
        })
        .unwrap_or_default())
}
