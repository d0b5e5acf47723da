//! The clip level of a gyro, for counting saturated samples in `mimu info`.
//!
//! A 16-bit gyro clips at +-32767 LSB, which is `32767 / sensitivity`, a little below its
//! nominal full scale: an MPU9150 at +-2000 deg/s (16.4 LSB per deg/s) clips at 1997.99 deg/s.
//! A sample counts as saturated when its magnitude is within half an LSB of the clip level, or
//! beyond it. The full scale comes from `--full-scale-dps`, else the binary log's header, else
//! the MPU9150's +-2000 deg/s (the paper's setting); the sensitivity from `--lsb-per-dps`, else
//! the MPU9150's for that full scale (131, 65.5, 32.8, 16.4), else 32768 / full scale.
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result, fail};
use mimu_io::{Format, GyroUnit};

/// Largest ADC word of a 16-bit gyro, LSB.
pub const MAX_WORD_LSB: f64 = 32767.0;

/// The full scale assumed when neither the log nor an option states it, deg/s.
pub const DEFAULT_FULL_SCALE_DPS: f64 = 2000.0;

/// Where a gyro clips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipLevel {
    /// Nominal full scale, deg/s.
    pub full_scale_dps: f64,
    /// Sensitivity, LSB per deg/s.
    pub lsb_per_dps: f64,
    /// Where the full scale comes from (for the report).
    pub source: &'static str,
}

impl ClipLevel {
    /// The clip level, deg/s: 32767 LSB.
    pub fn clip_dps(&self) -> f64 {
        MAX_WORD_LSB / self.lsb_per_dps
    }

    /// Magnitudes at or above this count as saturated, in `unit`: half an LSB below the clip.
    pub fn threshold(&self, unit: GyroUnit) -> f64 {
        (MAX_WORD_LSB - 0.5) / self.lsb_per_dps * GyroUnit::DegPerS.factor_to(unit)
    }
}

/// The MPU9150's gyro sensitivity for a full scale, LSB per deg/s.
fn mpu9150_lsb_per_dps(full_scale_dps: f64) -> Option<f64> {
    let fs = full_scale_dps.round();
    if (fs - full_scale_dps).abs() > 1e-9 || !(1.0..=65535.0).contains(&fs) {
        return None;
    }
    // the table is f32 with one decimal (131, 65.5, 32.8, 16.4): exact in f64 after rounding
    mimu_log::gyro_lsb_per_dps(fs as u16).map(|l| (f64::from(l) * 10.0).round() / 10.0)
}

/// The full scale stated in a mimu binary log's header, deg/s.
fn header_full_scale_dps(path: &Path) -> Result<Option<f64>> {
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(1 << 16).read_to_end(&mut head))
        .map_err(|e| Error::Io(mimu_io::Error::io(path, e)))?;
    Ok(mimu_log::Header::decode(&head)
        .ok()
        .map(|(h, _)| f64::from(h.gyro_full_scale_dps)))
}

/// The clip level for a log read as `format` from `path` (`None`: several files).
pub fn clip_level(
    full_scale_dps: Option<f64>,
    lsb_per_dps: Option<f64>,
    format: Format,
    path: Option<&Path>,
) -> Result<ClipLevel> {
    let (fs, source) = match (full_scale_dps, format, path) {
        (Some(fs), _, _) => (fs, "--full-scale-dps"),
        (None, Format::MimuLog, Some(p)) => match header_full_scale_dps(p)? {
            Some(fs) => (fs, "the log's header"),
            None => (DEFAULT_FULL_SCALE_DPS, "assumed"),
        },
        _ => (DEFAULT_FULL_SCALE_DPS, "assumed"),
    };
    if !(fs.is_finite() && fs > 0.0) {
        fail!("--full-scale-dps {fs} deg/s must be positive");
    }
    let lsb = match lsb_per_dps {
        Some(l) if l.is_finite() && l > 0.0 => l,
        Some(l) => fail!("--lsb-per-dps {l} must be positive"),
        None => mpu9150_lsb_per_dps(fs).unwrap_or((MAX_WORD_LSB + 1.0) / fs),
    };
    Ok(ClipLevel {
        full_scale_dps: fs,
        lsb_per_dps: lsb,
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_mpu9150_at_2000_dps_clips_at_1997_99() {
        let c = clip_level(None, None, Format::ArrayCsv, None).unwrap();
        assert!((c.clip_dps() - 32767.0 / 16.4).abs() < 1e-9);
        assert!((c.clip_dps() - 1997.99).abs() < 0.005);
        let t = c.threshold(GyroUnit::DegPerS);
        assert!(t < 1997.99 && t > 1997.9);
        let rad = c.threshold(GyroUnit::RadPerS);
        assert!((rad - t.to_radians()).abs() < 1e-12);
        let c = clip_level(Some(250.0), None, Format::ArrayCsv, None).unwrap();
        assert_eq!(c.lsb_per_dps, 131.0);
        let c = clip_level(Some(2000.0), None, Format::ArrayCsv, None).unwrap();
        assert_eq!(c.lsb_per_dps, 16.4);
        let c = clip_level(Some(300.0), None, Format::ArrayCsv, None).unwrap();
        assert!((c.clip_dps() - 300.0 * 32767.0 / 32768.0).abs() < 1e-9);
    }
}
