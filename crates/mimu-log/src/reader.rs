//! The host reader: recovers every complete, intact record of a log, even a truncated or
//! corrupted one, and reports what it could not read.
//!
//! After the header, the reader walks the file: where a record with good sync bytes, type,
//! sensor count and CRC starts, it takes it and jumps a record length; anywhere else it marks
//! the byte damaged and moves on by one byte. So a record survives any damage outside its own
//! bytes (lost bytes, inserted bytes, overwritten bytes), and a damaged record is never taken
//! (CRC-32, see [`crate::crc`]). Missing sequence numbers between consecutive good records are
//! reported as gaps.

use std::path::{Path, PathBuf};

use crate::header::{Header, HeaderError};
use crate::output::OutputRecord;
use crate::record::{SensorSample, check_record, decode_record};

/// A header extension, owned.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OwnedExtension {
    /// Extension type.
    pub kind: u16,
    /// Payload.
    pub payload: Vec<u8>,
}

/// One recovered record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Record {
    /// Sequence number.
    pub sequence: u32,
    /// Time stamp in microseconds since start of acquisition.
    pub timestamp_us: u64,
    /// One sample per sensor (header's sensor count).
    pub sensors: Vec<SensorSample>,
    /// Byte offset of the record in the file.
    pub offset: u64,
}

/// Missing sequence numbers between two good records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gap {
    /// First missing sequence number.
    pub first_missing: u32,
    /// How many are missing.
    pub missing: u32,
    /// Byte offset of the record after the gap.
    pub offset: u64,
}

/// Why bytes are damaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DamageKind {
    /// Bytes that are not part of any intact record (bad CRC, lost sync, garbage).
    Corrupt,
    /// The file ends inside a record.
    Truncated,
}

/// A run of bytes that hold no intact record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Damage {
    /// Byte offset of the first damaged byte.
    pub offset: u64,
    /// Number of damaged bytes.
    pub len: u64,
    /// Why.
    pub kind: DamageKind,
}

/// The sequence number did not go forward (a restart of the logger, or a duplicate).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SequenceBreak {
    /// Sequence number of the previous good record.
    pub previous: u32,
    /// Sequence number of this record.
    pub sequence: u32,
    /// Byte offset of this record.
    pub offset: u64,
}

/// Everything read from a log.
#[derive(Debug, Clone, PartialEq)]
pub struct Log {
    /// The header.
    pub header: Header,
    /// Header length in bytes (where the records start).
    pub header_len: usize,
    /// The header's extensions.
    pub extensions: Vec<OwnedExtension>,
    /// Every intact frame record, in file order.
    pub records: Vec<Record>,
    /// Every intact fused-output record (type 2, format 1.1), in file order.
    pub outputs: Vec<OutputRecord>,
    /// Missing sequence numbers between consecutive records.
    pub gaps: Vec<Gap>,
    /// Damaged byte runs.
    pub damaged: Vec<Damage>,
    /// Records whose sequence number did not go forward.
    pub sequence_breaks: Vec<SequenceBreak>,
    /// Length of the file in bytes.
    pub file_len: u64,
}

impl Log {
    /// True if nothing is missing, damaged or out of order.
    pub fn is_clean(&self) -> bool {
        self.gaps.is_empty() && self.damaged.is_empty() && self.sequence_breaks.is_empty()
    }
    /// Total number of missing sequence numbers.
    pub fn missing_records(&self) -> u64 {
        self.gaps.iter().map(|g| g.missing as u64).sum()
    }
    /// Total number of damaged bytes.
    pub fn damaged_bytes(&self) -> u64 {
        self.damaged.iter().map(|d| d.len).sum()
    }
}

/// Why a log could not be read at all.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The header is unreadable, so the records cannot be interpreted.
    #[error("{path}: {source}")]
    Header {
        /// The file.
        path: PathBuf,
        /// What is wrong (with its offset).
        source: HeaderError,
    },
}

/// Reads a log file. See [`read_bytes`].
pub fn read_file(path: impl AsRef<Path>) -> Result<Log, ReadError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.into(),
        source,
    })?;
    read_bytes(&bytes).map_err(|source| ReadError::Header {
        path: path.into(),
        source,
    })
}

/// Reads a log from memory: the header must be intact; every intact record after it is
/// recovered and all damage is reported.
///
/// # Examples
/// ```
/// use mimu_log::{read_bytes, DamageKind, Header, LogWriter, SensorSample};
/// let header = Header::new(1, 200_000, 2000, 4, 1, b"doc");
/// let mut w = LogWriter::new(Vec::new(), &header, &[]).unwrap();
/// for seq in [0, 1, 2, 5] {
///     w.write_record(seq, 5_000 * seq as u64, &[SensorSample::default()]).unwrap();
/// }
/// let mut bytes = w.into_inner();
/// bytes[64 + 36 + 10] ^= 0x01; // flip one bit inside record 1
/// bytes.truncate(bytes.len() - 3); // and cut the last record short
/// let log = read_bytes(&bytes).unwrap();
/// let seqs: Vec<u32> = log.records.iter().map(|r| r.sequence).collect();
/// assert_eq!(seqs, [0, 2]);
/// assert_eq!((log.gaps[0].first_missing, log.gaps[0].missing), (1, 1));
/// assert_eq!(log.damaged[0].offset, 64 + 36);
/// assert_eq!(log.damaged[1].kind, DamageKind::Truncated);
/// ```
pub fn read_bytes(bytes: &[u8]) -> Result<Log, HeaderError> {
    let (header, header_len) = Header::decode(bytes)?;
    let extensions = Header::extensions(&bytes[..header_len])
        .map(|e| OwnedExtension {
            kind: e.kind,
            payload: e.payload.to_vec(),
        })
        .collect();
    let n = header.sensor_count as usize;
    let rec_len = header.record_len();
    let mut records = Vec::with_capacity((bytes.len() - header_len) / rec_len);
    let mut outputs = Vec::new();
    let mut damaged = Vec::new();
    let mut damage_start: Option<usize> = None;
    let mut pos = header_len;
    let close = |start: &mut Option<usize>, end: usize, damaged: &mut Vec<Damage>| {
        if let Some(s) = start.take() {
            damaged.push(Damage {
                offset: s as u64,
                len: (end - s) as u64,
                kind: DamageKind::Corrupt,
            });
        }
    };
    while pos + rec_len <= bytes.len() {
        if let Ok(o) = OutputRecord::decode(&bytes[pos..], n) {
            close(&mut damage_start, pos, &mut damaged);
            outputs.push(o);
            pos += rec_len;
        } else if check_record(&bytes[pos..], n).is_ok() {
            close(&mut damage_start, pos, &mut damaged);
            let mut sensors = vec![SensorSample::default(); n];
            // check_record passed, so decoding cannot fail.
            if let Ok((sequence, timestamp_us)) = decode_record(&bytes[pos..], &mut sensors) {
                records.push(Record {
                    sequence,
                    timestamp_us,
                    sensors,
                    offset: pos as u64,
                });
            }
            pos += rec_len;
        } else {
            damage_start.get_or_insert(pos);
            pos += 1;
        }
    }
    if pos < bytes.len() {
        // The tail is shorter than a record. Bytes already found bad belong to the same run.
        let start = damage_start.take().unwrap_or(pos);
        damaged.push(Damage {
            offset: start as u64,
            len: (bytes.len() - start) as u64,
            kind: DamageKind::Truncated,
        });
    } else {
        close(&mut damage_start, pos, &mut damaged);
    }
    let mut gaps = Vec::new();
    let mut sequence_breaks = Vec::new();
    for w in records.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let step = b.sequence.wrapping_sub(a.sequence);
        if step == 1 {
            continue;
        }
        // A forward step of less than half the sequence space is a gap; anything else
        // (zero, backwards) is a break.
        if step != 0 && step < 1 << 31 {
            gaps.push(Gap {
                first_missing: a.sequence.wrapping_add(1),
                missing: step - 1,
                offset: b.offset,
            });
        } else {
            sequence_breaks.push(SequenceBreak {
                previous: a.sequence,
                sequence: b.sequence,
                offset: b.offset,
            });
        }
    }
    Ok(Log {
        header,
        header_len,
        extensions,
        records,
        outputs,
        gaps,
        damaged,
        sequence_breaks,
        file_len: bytes.len() as u64,
    })
}
