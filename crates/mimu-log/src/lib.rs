//! mimu-log: the binary log format of mimu's sensor-array logger.
//!
//! A log is a versioned header (sensor count, sample rate, full-scale ranges, board id,
//! extensions, CRC) followed by fixed-size records, one per acquisition frame (sequence number,
//! time stamp, per sensor six int16 values, temperature and status, CRC). The full
//! specification is `docs/log-format.md` in the repository.
//!
//! - [`LogWriter`], [`encode_record`], [`Header::encode`]: `no_std`, no heap; the firmware
//!   writes logs with them.
//! - [`read_file`], [`read_bytes`] (feature `std`): the host reader. It recovers every intact
//!   record of a truncated or corrupted file and reports gaps (missing sequence numbers) and
//!   damaged byte runs with their offsets.
//! - [`OutputRecord`]: the fused-output record (type 2) the board streams beside the frames.
//! - [`StreamDecoder`] (feature `std`): a live byte stream (serial, TCP) into headers and
//!   records, resynchronising on the next header or record after lost or damaged bytes.
//! - [`sd`] (feature `sdmmc`): writes a log to a FAT file system through `embedded-sdmmc`.
//!
//! # Examples
//! ```
//! use mimu_log::{read_bytes, Header, LogWriter, SensorSample, Status};
//! let header = Header::new(4, 200_000, 2000, 4, 1, b"array-1");
//! let mut w = LogWriter::new(Vec::new(), &header, &[]).unwrap();
//! let mut s = [SensorSample::default(); 4];
//! s[2].status = Status::MISSING;
//! for seq in 0..10 {
//!     s[0].gyro = [seq as i16, 0, -1];
//!     w.write_record(seq, 5_000 * seq as u64, &s).unwrap();
//! }
//! let log = read_bytes(&w.into_inner()).unwrap();
//! assert!(log.is_clean());
//! assert_eq!(log.records.len(), 10);
//! assert_eq!(log.records[9].sensors[0].gyro, [9, 0, -1]);
//! assert_eq!(log.header.gyro_dps_per_lsb(), 1.0 / 16.4);
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod crc;
pub mod header;
pub mod output;
#[cfg(feature = "std")]
pub mod reader;
pub mod record;
#[cfg(feature = "sdmmc")]
pub mod sd;
#[cfg(feature = "std")]
pub mod stream;
pub mod writer;

pub use header::{
    EXTENSION_NOTE, Extension, FLAG_NO_ACCEL, Header, HeaderError, MAX_SENSORS, accel_lsb_per_g,
    gyro_lsb_per_dps,
};
pub use output::{OutputRecord, RECORD_OUTPUT, check_output};
#[cfg(feature = "std")]
pub use reader::{
    Damage, DamageKind, Gap, Log, OwnedExtension, ReadError, Record, SequenceBreak, read_bytes,
    read_file,
};
pub use record::{
    Frame, MAX_RECORD_LEN, RecordError, SensorSample, Status, check_record, decode_record,
    encode_record, record_len,
};
#[cfg(feature = "std")]
pub use stream::{StreamDecoder, StreamItem};
pub use writer::{BufferFull, LogWriter, Sink, SliceSink, WriteError};
