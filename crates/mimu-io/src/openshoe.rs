//! OpenShoe / Osmium MIMU binary packets (open firmware for arrays of MPU9150s).
//!
//! Packet: `0xAA`, a 2-byte packet counter, a payload-length byte `L` (`0x34` = 52 for 4 IMUs), a
//! u32 big-endian time stamp in 64 MHz ticks, then per IMU six i16 big-endian values
//! `(ax, ay, az, gx, gy, gz)`, then a u16 big-endian checksum equal to the (wrapping) sum of all
//! preceding bytes of the packet. So `L = 4 + 12 n` and a packet is `L + 6` bytes.
//! Scales: 2048 LSB/g and 16.4 LSB/(deg/s) (MPU9150 at +-16 g, +-2000 deg/s).
//! A bad checksum or length: resynchronise on the next `0xAA`, counting the skipped bytes.
use std::fs::File;
use std::path::Path;

use crate::error::{Error, Location, Reason, Result};
use crate::frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
use crate::window::ByteWindow;

/// Start byte of a packet.
pub const START: u8 = 0xAA;
/// Accelerometer sensitivity [LSB per g].
pub const ACCEL_LSB_PER_G: f64 = 2048.0;
/// Gyro sensitivity [LSB per deg/s].
pub const GYRO_LSB_PER_DPS: f64 = 16.4;
/// Time-stamp clock \[Hz\].
pub const TICK_HZ: f64 = 64e6;
/// Most IMUs a one-byte length can describe.
pub const MAX_IMUS: usize = 20;

/// Raw content of one packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PacketHeader {
    /// Packet counter.
    pub counter: u16,
    /// Time stamp [64 MHz ticks].
    pub ticks: u32,
    /// IMUs in the packet.
    pub imu_count: usize,
}

/// The result of looking at the start of a buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// A valid packet of `len` bytes; raw values were written to the output.
    Packet {
        /// Bytes of the packet.
        len: usize,
        /// Its header.
        header: PacketHeader,
    },
    /// Not a valid packet here: skip `skip` bytes (up to the next `0xAA` candidate).
    Skip {
        /// Bytes to skip.
        skip: usize,
    },
    /// More bytes are needed to decide.
    Incomplete,
}

/// The wrapping 16-bit sum of `bytes`.
#[inline]
pub fn checksum(bytes: &[u8]) -> u16 {
    let mut sum: u32 = 0;
    for &b in bytes {
        sum += u32::from(b);
    }
    sum as u16
}

fn skip_to_next_start(buf: &[u8]) -> Step {
    match buf[1..].iter().position(|&b| b == START) {
        Some(k) => Step::Skip { skip: k + 1 },
        None => Step::Skip { skip: buf.len() },
    }
}

/// Parses one packet at the start of `buf` into `raw` (per IMU `[ax, ay, az, gx, gy, gz]`).
///
/// `expected_imus`: once the array size is known, packets of another size are rejected.
///
/// # Examples
/// ```
/// use mimu_io::openshoe::{encode_packet, parse_packet, Step};
/// let raw = [[1i16, 2, 2048, -16, 0, 164]; 4];
/// let bytes = encode_packet(7, 64_000_000, &raw);
/// assert_eq!(bytes.len(), 58);
/// assert_eq!(bytes[3], 0x34);
/// let mut out = [[0i16; 6]; 4];
/// match parse_packet(&bytes, Some(4), &mut out) {
///     Step::Packet { len, header } => { assert_eq!(len, 58); assert_eq!(header.ticks, 64_000_000); }
///     other => panic!("{other:?}"),
/// }
/// assert_eq!(out, raw);
/// ```
pub fn parse_packet(buf: &[u8], expected_imus: Option<usize>, raw: &mut [[i16; 6]]) -> Step {
    if buf.is_empty() {
        return Step::Incomplete;
    }
    if buf[0] != START {
        return skip_to_next_start(buf);
    }
    if buf.len() < 4 {
        return Step::Incomplete;
    }
    let payload = buf[3] as usize;
    let bad_length = payload < 16 || !(payload - 4).is_multiple_of(12);
    let imus = payload.saturating_sub(4) / 12;
    if bad_length || expected_imus.is_some_and(|n| n != imus) || imus > raw.len() {
        return skip_to_next_start(buf);
    }
    let len = payload + 6;
    if buf.len() < len {
        return Step::Incomplete;
    }
    let body = &buf[..len - 2];
    let stated = u16::from_be_bytes([buf[len - 2], buf[len - 1]]);
    if checksum(body) != stated {
        return skip_to_next_start(buf);
    }
    let counter = u16::from_be_bytes([buf[1], buf[2]]);
    let ticks = u32::from_be_bytes([buf[4], buf[5], buf[6], buf[7]]);
    for (i, values) in raw.iter_mut().take(imus).enumerate() {
        let base = 8 + 12 * i;
        for (k, v) in values.iter_mut().enumerate() {
            *v = i16::from_be_bytes([buf[base + 2 * k], buf[base + 2 * k + 1]]);
        }
    }
    Step::Packet {
        len,
        header: PacketHeader {
            counter,
            ticks,
            imu_count: imus,
        },
    }
}

/// Encodes one packet (for tests, simulators and benchmarks).
pub fn encode_packet(counter: u16, ticks: u32, raw: &[[i16; 6]]) -> Vec<u8> {
    let payload = 4 + 12 * raw.len();
    let mut out = Vec::with_capacity(payload + 6);
    out.push(START);
    out.extend_from_slice(&counter.to_be_bytes());
    out.push(payload as u8);
    out.extend_from_slice(&ticks.to_be_bytes());
    for values in raw {
        for v in values {
            out.extend_from_slice(&v.to_be_bytes());
        }
    }
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_be_bytes());
    out
}

/// Whether `head` (the first bytes of a file) starts with a valid packet.
pub fn detect(head: &[u8]) -> bool {
    let mut raw = [[0i16; 6]; MAX_IMUS];
    matches!(parse_packet(head, None, &mut raw), Step::Packet { .. })
}

/// Streaming reader of a file of OpenShoe packets.
pub struct OpenShoeReader {
    win: ByteWindow,
    meta: LogMeta,
    raw: [[i16; 6]; MAX_IMUS],
    wraps: u64,
    last_ticks: Option<u32>,
    stats: ReadStats,
    bytes_total: u64,
    skip_started_at: Option<u64>,
}

impl OpenShoeReader {
    /// Opens a packet file; its first valid packet fixes the number of IMUs.
    pub fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let bytes_total = file.metadata().map(|m| m.len()).unwrap_or(0);
        if bytes_total == 0 {
            return Err(Error::content(path, Location::File, Reason::Empty));
        }
        let mut reader = OpenShoeReader {
            win: ByteWindow::new(path.to_path_buf(), file, vec![0; 1 << 16], 0, 0),
            meta: LogMeta {
                format: Format::OpenShoe,
                imu_count: 0,
                gyro_unit: GyroUnit::DegPerS,
                accel_unit: Some(AccelUnit::G),
                nominal_rate_hz: None,
                imu_names: Vec::new(),
                time_note: None,
                interpolated: false,
                notes: Vec::new(),
            },
            raw: [[0; 6]; MAX_IMUS],
            wraps: 0,
            last_ticks: None,
            stats: ReadStats::default(),
            bytes_total,
            skip_started_at: None,
        };
        // Find the first packet to learn the array size (without consuming it).
        loop {
            let step = parse_packet(reader.win.bytes(), None, &mut reader.raw);
            match step {
                Step::Packet { header, .. } => {
                    reader.meta.imu_count = header.imu_count;
                    reader.meta.imu_names =
                        (0..header.imu_count).map(|i| format!("imu{i}")).collect();
                    break;
                }
                Step::Skip { skip } => reader.skip(skip),
                Step::Incomplete => {
                    if !reader.win.fill()? {
                        return Err(Error::content(
                            path,
                            Location::Byte(reader.win.offset),
                            Reason::UnknownFormat("no valid OpenShoe packet found".into()),
                        ));
                    }
                }
            }
        }
        Ok(reader)
    }

    fn skip(&mut self, n: usize) {
        if self.skip_started_at.is_none() {
            self.skip_started_at = Some(self.win.offset);
        }
        self.win.consume(n);
        self.stats.skipped_bytes += n as u64;
    }
}

impl FrameReader for OpenShoeReader {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }

    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let n = self.meta.imu_count;
        loop {
            let step = parse_packet(self.win.bytes(), Some(n), &mut self.raw);
            match step {
                Step::Packet { len, header } => {
                    if let Some(at) = self.skip_started_at.take() {
                        self.stats.bad_records += 1;
                        self.stats.warn(format!(
                            "{}: bytes {at}..{} skipped (bad checksum or length), resynchronised on 0xAA",
                            self.win.path.display(),
                            self.win.offset
                        ));
                    }
                    self.win.consume(len);
                    if let Some(last) = self.last_ticks {
                        if header.ticks == last {
                            self.stats.bad_records += 1;
                            continue;
                        }
                        if header.ticks < last {
                            self.wraps += 1;
                        }
                    }
                    self.last_ticks = Some(header.ticks);
                    let ticks = (self.wraps << 32) + u64::from(header.ticks);
                    frame.t_ns = (ticks as f64 * (1e9 / TICK_HZ)).round() as i64;
                    frame.gyro.resize(n, [0.0; 3]);
                    frame.accel.resize(n, [0.0; 3]);
                    frame.valid.clear();
                    frame.valid.resize(n, true);
                    for i in 0..n {
                        let r = &self.raw[i];
                        for a in 0..3 {
                            frame.accel[i][a] = f64::from(r[a]) / ACCEL_LSB_PER_G;
                            frame.gyro[i][a] = f64::from(r[3 + a]) / GYRO_LSB_PER_DPS;
                        }
                    }
                    self.stats.frames += 1;
                    self.stats.exact += n as u64;
                    return Ok(true);
                }
                Step::Skip { skip } => self.skip(skip),
                Step::Incomplete => {
                    if !self.win.fill()? {
                        let left = self.win.len() as u64;
                        if left > 0 {
                            self.stats.damaged_tail_offset = Some(self.win.offset);
                            self.stats.warn(format!(
                                "{}: truncated tail of {left} bytes at byte offset {} ignored; every complete packet kept",
                                self.win.path.display(),
                                self.win.offset
                            ));
                            self.win.discard_unconsumed();
                        } else if let Some(at) = self.skip_started_at.take() {
                            self.stats.damaged_tail_offset = Some(at);
                            self.stats.warn(format!(
                                "{}: damaged tail from byte offset {at} ignored (no valid packet after it)",
                                self.win.path.display()
                            ));
                        }
                        return Ok(false);
                    }
                }
            }
        }
    }

    fn stats(&self) -> ReadStats {
        self.stats.clone()
    }

    fn bytes_read(&self) -> u64 {
        self.win.offset
    }

    fn bytes_total(&self) -> u64 {
        self.bytes_total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn resynchronises_after_a_bad_checksum_and_counts_the_skipped_bytes() {
        let raw = [[10i16, -20, 2048, 164, -164, 0]; 4];
        let mut bytes = encode_packet(0, 1000, &raw);
        let mut bad = encode_packet(1, 2000, &raw);
        bad[20] ^= 0x01; // corrupt one value
        bytes.extend_from_slice(&bad);
        bytes.extend_from_slice(&encode_packet(2, 3000, &raw));
        let mut out = [[0i16; 6]; 4];
        let mut pos = 0;
        let mut packets = 0;
        let mut skipped = 0;
        while pos < bytes.len() {
            match parse_packet(&bytes[pos..], Some(4), &mut out) {
                Step::Packet { len, .. } => {
                    packets += 1;
                    pos += len;
                }
                Step::Skip { skip } => {
                    skipped += skip;
                    pos += skip;
                }
                Step::Incomplete => break,
            }
        }
        assert_eq!(packets, 2);
        assert_eq!(skipped, 58);
    }

    #[test]
    fn a_garbage_start_byte_is_skipped() {
        let mut out = [[0i16; 6]; 4];
        assert_eq!(
            parse_packet(&[1, 2, 0xAA, 3], None, &mut out),
            Step::Skip { skip: 2 }
        );
        assert_eq!(
            parse_packet(&[1, 2, 3], None, &mut out),
            Step::Skip { skip: 3 }
        );
        assert_eq!(
            parse_packet(&[0xAA, 0, 0], None, &mut out),
            Step::Incomplete
        );
    }

    proptest! {
        #[test]
        fn never_panics_and_always_progresses(bytes in proptest::collection::vec(any::<u8>(), 0..400), imus in proptest::option::of(0usize..25)) {
            let mut out = [[0i16; 6]; MAX_IMUS];
            let mut pos = 0;
            while pos < bytes.len() {
                match parse_packet(&bytes[pos..], imus, &mut out) {
                    Step::Packet { len, .. } => { prop_assert!(len >= 22); pos += len; }
                    Step::Skip { skip } => { prop_assert!(skip >= 1); pos += skip; }
                    Step::Incomplete => break,
                }
            }
        }

        #[test]
        fn valid_packets_round_trip(values in proptest::collection::vec(any::<[i16; 6]>(), 1..=MAX_IMUS), counter in any::<u16>(), ticks in any::<u32>()) {
            let bytes = encode_packet(counter, ticks, &values);
            let mut out = [[0i16; 6]; MAX_IMUS];
            let step = parse_packet(&bytes, None, &mut out);
            prop_assert_eq!(step, Step::Packet { len: bytes.len(), header: PacketHeader { counter, ticks, imu_count: values.len() } });
            prop_assert_eq!(&out[..values.len()], &values[..]);
        }
    }
}
