//! ROS 1 bags (format 2.0, `#ROSBAG V2.0`) with `sensor_msgs/Imu` messages, one topic per IMU.
//!
//! A reader of its own (no memory map): the file is read record by record, each chunk is
//! decompressed (`none`, `bz2`, `lz4`) into one reused buffer and its messages are taken in file
//! order. The topics and their types come from the connection records of the index section (or,
//! for a bag that was never indexed, from those inside the chunks). Every length read from the
//! file is checked against what is left of it, so a damaged or truncated bag is an error naming
//! the file and the byte offset of the record, never a panic or a huge allocation.
//!
//! `sensor_msgs/Imu` (ROS 1 serialization, little-endian, no alignment): `header.seq` (u32),
//! `header.stamp` (u32 s, u32 ns), `header.frame_id` (u32 length, bytes), orientation (4 f64) and
//! its covariance (9), angular_velocity (3) and covariance (9), linear_acceleration (3) and
//! covariance (9). Time is `header.stamp` (the record's time when the stamp is zero), integer
//! ns; rad/s and m/s^2.
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Reason, Result};
use crate::per_imu::{ImuSample, SampleStream};
use crate::topics::{ROS1_IMU_TYPE, TopicCheck, TopicInfo, select};

/// The first bytes of a ROS 1 bag of format 2.0.
pub const MAGIC: &[u8] = b"#ROSBAG V2.0\n";
/// The first bytes of a ROS 1 bag of any format version.
pub const MAGIC_ANY_VERSION: &[u8] = b"#ROSBAG V";

const OP_MESSAGE: u8 = 0x02;
const OP_BAG_HEADER: u8 = 0x03;
const OP_CHUNK: u8 = 0x05;
const OP_CONNECTION: u8 = 0x07;

/// Most bytes of one record header (connection headers hold the message definition: a few KB).
const MAX_HEADER: u32 = 16 << 20;

/// One `name=value` field of a record header.
type Field<'a> = (&'a [u8], &'a [u8]);

/// The fields `name=value` of a record header.
fn fields(header: &[u8]) -> std::result::Result<Vec<Field<'_>>, String> {
    let mut out = Vec::new();
    let mut at = 0usize;
    while at < header.len() {
        let len = header
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or("a header field length runs past the header")?;
        let field = header
            .get(at + 4..)
            .and_then(|rest| rest.get(..len))
            .ok_or("a header field runs past the header")?;
        let eq = field
            .iter()
            .position(|&b| b == b'=')
            .ok_or("a header field without `=`")?;
        out.push((&field[..eq], &field[eq + 1..]));
        at += 4 + len;
    }
    Ok(out)
}

fn field<'a>(fields: &[Field<'a>], name: &str) -> Option<&'a [u8]> {
    fields
        .iter()
        .find(|(n, _)| *n == name.as_bytes())
        .map(|(_, v)| *v)
}

fn field_u32(fields: &[Field<'_>], name: &str) -> std::result::Result<u32, String> {
    let v = field(fields, name).ok_or_else(|| format!("no `{name}` field"))?;
    let b: [u8; 4] = v
        .try_into()
        .map_err(|_| format!("`{name}` is not 4 bytes"))?;
    Ok(u32::from_le_bytes(b))
}

fn field_u64(fields: &[Field<'_>], name: &str) -> std::result::Result<u64, String> {
    let v = field(fields, name).ok_or_else(|| format!("no `{name}` field"))?;
    let b: [u8; 8] = v
        .try_into()
        .map_err(|_| format!("`{name}` is not 8 bytes"))?;
    Ok(u64::from_le_bytes(b))
}

fn op(fields: &[Field<'_>]) -> std::result::Result<u8, String> {
    match field(fields, "op") {
        Some([op]) => Ok(*op),
        Some(_) => Err("`op` is not one byte".into()),
        None => Err("a record without `op`".into()),
    }
}

/// A record time (u32 s, u32 ns) as ns.
fn record_time_ns(fields: &[Field<'_>]) -> std::result::Result<i64, String> {
    let t = field_u64(fields, "time")?;
    Ok(i64::from((t & 0xffff_ffff) as u32) * 1_000_000_000 + i64::from((t >> 32) as u32))
}

/// Decodes a ROS 1 `sensor_msgs/Imu` into (stamp \[ns\], angular velocity, acceleration).
///
/// # Examples
/// ```
/// use mimu_io::ros1_bag::{decode_ros1_imu, encode_ros1_imu};
/// let bytes = encode_ros1_imu(7, 1_700_000_000, 5, "imu", [0.1, -0.2, 0.3], [0.0, 0.0, 9.81]);
/// let (t_ns, w, a) = decode_ros1_imu(&bytes).unwrap();
/// assert_eq!(t_ns, 1_700_000_000_000_000_005);
/// assert_eq!(w, [0.1, -0.2, 0.3]);
/// assert_eq!(a[2], 9.81);
/// assert!(decode_ros1_imu(&bytes[..100]).is_err());
/// ```
pub fn decode_ros1_imu(data: &[u8]) -> std::result::Result<(i64, [f64; 3], [f64; 3]), String> {
    let u32_at = |at: usize| -> std::result::Result<u32, String> {
        data.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| "message too short".to_string())
    };
    let f64_at = |at: usize| -> std::result::Result<f64, String> {
        let b: [u8; 8] = data
            .get(at..at + 8)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| "message too short".to_string())?;
        Ok(f64::from_le_bytes(b))
    };
    let sec = u32_at(4)?;
    let nsec = u32_at(8)?;
    let frame_len = u32_at(12)? as usize;
    let after_frame = 16usize
        .checked_add(frame_len)
        .filter(|&e| e <= data.len())
        .ok_or_else(|| "frame_id runs past the end".to_string())?;
    let w_at = after_frame + 13 * 8;
    let a_at = w_at + 12 * 8;
    let mut w = [0.0; 3];
    let mut a = [0.0; 3];
    for k in 0..3 {
        w[k] = f64_at(w_at + 8 * k)?;
        a[k] = f64_at(a_at + 8 * k)?;
    }
    f64_at(a_at + 12 * 8 - 8)?; // the last covariance entry: the whole message is there
    Ok((i64::from(sec) * 1_000_000_000 + i64::from(nsec), w, a))
}

/// Encodes a ROS 1 `sensor_msgs/Imu` (for tests and converters); orientation and covariances are
/// zero.
pub fn encode_ros1_imu(
    seq: u32,
    sec: u32,
    nsec: u32,
    frame_id: &str,
    w: [f64; 3],
    a: [f64; 3],
) -> Vec<u8> {
    let mut out = Vec::new();
    for v in [seq, sec, nsec, frame_id.len() as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(frame_id.as_bytes());
    let zeros = [0.0; 13];
    for v in zeros
        .iter()
        .chain(&w)
        .chain(&[0.0; 9])
        .chain(&a)
        .chain(&[0.0; 9])
    {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// A record: its header and the file offset it starts at.
struct RecordHead {
    offset: u64,
    header: Vec<u8>,
    data_len: u32,
}

/// Reads the top-level records of a bag file.
struct FileRecords {
    path: PathBuf,
    file: BufReader<File>,
    offset: u64,
    len: u64,
}

impl FileRecords {
    fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        let mut file = BufReader::with_capacity(1 << 16, file);
        let mut magic = [0u8; MAGIC.len()];
        let n = read_full(&mut file, &mut magic).map_err(|e| Error::io(path, e))?;
        if n < MAGIC.len() || magic != MAGIC {
            let reason = if magic.starts_with(MAGIC_ANY_VERSION) {
                Reason::UnknownFormat(format!(
                    "a ROS 1 bag of format `{}`; only format 2.0 is read",
                    String::from_utf8_lossy(&magic[..n]).trim()
                ))
            } else {
                Reason::UnknownFormat("not a ROS 1 bag (no `#ROSBAG V2.0` line)".into())
            };
            return Err(Error::content(path, Location::Byte(0), reason));
        }
        Ok(FileRecords {
            path: path.to_path_buf(),
            file,
            offset: MAGIC.len() as u64,
            len,
        })
    }

    fn error(&self, offset: u64, why: String) -> Error {
        Error::content(&self.path, Location::Byte(offset), Reason::BadRecord(why))
    }

    fn read_u32(&mut self, offset: u64, what: &str) -> Result<u32> {
        let mut b = [0u8; 4];
        let n = read_full(&mut self.file, &mut b).map_err(|e| Error::io(&self.path, e))?;
        if n < 4 {
            return Err(self.error(offset, format!("truncated: the file ends in the {what}")));
        }
        self.offset += 4;
        Ok(u32::from_le_bytes(b))
    }

    /// The header of the next record, `None` at the end of the file (or at `end`).
    fn next(&mut self, end: u64) -> Result<Option<RecordHead>> {
        if self.offset >= end.min(self.len) {
            return Ok(None);
        }
        let offset = self.offset;
        let header_len = self.read_u32(offset, "length of a record header")?;
        if header_len > MAX_HEADER || u64::from(header_len) > self.len - self.offset {
            return Err(self.error(
                offset,
                format!(
                    "truncated or damaged: a record header of {header_len} bytes, {} left in the file",
                    self.len - self.offset
                ),
            ));
        }
        let mut header = vec![0u8; header_len as usize];
        read_full(&mut self.file, &mut header).map_err(|e| Error::io(&self.path, e))?;
        self.offset += u64::from(header_len);
        let data_len = self.read_u32(offset, "length of a record's data")?;
        if u64::from(data_len) > self.len - self.offset {
            return Err(self.error(
                offset,
                format!(
                    "truncated: a record of {data_len} bytes of data, {} left in the file",
                    self.len - self.offset
                ),
            ));
        }
        Ok(Some(RecordHead {
            offset,
            header,
            data_len,
        }))
    }

    /// The data of the record just read, into `out` (replacing its content).
    fn read_data(&mut self, record: &RecordHead, out: &mut Vec<u8>) -> Result<()> {
        out.clear();
        out.resize(record.data_len as usize, 0);
        let n = read_full(&mut self.file, out).map_err(|e| Error::io(&self.path, e))?;
        self.offset += n as u64;
        if n < out.len() {
            return Err(self.error(record.offset, "truncated record data".into()));
        }
        Ok(())
    }

    /// Skips the data of the record just read.
    fn skip_data(&mut self, record: &RecordHead) -> Result<()> {
        self.file
            .seek_relative(i64::from(record.data_len))
            .map_err(|e| Error::io(&self.path, e))?;
        self.offset += u64::from(record.data_len);
        Ok(())
    }

    /// Goes to `offset`.
    fn seek(&mut self, offset: u64) -> Result<()> {
        self.file
            .seek(SeekFrom::Start(offset))
            .map_err(|e| Error::io(&self.path, e))?;
        self.offset = offset;
        Ok(())
    }
}

/// Reads as much of `buf` as the reader has; the count read.
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// Header fields, data and the offset of the next record, of the record at byte `at` of a
/// decompressed chunk.
type ChunkRecord<'a> = (Vec<Field<'a>>, &'a [u8], usize);

fn chunk_record_at(chunk: &[u8], at: usize) -> std::result::Result<ChunkRecord<'_>, String> {
    let len_at = |k: usize| -> std::result::Result<usize, String> {
        chunk
            .get(k..k.saturating_add(4))
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| format!("the record at chunk byte {at} runs past the chunk"))
    };
    let header_len = len_at(at)?;
    let header = chunk
        .get(at + 4..)
        .and_then(|r| r.get(..header_len))
        .ok_or_else(|| format!("the record header at chunk byte {at} runs past the chunk"))?;
    let data_at = at + 4 + header_len;
    let data_len = len_at(data_at)?;
    let data = chunk
        .get(data_at + 4..)
        .and_then(|r| r.get(..data_len))
        .ok_or_else(|| format!("the record data at chunk byte {at} runs past the chunk"))?;
    let f = fields(header).map_err(|e| format!("chunk byte {at}: {e}"))?;
    Ok((f, data, data_at + 4 + data_len))
}

/// A ROS 1 bag: where its chunk section ends, and its connections.
#[derive(Debug, Clone)]
pub struct Ros1Bag {
    path: PathBuf,
    /// Offset of the first record after the bag header.
    first_record: u64,
    /// Offset of the index section (the end of the chunks), or the file length for a bag that
    /// was never indexed.
    chunks_end: u64,
    /// Connection id -> (topic, message type).
    connections: BTreeMap<u32, (String, String)>,
}

/// A connection record's topic (record header) and type (its data: the connection header).
fn connection(
    fields: &[Field<'_>],
    data: &[u8],
) -> std::result::Result<(u32, String, String), String> {
    let conn = field_u32(fields, "conn")?;
    let topic = field(fields, "topic").ok_or("a connection without `topic`")?;
    let inner = self::fields(data)?;
    let message_type = field(&inner, "type").unwrap_or(b"(no type)");
    Ok((
        conn,
        String::from_utf8_lossy(topic).into_owned(),
        String::from_utf8_lossy(message_type).into_owned(),
    ))
}

/// Decompresses the chunk record `record` (its data not yet read) into `out`.
fn read_chunk(
    records: &mut FileRecords,
    record: &RecordHead,
    fields: &[Field<'_>],
    scratch: &mut Vec<u8>,
    out: &mut Vec<u8>,
) -> Result<()> {
    let bad = |records: &FileRecords, why: String| records.error(record.offset, why);
    let compression = field(fields, "compression")
        .ok_or_else(|| bad(records, "a chunk without `compression`".into()))?;
    let size = field_u32(fields, "size").map_err(|e| bad(records, format!("chunk: {e}")))?;
    let compression = compression.to_vec();
    match compression.as_slice() {
        b"none" => records.read_data(record, out)?,
        b"bz2" | b"lz4" => {
            records.read_data(record, scratch)?;
            out.clear();
            let limit = u64::from(size) + 1;
            let read = if compression == b"bz2" {
                bzip2::read::BzDecoder::new(scratch.as_slice())
                    .take(limit)
                    .read_to_end(out)
            } else {
                lz4_flex::frame::FrameDecoder::new(scratch.as_slice())
                    .take(limit)
                    .read_to_end(out)
            };
            read.map_err(|e| {
                bad(
                    records,
                    format!(
                        "chunk: {} data does not decompress: {e}",
                        String::from_utf8_lossy(&compression)
                    ),
                )
            })?;
        }
        other => {
            return Err(bad(
                records,
                format!(
                    "chunk compression `{}` (only none, bz2 and lz4 are read)",
                    String::from_utf8_lossy(other)
                ),
            ));
        }
    }
    if out.len() != size as usize {
        return Err(bad(
            records,
            format!(
                "chunk: {} bytes once decompressed, its header says {size}",
                out.len()
            ),
        ));
    }
    Ok(())
}

impl Ros1Bag {
    /// Opens a bag: reads its header and its connections.
    pub fn open(path: &Path) -> Result<Self> {
        let mut records = FileRecords::open(path)?;
        let head = records
            .next(u64::MAX)?
            .ok_or_else(|| records.error(records.offset, "no bag header record".into()))?;
        let f = fields(&head.header).map_err(|e| records.error(head.offset, e))?;
        if op(&f).map_err(|e| records.error(head.offset, e))? != OP_BAG_HEADER {
            return Err(records.error(head.offset, "the first record is not the bag header".into()));
        }
        let index_pos = field_u64(&f, "index_pos").map_err(|e| records.error(head.offset, e))?;
        records.skip_data(&head)?;
        let first_record = records.offset;
        let indexed = index_pos >= first_record && index_pos < records.len;
        let mut bag = Ros1Bag {
            path: path.to_path_buf(),
            first_record,
            chunks_end: if indexed { index_pos } else { records.len },
            connections: BTreeMap::new(),
        };
        let mut data = Vec::new();
        let mut scratch = Vec::new();
        if indexed {
            // the index section: connection and chunk info records
            records.seek(index_pos)?;
            while let Some(record) = records.next(u64::MAX)? {
                let f = fields(&record.header).map_err(|e| records.error(record.offset, e))?;
                if op(&f).map_err(|e| records.error(record.offset, e))? == OP_CONNECTION {
                    records.read_data(&record, &mut data)?;
                    let (conn, topic, message_type) =
                        connection(&f, &data).map_err(|e| records.error(record.offset, e))?;
                    bag.connections.insert(conn, (topic, message_type));
                } else {
                    records.skip_data(&record)?;
                }
            }
        } else {
            // never indexed (the recorder stopped): the connections inside the chunks
            while let Some(record) = records.next(bag.chunks_end)? {
                let f = fields(&record.header).map_err(|e| records.error(record.offset, e))?;
                match op(&f).map_err(|e| records.error(record.offset, e))? {
                    OP_CHUNK => {
                        read_chunk(&mut records, &record, &f, &mut scratch, &mut data)?;
                        let mut at = 0;
                        while at < data.len() {
                            let (f, d, next) = chunk_record_at(&data, at)
                                .map_err(|e| records.error(record.offset, e))?;
                            if op(&f).map_err(|e| records.error(record.offset, e))? == OP_CONNECTION
                            {
                                let (conn, topic, message_type) = connection(&f, d)
                                    .map_err(|e| records.error(record.offset, e))?;
                                bag.connections.insert(conn, (topic, message_type));
                            }
                            at = next;
                        }
                    }
                    OP_CONNECTION => {
                        records.read_data(&record, &mut data)?;
                        let (conn, topic, message_type) =
                            connection(&f, &data).map_err(|e| records.error(record.offset, e))?;
                        bag.connections.insert(conn, (topic, message_type));
                    }
                    _ => records.skip_data(&record)?,
                }
            }
        }
        Ok(bag)
    }

    /// Every topic of the bag with its message type, in name order.
    pub fn topics(&self) -> Vec<TopicInfo> {
        let mut by_name: BTreeMap<&str, &str> = BTreeMap::new();
        for (topic, message_type) in self.connections.values() {
            by_name.entry(topic).or_insert(message_type);
        }
        by_name
            .into_iter()
            .map(|(name, message_type)| TopicInfo {
                name: name.to_string(),
                message_type: message_type.to_string(),
                readable_imu: message_type == ROS1_IMU_TYPE,
            })
            .collect()
    }

    /// One stream per IMU topic: every one when `wanted` is empty, else those of `wanted`.
    pub fn open_topics(&self, wanted: &[String]) -> Result<Vec<Box<dyn SampleStream>>> {
        let mut streams: Vec<Box<dyn SampleStream>> = Vec::new();
        for topic in select(&self.path, &self.topics(), wanted)? {
            let connections = self
                .connections
                .iter()
                .filter(|(_, (t, ty))| *t == topic.name && ty == ROS1_IMU_TYPE)
                .map(|(id, _)| *id)
                .collect();
            let mut records = FileRecords::open(&self.path)?;
            records.seek(self.first_record)?;
            streams.push(Box::new(Ros1TopicStream {
                records,
                chunks_end: self.chunks_end,
                connections,
                chunk: Vec::new(),
                chunk_at: 0,
                chunk_offset: 0,
                scratch: Vec::new(),
                check: TopicCheck::new(&self.path, &topic.name),
                topic: topic.name,
            }));
        }
        Ok(streams)
    }
}

/// One stream per IMU topic of the ROS 1 bag at `path`.
pub fn open_topics(path: &Path, wanted: &[String]) -> Result<Vec<Box<dyn SampleStream>>> {
    Ros1Bag::open(path)?.open_topics(wanted)
}

/// The messages of one IMU topic of a ROS 1 bag, in file order.
struct Ros1TopicStream {
    records: FileRecords,
    chunks_end: u64,
    connections: Vec<u32>,
    /// The decompressed chunk being read, and the offset of its next record.
    chunk: Vec<u8>,
    chunk_at: usize,
    /// File offset of the chunk record (for errors).
    chunk_offset: u64,
    scratch: Vec<u8>,
    topic: String,
    check: TopicCheck,
}

/// A message of one of `connections` in `fields`/`data`, decoded (not checked); `None` for any
/// other record.
fn decoded(
    connections: &[u32],
    fields: &[Field<'_>],
    data: &[u8],
) -> std::result::Result<Option<std::result::Result<ImuSample, String>>, String> {
    if op(fields)? != OP_MESSAGE || !connections.contains(&field_u32(fields, "conn")?) {
        return Ok(None);
    }
    let time_ns = record_time_ns(fields)?;
    Ok(Some(decode_ros1_imu(data).map(|(t_ns, gyro, accel)| {
        ImuSample {
            t_ns: if t_ns == 0 { time_ns } else { t_ns },
            gyro,
            accel,
        }
    })))
}

/// A decoded message (or why it does not decode) and the file offset of its record or chunk.
type Decoded = (u64, std::result::Result<ImuSample, String>);

impl Ros1TopicStream {
    fn next_decoded(&mut self) -> Result<Option<Decoded>> {
        loop {
            // the rest of the current chunk
            while self.chunk_at < self.chunk.len() {
                let offset = self.chunk_offset;
                let (f, d, next) = chunk_record_at(&self.chunk, self.chunk_at)
                    .map_err(|e| self.records.error(offset, e))?;
                let found =
                    decoded(&self.connections, &f, d).map_err(|e| self.records.error(offset, e))?;
                self.chunk_at = next;
                if let Some(found) = found {
                    return Ok(Some((offset, found)));
                }
            }
            let Some(record) = self.records.next(self.chunks_end)? else {
                return Ok(None);
            };
            let f = fields(&record.header).map_err(|e| self.records.error(record.offset, e))?;
            match op(&f).map_err(|e| self.records.error(record.offset, e))? {
                OP_CHUNK => {
                    read_chunk(
                        &mut self.records,
                        &record,
                        &f,
                        &mut self.scratch,
                        &mut self.chunk,
                    )?;
                    self.chunk_at = 0;
                    self.chunk_offset = record.offset;
                }
                OP_MESSAGE => {
                    let mut data = Vec::new();
                    self.records.read_data(&record, &mut data)?;
                    let found = decoded(&self.connections, &f, &data)
                        .map_err(|e| self.records.error(record.offset, e))?;
                    if let Some(found) = found {
                        return Ok(Some((record.offset, found)));
                    }
                }
                _ => self.records.skip_data(&record)?,
            }
        }
    }
}

impl SampleStream for Ros1TopicStream {
    fn name(&self) -> &str {
        &self.topic
    }

    fn has_accel(&self) -> bool {
        true
    }

    fn next_sample(&mut self) -> Result<Option<ImuSample>> {
        match self.next_decoded()? {
            None => Ok(None),
            Some((offset, Err(why))) => Err(self.check.bad_message(Location::Byte(offset), &why)),
            Some((offset, Ok(sample))) => {
                self.check.accept(Location::Byte(offset), sample).map(Some)
            }
        }
    }

    fn bytes_read(&self) -> u64 {
        self.records.offset
    }

    fn bytes_total(&self) -> u64 {
        self.chunks_end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_fields_are_bounds_checked() {
        let mut h = Vec::new();
        h.extend_from_slice(&4u32.to_le_bytes());
        h.extend_from_slice(b"op=\x02");
        assert_eq!(op(&fields(&h).unwrap()).unwrap(), OP_MESSAGE);
        h.extend_from_slice(&100u32.to_le_bytes());
        h.extend_from_slice(b"conn=");
        assert!(fields(&h).is_err());
        assert!(fields(&[1, 0]).is_err());
    }

    #[test]
    fn record_time_is_seconds_then_nanoseconds() {
        let t = (5u64 << 32) | 1_700_000_000;
        let bytes = t.to_le_bytes();
        let f: Vec<Field<'_>> = vec![(b"time", &bytes)];
        assert_eq!(record_time_ns(&f).unwrap(), 1_700_000_000_000_000_005);
    }
}
