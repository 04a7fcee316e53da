//! rosbag2's SQLite storage (`.db3`), read directly: the `topics` and `messages` tables,
//! which every metadata version from Foxy's to today's shares, messages by timestamp.

use super::{BagError, BagMessage};
use rusqlite::{Connection, OpenFlags};
use std::collections::HashMap;
use std::ops::ControlFlow;
use std::path::Path;

struct TopicRow {
    name: String,
    type_name: String,
    format: String,
}

pub(super) fn visit(
    file: &Path,
    count: &mut usize,
    visitor: &mut dyn FnMut(BagMessage<'_>) -> ControlFlow<()>,
) -> Result<ControlFlow<()>, BagError> {
    let open = |reason: String| BagError::Open {
        bag: file.to_path_buf(),
        reason,
    };
    let db = Connection::open_with_flags(file, OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(|e| open(e.to_string()))?;
    let topics =
        topics(&db).map_err(|e| open(format!("cannot read it as a rosbag2 SQLite file: {e}")))?;
    let record = |read: usize, e: rusqlite::Error| BagError::Record {
        bag: file.to_path_buf(),
        read,
        reason: e.to_string(),
    };
    let mut stmt = db
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .map_err(|e| record(*count, e))?;
    let mut rows = stmt.query([]).map_err(|e| record(*count, e))?;
    while let Some(row) = rows.next().map_err(|e| record(*count, e))? {
        let topic_id: i64 = row.get(0).map_err(|e| record(*count, e))?;
        let stamp: i64 = row.get(1).map_err(|e| record(*count, e))?;
        let data = row
            .get_ref(2)
            .and_then(|v| v.as_blob().map_err(Into::into))
            .map_err(|e| record(*count, e))?;
        let Some(topic) = topics.get(&topic_id) else {
            return Err(BagError::Record {
                bag: file.to_path_buf(),
                read: *count,
                reason: format!("a message of topic id {topic_id}, which the bag does not list"),
            });
        };
        if topic.format != "cdr" {
            return Err(BagError::Topic {
                bag: file.to_path_buf(),
                topic: topic.name.clone(),
                reason: format!("serialization format '{}', not CDR", topic.format),
            });
        }
        *count += 1;
        let flow = visitor(BagMessage {
            topic: &topic.name,
            type_name: &topic.type_name,
            log_time_ns: u64::try_from(stamp).unwrap_or(0),
            data,
        });
        if flow.is_break() {
            return Ok(flow);
        }
    }
    Ok(ControlFlow::Continue(()))
}

fn topics(db: &Connection) -> rusqlite::Result<HashMap<i64, TopicRow>> {
    let mut stmt = db.prepare("SELECT id, name, type, serialization_format FROM topics")?;
    let rows = stmt.query_map([], |r| {
        Ok((
            r.get(0)?,
            TopicRow {
                name: r.get(1)?,
                type_name: r.get(2)?,
                format: r.get(3)?,
            },
        ))
    })?;
    rows.collect()
}

pub(super) fn declared(file: &Path) -> Result<Vec<(String, String)>, BagError> {
    let open = |e: rusqlite::Error| BagError::Open {
        bag: file.to_path_buf(),
        reason: format!("cannot read it as a rosbag2 SQLite file: {e}"),
    };
    let db = Connection::open_with_flags(file, OpenFlags::SQLITE_OPEN_READ_ONLY).map_err(open)?;
    let topics = topics(&db).map_err(open)?;
    Ok(topics
        .into_values()
        .map(|t| (t.name, super::normalize_type(&t.type_name).into_owned()))
        .collect())
}
