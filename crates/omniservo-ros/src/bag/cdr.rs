//! CDR as bags store it: a 4-byte encapsulation header (CDR, little or big endian), then the
//! message, aligned from after the header.

use byteorder::{BigEndian, LittleEndian};
use serde::{de::DeserializeOwned, Serialize};

/// The message in `data`, or why it cannot be read.
pub fn decode<M: DeserializeOwned>(data: &[u8]) -> Result<M, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes, shorter than a CDR header", data.len()));
    }
    let body = &data[4..];
    let read = match (data[0], data[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<M, LittleEndian>(body),
        (0x00, 0x00) => cdr_encoding::from_bytes::<M, BigEndian>(body),
        (a, b) => return Err(format!("encapsulation 0x{a:02x}{b:02x} is not plain CDR")),
    };
    read.map(|(m, _)| m).map_err(|e| e.to_string())
}

/// The message as little-endian CDR with its header, as every rmw writes it.
pub fn encode<M: Serialize>(msg: &M) -> Vec<u8> {
    let mut out = vec![0x00, 0x01, 0x00, 0x00];
    // The messages of `msgs` hold nothing CDR cannot encode.
    cdr_encoding::to_writer::<_, LittleEndian, _>(&mut out, msg).expect("CDR-encodable message");
    out
}
