//! ROS 2 MCAP logs with `sensor_msgs/msg/Imu` messages (CDR), one topic per IMU.
//!
//! The file is streamed with the `mcap` crate's linear reader (no memory map, flat memory): one
//! pass lists the IMU topics, then each topic is read by its own stream, so the topics can be put
//! on a common grid like one CSV per IMU. The topics read are every `sensor_msgs/msg/Imu` topic
//! or those asked for ([`crate::ReadOptions::topics`]). Time is the message's `header.stamp` (its log time if the
//! stamp is zero); angular velocity is in rad/s, linear acceleration in m/s^2.
use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::error::{Error, Location, Reason, Result};
use crate::per_imu::{ImuSample, SampleStream};
use crate::topics::{TopicCheck, TopicInfo, select};

/// The first bytes of an MCAP file.
pub const MAGIC: &[u8] = b"\x89MCAP0\r\n";
/// Most bytes read from the file at a time.
const READ_CHUNK: usize = 1 << 20;

/// A linear reader that rejects records longer than the file (a damaged length field).
fn linear_reader(file: &File) -> LinearReader {
    let len = file.metadata().map(|m| m.len()).unwrap_or(u64::MAX);
    let limit = usize::try_from(len).unwrap_or(usize::MAX).max(1024);
    LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_validate_chunk_crcs(true),
    )
}

/// The ROS 2 schema name of an IMU message.
pub const IMU_SCHEMA: &str = "sensor_msgs/msg/Imu";

/// Decodes a CDR-encoded `sensor_msgs/msg/Imu` into (stamp \[ns\], angular velocity, acceleration).
///
/// Layout after the 4-byte encapsulation header: `header.stamp.sec` (i32), `header.stamp.nanosec`
/// (u32), `header.frame_id` (u32 length with the NUL, bytes), then aligned to 8: orientation
/// (4 f64), its covariance (9), angular_velocity (3), covariance (9), linear_acceleration (3),
/// covariance (9). Little- or big-endian per the encapsulation header.
///
/// # Examples
/// ```
/// use mimu_io::mcap_imu::{decode_imu, encode_imu};
/// let bytes = encode_imu(12, 500, "imu_link", [0.1, -0.2, 0.3], [0.0, 0.0, 9.81]);
/// let (t_ns, w, a) = decode_imu(&bytes).unwrap();
/// assert_eq!(t_ns, 12_000_000_500);
/// assert_eq!(w, [0.1, -0.2, 0.3]);
/// assert_eq!(a[2], 9.81);
/// ```
pub fn decode_imu(data: &[u8]) -> std::result::Result<(i64, [f64; 3], [f64; 3]), String> {
    if data.len() < 4 {
        return Err("shorter than the CDR encapsulation header".into());
    }
    let little = match data[1] {
        0x00 | 0x02 => false,
        0x01 | 0x03 => true,
        k => return Err(format!("unknown CDR encapsulation kind {k}")),
    };
    let body = &data[4..];
    let u32_at = |at: usize| -> std::result::Result<u32, String> {
        let b: [u8; 4] = body
            .get(at..at + 4)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| "message too short".to_string())?;
        Ok(if little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    };
    let f64_at = |at: usize| -> std::result::Result<f64, String> {
        let b: [u8; 8] = body
            .get(at..at + 8)
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| "message too short".to_string())?;
        Ok(if little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    };
    let sec = u32_at(0)? as i32;
    let nanosec = u32_at(4)?;
    let frame_len = u32_at(8)? as usize;
    let after_frame = 12usize
        .checked_add(frame_len)
        .filter(|&e| e <= body.len())
        .ok_or_else(|| "frame_id runs past the end".to_string())?;
    let doubles = after_frame.div_ceil(8) * 8;
    let w_at = doubles + 13 * 8;
    let a_at = w_at + 12 * 8;
    let mut w = [0.0; 3];
    let mut a = [0.0; 3];
    for k in 0..3 {
        w[k] = f64_at(w_at + 8 * k)?;
        a[k] = f64_at(a_at + 8 * k)?;
    }
    let t_ns = i64::from(sec) * 1_000_000_000 + i64::from(nanosec);
    Ok((t_ns, w, a))
}

/// Encodes a `sensor_msgs/msg/Imu` in little-endian CDR (for tests and converters); covariances
/// and orientation are zero.
pub fn encode_imu(sec: i32, nanosec: u32, frame_id: &str, w: [f64; 3], a: [f64; 3]) -> Vec<u8> {
    let mut out = vec![0x00, 0x01, 0x00, 0x00];
    out.extend_from_slice(&sec.to_le_bytes());
    out.extend_from_slice(&nanosec.to_le_bytes());
    out.extend_from_slice(&(frame_id.len() as u32 + 1).to_le_bytes());
    out.extend_from_slice(frame_id.as_bytes());
    out.push(0);
    while !(out.len() - 4).is_multiple_of(8) {
        out.push(0);
    }
    let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
    for _ in 0..13 {
        put(0.0);
    }
    for v in w {
        put(v);
    }
    for _ in 0..9 {
        put(0.0);
    }
    for v in a {
        put(v);
    }
    for _ in 0..9 {
        put(0.0);
    }
    out
}

/// Streams the records of an MCAP file to `visit`; `visit` returns `false` to stop early.
///
/// The `mcap` 0.26 linear reader can overflow an integer on some damaged chunk lengths (a panic
/// in debug builds); that is caught here and reported as a damaged file, never a crash.
fn for_each_record(
    path: &Path,
    file: &mut File,
    reader: &mut LinearReader,
    visit: &mut dyn FnMut(Record<'_>) -> Result<bool>,
) -> Result<bool> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        for_each_record_inner(path, file, reader, visit)
    }))
    .unwrap_or_else(|_| {
        Err(Error::content(
            path,
            Location::File,
            Reason::BadRecord("the MCAP reader failed on a damaged record".into()),
        ))
    })
}

fn for_each_record_inner(
    path: &Path,
    file: &mut File,
    reader: &mut LinearReader,
    visit: &mut dyn FnMut(Record<'_>) -> Result<bool>,
) -> Result<bool> {
    let mcap_err =
        |e: mcap::McapError| Error::content(path, Location::File, Reason::BadRecord(e.to_string()));
    while let Some(event) = reader.next_event() {
        match event.map_err(mcap_err)? {
            LinearReadEvent::ReadRequest(need) => {
                // `need` is a hint; a damaged length must not allocate more than a chunk of file.
                let n = file
                    .read(reader.insert(need.min(READ_CHUNK)))
                    .map_err(|e| Error::io(path, e))?;
                reader.notify_read(n);
            }
            LinearReadEvent::Record { data, opcode } => {
                let record = mcap::parse_record(opcode, data).map_err(mcap_err)?;
                if !visit(record)? {
                    return Ok(false);
                }
            }
        }
    }
    Ok(true)
}

/// Every topic of an MCAP file with its message type (schema name) and channel id, in topic
/// order. A topic is a readable IMU topic when its schema is `sensor_msgs/msg/Imu` and its
/// messages are CDR.
pub fn topics(path: &Path) -> Result<Vec<(u16, TopicInfo)>> {
    let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = linear_reader(&file);
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut topics: BTreeMap<String, (u16, TopicInfo)> = BTreeMap::new();
    for_each_record(path, &mut file, &mut reader, &mut |record| {
        match record {
            Record::Schema { header, .. } => {
                schemas.insert(header.id, header.name);
            }
            Record::Channel(channel) => {
                let message_type = schemas
                    .get(&channel.schema_id)
                    .cloned()
                    .unwrap_or_else(|| format!("no schema, {}", channel.message_encoding));
                let readable_imu = message_type == IMU_SCHEMA && channel.message_encoding == "cdr";
                topics.entry(channel.topic.clone()).or_insert((
                    channel.id,
                    TopicInfo {
                        name: channel.topic,
                        message_type,
                        readable_imu,
                    },
                ));
            }
            _ => {}
        }
        Ok(true)
    })?;
    Ok(topics.into_values().collect())
}

/// One stream per IMU topic of the file: every `sensor_msgs/msg/Imu` topic when `wanted` is
/// empty, else the topics of `wanted` (see [`crate::topics::select`]).
pub fn open_topics(path: &Path, wanted: &[String]) -> Result<Vec<Box<dyn SampleStream>>> {
    let all = topics(path)?;
    let infos: Vec<TopicInfo> = all.iter().map(|(_, t)| t.clone()).collect();
    let mut streams: Vec<Box<dyn SampleStream>> = Vec::new();
    for chosen in select(path, &infos, wanted)? {
        let channel = all
            .iter()
            .find(|(_, t)| t.name == chosen.name)
            .map(|(id, _)| *id)
            .unwrap_or_default();
        streams.push(Box::new(McapTopicStream::open(path, channel, chosen.name)?));
    }
    Ok(streams)
}

/// The messages of one IMU topic of an MCAP file, streamed.
pub struct McapTopicStream {
    path: PathBuf,
    file: File,
    reader: LinearReader,
    channel: u16,
    topic: String,
    check: TopicCheck,
    ended: bool,
}

impl McapTopicStream {
    /// Opens `path` for the messages of `channel` (named `topic`).
    pub fn open(path: &Path, channel: u16, topic: String) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        Ok(McapTopicStream {
            path: path.to_path_buf(),
            reader: linear_reader(&file),
            file,
            channel,
            check: TopicCheck::new(path, &topic),
            topic,
            ended: false,
        })
    }

    /// The next message of the topic decoded (an `Err` inside when it does not decode), not
    /// checked; `None` at the end of the file.
    pub(crate) fn next_decoded(
        &mut self,
    ) -> Result<Option<std::result::Result<ImuSample, String>>> {
        if self.ended {
            return Ok(None);
        }
        let mut found: Option<std::result::Result<ImuSample, String>> = None;
        let channel = self.channel;
        let finished = for_each_record(
            &self.path,
            &mut self.file,
            &mut self.reader,
            &mut |record| {
                if let Record::Message { header, data } = record
                    && header.channel_id == channel
                {
                    found = Some(decode_imu(&data).map(|(t_ns, w, a)| ImuSample {
                        t_ns: if t_ns == 0 {
                            i64::try_from(header.log_time).unwrap_or(i64::MAX)
                        } else {
                            t_ns
                        },
                        gyro: w,
                        accel: a,
                    }));
                    return Ok(false);
                }
                Ok(true)
            },
        )?;
        if finished {
            self.ended = true;
        }
        Ok(found)
    }
}

impl SampleStream for McapTopicStream {
    fn name(&self) -> &str {
        &self.topic
    }

    fn has_accel(&self) -> bool {
        true
    }

    fn next_sample(&mut self) -> Result<Option<ImuSample>> {
        match self.next_decoded()? {
            None => Ok(None),
            Some(Err(why)) => Err(self.check.bad_message(Location::File, &why)),
            Some(Ok(sample)) => self.check.accept(Location::File, sample).map(Some),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn decode_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = decode_imu(&bytes);
        }
    }

    #[test]
    fn decodes_big_endian_too() {
        let mut le = encode_imu(1, 2, "x", [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]);
        // Re-encode as big-endian by hand.
        let mut be = vec![0x00, 0x00, 0x00, 0x00];
        be.extend_from_slice(&1i32.to_be_bytes());
        be.extend_from_slice(&2u32.to_be_bytes());
        be.extend_from_slice(&2u32.to_be_bytes());
        be.extend_from_slice(b"x\0");
        while !(be.len() - 4).is_multiple_of(8) {
            be.push(0);
        }
        for v in [
            [0.0f64; 13].as_slice(),
            &[1.0, 2.0, 3.0],
            &[0.0; 9],
            &[4.0, 5.0, 6.0],
            &[0.0; 9],
        ]
        .concat()
        {
            be.extend_from_slice(&v.to_be_bytes());
        }
        assert_eq!(decode_imu(&be).unwrap(), decode_imu(&le).unwrap());
        le.truncate(40);
        assert!(decode_imu(&le).is_err());
    }
}
