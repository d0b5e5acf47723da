//! A live byte stream (a serial line, a TCP socket) of the board's output, cut into headers
//! and records.
//!
//! The board sends the header first and repeats it every second, and then every frame's
//! records (a frame record when the raw frames are enabled, and the fused-output record), each
//! with its CRC. A host that starts listening mid-stream, or loses bytes, skips bytes until a
//! record whose sync, type, sensor count and CRC check (its length follows from its sensor
//! count, byte 3; once a header was seen, the header's count must match) or a header (magic,
//! lengths and CRC): it resynchronises on the next intact record.
//!
//! CRC errors are counted where a record was due: the first byte after an intact header or
//! record carries the sync bytes, type and sensor count but the record fails its CRC (noise on
//! the line). Bytes skipped while resynchronising are counted apart.
use crate::header::{Header, MAGIC, MAX_SENSORS};
use crate::output::OutputRecord;
use crate::record::{SYNC, check_record, record_len};

/// What [`StreamDecoder::next_item`] found.
#[derive(Debug, Clone, PartialEq)]
pub enum StreamItem {
    /// The first header of the stream (its bytes, to start a log with). Repeats of the same
    /// header are skipped; a header that differs (the board restarted with other settings) is
    /// returned again.
    Header {
        /// The decoded header.
        header: Header,
        /// Its bytes, extensions and CRC included.
        bytes: Vec<u8>,
    },
    /// A frame record (type 1), checked.
    Frame {
        /// Its sequence number.
        sequence: u32,
        /// The record's bytes.
        bytes: Vec<u8>,
    },
    /// A fused-output record (type 2), checked.
    Output {
        /// The decoded record.
        record: OutputRecord,
        /// The record's bytes.
        bytes: Vec<u8>,
    },
}

/// Cuts a byte stream into [`StreamItem`]s; feed it with [`Self::push`].
#[derive(Debug, Default)]
pub struct StreamDecoder {
    buf: Vec<u8>,
    start: usize,
    header: Option<(Header, Vec<u8>)>,
    in_sync: bool,
    crc_errors: u64,
    skipped_bytes: u64,
}

impl StreamDecoder {
    /// A decoder that has seen nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start * 2 >= self.buf.len() {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// The current header, once one was seen.
    pub fn header(&self) -> Option<&Header> {
        self.header.as_ref().map(|(h, _)| h)
    }

    /// Records that failed their CRC where a record was due.
    pub fn crc_errors(&self) -> u64 {
        self.crc_errors
    }

    /// Bytes skipped: before the first header, and while resynchronising.
    pub fn skipped_bytes(&self) -> u64 {
        self.skipped_bytes
    }

    /// Bytes received and not yet consumed.
    pub fn pending(&self) -> usize {
        self.buf.len() - self.start
    }

    fn skip(&mut self, n: usize) {
        self.start += n;
        self.skipped_bytes += n as u64;
    }

    /// The next header or record, or `None` until more bytes arrive. Records that come before
    /// the first header are returned too (their sensor count is in their byte 3), so a
    /// recorder can keep them and write them after the header.
    pub fn next_item(&mut self) -> Option<StreamItem> {
        loop {
            let rest = &self.buf[self.start..];
            if rest.len() < MAGIC.len() && MAGIC.starts_with(rest) && !rest.is_empty() {
                return None;
            }
            if rest.starts_with(&MAGIC) {
                match self.try_header()? {
                    Some(item) => return Some(item),
                    None => continue,
                }
            }
            if rest.len() < 4 {
                return None;
            }
            let n = match self.header.as_ref() {
                Some((h, _)) => h.sensor_count as usize,
                None if rest[0..2] == SYNC => rest[3] as usize,
                None => {
                    self.skip(1);
                    continue;
                }
            };
            if !(1..=MAX_SENSORS).contains(&n) {
                self.skip(1);
                continue;
            }
            let len = record_len(n);
            if rest.len() < len {
                return None;
            }
            match decode_item(&rest[..len], n) {
                Some(item) => {
                    self.start += len;
                    self.in_sync = true;
                    return Some(item);
                }
                None => {
                    let b = &rest[..len];
                    let due = b[0..2] == SYNC && matches!(b[2], 1 | 2) && b[3] as usize == n;
                    if self.in_sync && due {
                        self.crc_errors += 1;
                    }
                    self.in_sync = false;
                    self.skip(1);
                }
            }
        }
    }

    /// At the magic: `Some(Some(item))` for a new header, `Some(None)` when bytes were
    /// consumed (a repeat) or skipped (not a header after all), `None` when more bytes are
    /// needed.
    fn try_header(&mut self) -> Option<Option<StreamItem>> {
        let rest = &self.buf[self.start..];
        if rest.len() < 12 {
            return None;
        }
        let header_len = u16::from_le_bytes([rest[10], rest[11]]) as usize;
        if rest.len() < header_len.max(64) {
            return None;
        }
        match Header::decode(rest) {
            Ok((header, len)) => {
                let bytes = rest[..len].to_vec();
                self.start += len;
                self.in_sync = true;
                if self.header.as_ref().is_some_and(|(_, b)| *b == bytes) {
                    return Some(None);
                }
                self.header = Some((header, bytes.clone()));
                Some(Some(StreamItem::Header { header, bytes }))
            }
            Err(_) => {
                self.skip(1);
                self.in_sync = false;
                Some(None)
            }
        }
    }
}

/// The record of `n` sensors in `b` (exactly one record length), if intact.
fn decode_item(b: &[u8], n: usize) -> Option<StreamItem> {
    if let Ok(record) = OutputRecord::decode(b, n) {
        return Some(StreamItem::Output {
            record,
            bytes: b.to_vec(),
        });
    }
    check_record(b, n).ok()?;
    Some(StreamItem::Frame {
        sequence: u32::from_le_bytes([b[4], b[5], b[6], b[7]]),
        bytes: b.to_vec(),
    })
}
