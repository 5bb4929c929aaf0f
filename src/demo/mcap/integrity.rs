//! Checking an MCAP file whole before it is read: its record structure and lengths, the data and summary CRCs, and each chunk (its size, compression, CRC and the records inside it).

use super::*;

/// Checks the file's structure and checksums without decompressing its chunks: both magics,
/// every record's length within the file, and the data and summary section CRCs where the
/// writer stored them (a CRC of 0 means none was). A changed byte anywhere fails here, before any
/// message is believed. Returns the header's profile.
pub(super) fn check_integrity(path: &Path, bytes: &[u8]) -> Result<String, DemoError> {
    use ::mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let options = LinearReaderOptions::default()
        .with_emit_chunks(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_record_length_limit(bytes.len());
    let mut reader = LinearReader::new_with_options(options);
    let mut rest = bytes;
    let mut profile = String::new();
    let mut chunks = 0usize;
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| mcap_error(path, e))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode, data } => {
                if opcode == ::mcap::records::op::HEADER {
                    profile = header_profile(path, opcode, data)?;
                } else if opcode == ::mcap::records::op::CHUNK {
                    chunks += 1;
                    check_chunk(path, chunks, data)?;
                }
            }
        }
    }
    Ok(profile)
}

/// The largest chunk a demonstration may hold, uncompressed.
pub const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// Checks one chunk record whole: a size it could have, its compression known, the data
/// decompressing to that size with the chunk's CRC (where it has one), and the records inside
/// lying within it. The readers that follow then meet only chunks that hold together.
pub(super) fn check_chunk(path: &Path, index: usize, data: &[u8]) -> Result<(), DemoError> {
    let bad = |message: String| DemoError::Mcap {
        path: path.to_owned(),
        message: format!("chunk {index}: {message}"),
    };
    let record =
        ::mcap::parse_record(::mcap::records::op::CHUNK, data).map_err(|e| bad(e.to_string()))?;
    let ::mcap::records::Record::Chunk { header, data } = record else {
        return Err(bad("not a chunk record".into()));
    };
    let size = header.uncompressed_size;
    if size > MAX_CHUNK_BYTES {
        return Err(bad(format!(
            "says it holds {size} bytes, more than the {MAX_CHUNK_BYTES} a chunk may"
        )));
    }
    let plain = match header.compression.as_str() {
        "" => data.into_owned(),
        "zstd" => zstd::bulk::decompress(&data, size as usize)
            .map_err(|e| bad(format!("zstd data does not decompress: {e}")))?,
        "lz4" => {
            use std::io::Read;
            let mut out = Vec::new();
            lz4::Decoder::new(&data[..])
                .and_then(|d| d.take(size + 1).read_to_end(&mut out))
                .map_err(|e| bad(format!("lz4 data does not decompress: {e}")))?;
            out
        }
        other => return Err(bad(format!("unknown compression {other:?}"))),
    };
    if plain.len() as u64 != size {
        return Err(bad(format!(
            "holds {} bytes uncompressed, but says {size}",
            plain.len()
        )));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&plain) != header.uncompressed_crc {
        return Err(bad("CRC does not match its contents".into()));
    }
    let mut at = 0usize;
    let mut n = 0usize;
    while at < plain.len() {
        n += 1;
        let head = plain
            .get(at..at + 9)
            .ok_or_else(|| bad(format!("record {n} is cut short")))?;
        let mut len = [0u8; 8];
        len.copy_from_slice(&head[1..]);
        let len = u64::from_le_bytes(len);
        let end = (at as u64 + 9).saturating_add(len);
        if end > plain.len() as u64 {
            return Err(bad(format!(
                "record {n} says {len} bytes, past the chunk's end"
            )));
        }
        at = end as usize;
    }
    Ok(())
}

/// The profile of a header record, which must parse.
pub(super) fn header_profile(path: &Path, opcode: u8, data: &[u8]) -> Result<String, DemoError> {
    match ::mcap::parse_record(opcode, data).map_err(|e| mcap_error(path, e))? {
        ::mcap::records::Record::Header(h) => Ok(h.profile),
        other => Err(DemoError::Mcap {
            path: path.to_owned(),
            message: format!(
                "expected a header record, found opcode {:#04x}",
                other.opcode()
            ),
        }),
    }
}

pub(super) fn mcap_error(path: &Path, e: ::mcap::McapError) -> DemoError {
    DemoError::Mcap {
        path: path.to_owned(),
        message: e.to_string(),
    }
}
