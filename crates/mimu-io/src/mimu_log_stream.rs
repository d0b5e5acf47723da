//! The mimu firmware's binary log (`docs/log-format.md`), streamed with flat memory.
//!
//! The header and records are decoded by the `mimu-log` crate ([`mimu_log::Header::decode`],
//! [`mimu_log::decode_record`], which checks each record); this reader only feeds them a file
//! through a fixed buffer and walks it the way `mimu_log::read_bytes` does: an intact record is
//! taken and jumped, anything else is skipped one byte at a time and counted as damaged. A file
//! cut inside a record keeps every complete record and reports the offset of the damaged tail.
//! A sensor whose status is MISSING, BIT_ERROR or STALE is invalid in that frame.
use std::fs::File;
use std::io::Read;
use std::path::Path;

use mimu_log::{Header, HeaderError, SensorSample, Status, decode_record};

use crate::error::{Error, Location, Reason, Result};
use crate::frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
use crate::window::ByteWindow;

/// Whether `head` starts with the mimu log magic.
pub fn detect(head: &[u8]) -> bool {
    head.starts_with(&mimu_log::header::MAGIC)
}

/// Streaming reader of a mimu binary log.
pub struct MimuLogReader {
    win: ByteWindow,
    header: Header,
    meta: LogMeta,
    sensors: Vec<SensorSample>,
    last_t_us: Option<u64>,
    damage_start: Option<u64>,
    stats: ReadStats,
    bytes_total: u64,
    gyro_lsb_per_dps: f64,
    accel_lsb_per_g: f64,
}

impl MimuLogReader {
    /// Opens a log and decodes its header.
    pub fn open(path: &Path) -> Result<Self> {
        let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
        let bytes_total = file.metadata().map(|m| m.len()).unwrap_or(0);
        let mut buf = vec![0u8; 1 << 16];
        let mut end = 0;
        let (header, header_len) = loop {
            match Header::decode(&buf[..end]) {
                Ok(h) => break h,
                Err(HeaderError::Truncated { needed, .. }) => {
                    if needed > buf.len() {
                        buf.resize(needed, 0);
                    }
                    let n = file.read(&mut buf[end..]).map_err(|e| Error::io(path, e))?;
                    if n == 0 {
                        let reason = if end == 0 {
                            Reason::Empty
                        } else {
                            Reason::BadRecord(format!(
                                "header truncated: {needed} bytes needed, {end} in the file"
                            ))
                        };
                        return Err(Error::content(path, Location::Byte(end as u64), reason));
                    }
                    end += n;
                }
                Err(e) => {
                    return Err(Error::content(
                        path,
                        Location::Byte(0),
                        Reason::BadRecord(format!("header: {e}")),
                    ));
                }
            }
        };
        let n = header.sensor_count as usize;
        // The sensitivities in f64 from mimu-log's f32 table (131, 65.5, 32.8, 16.4 LSB/(deg/s);
        // powers of two LSB/g), so that 164 LSB is exactly 10 deg/s.
        let gyro_lsb_per_dps = mimu_log::gyro_lsb_per_dps(header.gyro_full_scale_dps)
            .map(|v| (f64::from(v) * 10.0).round() / 10.0)
            .unwrap_or(1.0 / f64::from(header.gyro_dps_per_lsb()));
        let accel_lsb_per_g = mimu_log::accel_lsb_per_g(header.accel_full_scale_g)
            .map(f64::from)
            .unwrap_or(1.0 / f64::from(header.accel_g_per_lsb()));
        let meta = LogMeta {
            format: Format::MimuLog,
            imu_count: n,
            gyro_unit: GyroUnit::DegPerS,
            accel_unit: header.has_accel().then_some(AccelUnit::G),
            nominal_rate_hz: Some(header.sample_rate_hz()),
            imu_names: (0..n).map(|i| format!("imu{i}")).collect(),
            time_note: None,
            interpolated: false,
            notes: Vec::new(),
        };
        Ok(MimuLogReader {
            win: ByteWindow::new(path.to_path_buf(), file, buf, header_len, end),
            header,
            meta,
            sensors: vec![SensorSample::default(); n],
            last_t_us: None,
            damage_start: None,
            stats: ReadStats::default(),
            bytes_total,
            gyro_lsb_per_dps,
            accel_lsb_per_g,
        })
    }

    fn close_damage(&mut self) {
        if let Some(at) = self.damage_start.take() {
            self.stats.bad_records += 1;
            self.stats.warn(format!(
                "{}: bytes {at}..{} hold no intact record (skipped)",
                self.win.path.display(),
                self.win.offset
            ));
        }
    }
}

impl FrameReader for MimuLogReader {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }

    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let n = self.meta.imu_count;
        let rec_len = self.header.record_len();
        loop {
            if self.win.len() < rec_len {
                if self.win.fill()? {
                    continue;
                }
                let left = self.win.len() as u64;
                if left > 0 || self.damage_start.is_some() {
                    let at = self.damage_start.take().unwrap_or(self.win.offset);
                    self.stats.damaged_tail_offset = Some(at);
                    self.stats.skipped_bytes += left;
                    self.stats.warn(format!(
                        "{}: damaged or truncated tail from byte offset {at} ({} bytes) ignored; every complete record kept",
                        self.win.path.display(),
                        self.win.offset + left - at
                    ));
                    self.win.consume(left as usize);
                }
                return Ok(false);
            }
            // A fused-output record (type 2, format 1.1, streamed by the board beside the
            // frames) is intact data, not damage; the frames hold what is read here.
            if n >= 2 && mimu_log::check_output(self.win.bytes(), n).is_ok() {
                self.close_damage();
                self.win.consume(rec_len);
                continue;
            }
            // decode_record checks sync, type, count and CRC before it decodes.
            let Ok((_, t_us)) = decode_record(self.win.bytes(), &mut self.sensors) else {
                if self.damage_start.is_none() {
                    self.damage_start = Some(self.win.offset);
                }
                self.win.consume(1);
                self.stats.skipped_bytes += 1;
                continue;
            };
            self.close_damage();
            self.win.consume(rec_len);
            if self.last_t_us.is_some_and(|last| t_us <= last) {
                self.stats.bad_records += 1;
                self.stats.warn(format!(
                    "{}: record at byte {} has time {} us, not after the previous one; skipped",
                    self.win.path.display(),
                    self.win.offset - rec_len as u64,
                    t_us
                ));
                continue;
            }
            self.last_t_us = Some(t_us);
            let (gyro_lsb, accel_lsb) = (self.gyro_lsb_per_dps, self.accel_lsb_per_g);
            frame.t_ns = t_us as i64 * 1000;
            frame.gyro.resize(n, [0.0; 3]);
            // no accelerometer values when the header says the fields carry none
            let accel = self.header.has_accel();
            frame.accel.resize(if accel { n } else { 0 }, [0.0; 3]);
            frame.valid.resize(n, true);
            let bad = Status::MISSING
                .union(Status::BIT_ERROR)
                .union(Status::STALE);
            for (i, s) in self.sensors.iter().enumerate() {
                let valid = Status(s.status.0 & bad.0) == Status::OK;
                frame.valid[i] = valid;
                for a in 0..3 {
                    frame.gyro[i][a] = f64::from(s.gyro[a]) / gyro_lsb;
                }
                if let Some(f) = frame.accel.get_mut(i) {
                    for a in 0..3 {
                        f[a] = f64::from(s.accel[a]) / accel_lsb;
                    }
                }
                if valid {
                    self.stats.exact += 1;
                } else {
                    self.stats.invalid += 1;
                }
            }
            self.stats.frames += 1;
            return Ok(true);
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
    use mimu_log::LogWriter;
    use proptest::prelude::*;

    fn write_log(path: &Path, frames: u32, missing_at: Option<u32>) -> Vec<u8> {
        let header = Header::new(4, 200_000, 2000, 16, 1, b"test");
        let mut w = LogWriter::new(Vec::new(), &header, &[]).unwrap();
        let mut s = [SensorSample::default(); 4];
        for seq in 0..frames {
            for (i, x) in s.iter_mut().enumerate() {
                x.gyro = [seq as i16, i as i16, -(seq as i16)];
                x.accel = [0, 0, 2048];
                x.status = if Some(seq) == missing_at && i == 2 {
                    Status::MISSING
                } else {
                    Status::OK
                };
            }
            w.write_record(seq, 5_000 * u64::from(seq), &s).unwrap();
        }
        let bytes = w.into_inner();
        std::fs::write(path, &bytes).unwrap();
        bytes
    }

    fn read_all(path: &Path) -> (Vec<Frame>, ReadStats) {
        let mut r = MimuLogReader::open(path).unwrap();
        let mut f = Frame::for_meta(r.meta());
        let mut out = Vec::new();
        while r.next_frame(&mut f).unwrap() {
            out.push(f.clone());
        }
        (out, r.stats())
    }

    #[test]
    fn output_records_between_the_frames_are_skipped_cleanly() {
        let path = std::env::temp_dir().join(format!("mimu-log-out-{}.bin", std::process::id()));
        let bytes = write_log(&path, 20, None);
        // after every frame record, a fused-output record as the board streams it
        let header_len = bytes.len() - 20 * 84;
        let mut with = bytes[..header_len].to_vec();
        for (k, rec) in bytes[header_len..].chunks(84).enumerate() {
            with.extend_from_slice(rec);
            let o = mimu_log::OutputRecord {
                sequence: k as u32,
                ..Default::default()
            };
            let mut b = [0u8; 84];
            o.encode(&mut b, 4).unwrap();
            with.extend_from_slice(&b);
        }
        std::fs::write(&path, &with).unwrap();
        let (frames, stats) = read_all(&path);
        std::fs::remove_file(&path).ok();
        assert_eq!(frames.len(), 20);
        assert_eq!(stats.skipped_bytes, 0);
        assert_eq!(stats.damaged_tail_offset, None);
    }

    #[test]
    fn reads_records_scales_and_status() {
        let path = std::env::temp_dir().join(format!("mimu-log-ok-{}.bin", std::process::id()));
        write_log(&path, 50, Some(7));
        assert!(detect(&std::fs::read(&path).unwrap()));
        let (frames, stats) = read_all(&path);
        assert_eq!(frames.len(), 50);
        assert!((frames[10].t_s() - 0.05).abs() < 1e-12);
        assert!((frames[10].gyro[0][0] - 10.0 / 16.4).abs() < 1e-6);
        assert!(!frames[7].valid[2] && frames[7].valid[1]);
        assert_eq!(stats.invalid, 1);
        assert_eq!(stats.damaged_tail_offset, None);
        std::fs::remove_file(path).ok();
    }

    #[test]
    fn a_truncated_log_keeps_every_complete_record_and_reports_the_tail() {
        let path = std::env::temp_dir().join(format!("mimu-log-cut-{}.bin", std::process::id()));
        let bytes = write_log(&path, 20, None);
        let cut = bytes.len() - 30;
        std::fs::write(&path, &bytes[..cut]).unwrap();
        let (frames, stats) = read_all(&path);
        assert_eq!(frames.len(), 19);
        let rec = Header::new(4, 200_000, 2000, 16, 1, b"test").record_len();
        assert_eq!(stats.damaged_tail_offset, Some((bytes.len() - rec) as u64));
        assert!(stats.warnings[0].contains("tail"), "{:?}", stats.warnings);
        std::fs::remove_file(path).ok();
    }

    proptest! {
        #[test]
        fn never_panics_on_damaged_logs(flips in proptest::collection::vec((0usize..2000, any::<u8>()), 0..20), cut in 0usize..2000) {
            let path = std::env::temp_dir().join(format!("mimu-log-prop-{}.bin", std::process::id()));
            let mut bytes = write_log(&path, 20, None);
            for (at, v) in flips {
                if at < bytes.len() { bytes[at] ^= v; }
            }
            bytes.truncate(cut.min(bytes.len()));
            std::fs::write(&path, &bytes).unwrap();
            if let Ok(mut r) = MimuLogReader::open(&path) {
                let mut f = Frame::for_meta(r.meta());
                let mut k = 0;
                while let Ok(true) = r.next_frame(&mut f) {
                    k += 1;
                    prop_assert!(k <= 20);
                }
            }
            std::fs::remove_file(path).ok();
        }
    }
}
