//! An IMU array already in memory (numpy arrays, a simulation) as a [`FrameReader`], so that the
//! procedures that read logs frame by frame (calibration, the fusion pipeline) run on it as they
//! run on a file. Nothing is copied: the reader borrows the samples.
//!
//! Layout: `gyro[(k * imu_count + i) * 3 + a]` is frame k, IMU i, axis a (row-major
//! `[frames, imus, 3]`, what numpy's C order gives); `valid[k * imu_count + i]` says whether
//! IMU i has a sample in frame k (all valid when absent); time is `t_ns[k]`, or
//! `round(k * 1e9 / rate_hz)` when no stamps are given.
//!
//! # Examples
//! ```
//! use mimu_io::memory::MemoryLog;
//! use mimu_io::{Frame, FrameReader, GyroUnit};
//! let gyro = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0];
//! let mut log = MemoryLog::new(&gyro, 2, GyroUnit::DegPerS, 200.0, None, None).unwrap();
//! let mut frame = Frame::for_meta(log.meta());
//! assert!(log.next_frame(&mut frame).unwrap());
//! assert_eq!(frame.gyro, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
//! assert!(log.next_frame(&mut frame).unwrap());
//! assert_eq!(frame.t_ns, 5_000_000);
//! assert!(!log.next_frame(&mut frame).unwrap());
//! ```
use std::path::Path;

use crate::error::{Error, Location, Reason, Result};
use crate::frame::{Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};

/// The name errors give the arrays (there is no file).
pub const NAME: &str = "arrays";

/// Frames borrowed from arrays in memory (see the module documentation).
#[derive(Debug)]
pub struct MemoryLog<'a> {
    meta: LogMeta,
    gyro: &'a [f64],
    valid: Option<&'a [bool]>,
    t_ns: Option<&'a [i64]>,
    rate_hz: f64,
    frames: usize,
    next: usize,
    invalid: u64,
}

fn invalid(message: String) -> Error {
    Error::content(Path::new(NAME), Location::File, Reason::Invalid(message))
}

impl<'a> MemoryLog<'a> {
    /// A log of `gyro.len() / (3 imu_count)` frames at `rate_hz` (its nominal rate) in `unit`.
    /// Fails when the lengths do not fit together, the rate is not positive, or the stamps do
    /// not increase.
    pub fn new(
        gyro: &'a [f64],
        imu_count: usize,
        unit: GyroUnit,
        rate_hz: f64,
        t_ns: Option<&'a [i64]>,
        valid: Option<&'a [bool]>,
    ) -> Result<Self> {
        if imu_count == 0 || !gyro.len().is_multiple_of(3 * imu_count) {
            return Err(invalid(format!(
                "{} gyro values are not whole frames of {imu_count} IMUs x 3 axes",
                gyro.len()
            )));
        }
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(invalid(format!("rate_hz {rate_hz} Hz must be positive")));
        }
        let frames = gyro.len() / (3 * imu_count);
        if let Some(t) = t_ns {
            if t.len() != frames {
                return Err(invalid(format!(
                    "{} time stamps for {frames} frames",
                    t.len()
                )));
            }
            if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
                return Err(Error::content(
                    Path::new(NAME),
                    Location::File,
                    Reason::NonMonotonicTime {
                        previous_s: t[k] as f64 * 1e-9,
                        t_s: t[k + 1] as f64 * 1e-9,
                    },
                ));
            }
        }
        if let Some(v) = valid
            && v.len() != frames * imu_count
        {
            return Err(invalid(format!(
                "{} validity flags for {frames} frames of {imu_count} IMUs",
                v.len()
            )));
        }
        Ok(MemoryLog {
            meta: LogMeta {
                format: Format::Memory,
                imu_count,
                gyro_unit: unit,
                accel_unit: None,
                nominal_rate_hz: Some(rate_hz),
                imu_names: (0..imu_count).map(|i| format!("imu{i}")).collect(),
                time_note: Some(match t_ns {
                    Some(_) => "time stamps given with the arrays".to_string(),
                    None => format!("frame k at k / {rate_hz} Hz"),
                }),
                interpolated: false,
                notes: Vec::new(),
            },
            gyro,
            valid,
            t_ns,
            rate_hz,
            frames,
            next: 0,
            invalid: 0,
        })
    }

    /// The log with these IMU names instead of `imu0`, `imu1`, ... (Kalibr chains match IMUs
    /// by name). The number of names must be the number of IMUs.
    pub fn with_names(mut self, names: Vec<String>) -> Result<Self> {
        if names.len() != self.meta.imu_count {
            return Err(invalid(format!(
                "{} IMU names for {} IMUs",
                names.len(),
                self.meta.imu_count
            )));
        }
        self.meta.imu_names = names;
        Ok(self)
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }
}

impl FrameReader for MemoryLog<'_> {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }

    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let k = self.next;
        if k >= self.frames {
            return Ok(false);
        }
        let n = self.meta.imu_count;
        frame.gyro.resize(n, [0.0; 3]);
        frame.valid.resize(n, true);
        frame.accel.clear();
        let row = &self.gyro[k * n * 3..(k + 1) * n * 3];
        for (g, c) in frame.gyro.iter_mut().zip(row.chunks_exact(3)) {
            *g = [c[0], c[1], c[2]];
        }
        match self.valid {
            Some(v) => {
                frame.valid.copy_from_slice(&v[k * n..(k + 1) * n]);
                self.invalid += frame.valid.iter().filter(|&&v| !v).count() as u64;
            }
            None => frame.valid.fill(true),
        }
        frame.t_ns = match self.t_ns {
            Some(t) => t[k],
            None => (k as f64 * 1e9 / self.rate_hz).round() as i64,
        };
        self.next += 1;
        Ok(true)
    }

    fn stats(&self) -> ReadStats {
        let samples = self.next as u64 * self.meta.imu_count as u64;
        ReadStats {
            frames: self.next as u64,
            exact: samples - self.invalid,
            invalid: self.invalid,
            ..ReadStats::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_validity_and_bad_shapes() {
        let g = [0.0; 12];
        let t = [10, 20];
        let v = [true, false, true, true];
        let mut log = MemoryLog::new(&g, 2, GyroUnit::RadPerS, 100.0, Some(&t), Some(&v)).unwrap();
        let mut f = Frame::default();
        assert!(log.next_frame(&mut f).unwrap());
        assert_eq!((f.t_ns, f.valid.clone()), (10, vec![true, false]));
        assert!(log.next_frame(&mut f).unwrap());
        assert_eq!(f.t_ns, 20);
        assert!(!log.next_frame(&mut f).unwrap());
        assert_eq!(log.stats().invalid, 1);
        assert!(MemoryLog::new(&g[..11], 2, GyroUnit::DegPerS, 100.0, None, None).is_err());
        assert!(MemoryLog::new(&g, 2, GyroUnit::DegPerS, 0.0, None, None).is_err());
        let e = MemoryLog::new(&g, 2, GyroUnit::DegPerS, 100.0, Some(&[20, 20]), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not after"), "{e}");
        assert!(MemoryLog::new(&g, 2, GyroUnit::DegPerS, 100.0, None, Some(&v[..3])).is_err());
        let named = MemoryLog::new(&g, 2, GyroUnit::DegPerS, 100.0, None, None).unwrap();
        assert!(named.with_names(vec!["a".into()]).is_err());
    }
}
