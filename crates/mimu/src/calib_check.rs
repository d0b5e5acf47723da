//! A calibration applied to a log must be for that log: its `rate_hz` within 1 % of the log's
//! rate (nominal, or measured from the stamps), else an error naming both rates; a different
//! `gyro_unit` is converted (biases and noise terms scaled by [`GyroUnit::factor_to`], which the
//! commands do where they apply the calibration) and said so on stderr.
use std::path::Path;

use mimu_io::{Calibration, Frame, FrameReader, GyroUnit};

use crate::error::{Result, fail};
use crate::methods::mean_rate_hz;

/// Largest relative difference between the calibration's rate and the log's.
pub const RATE_TOLERANCE: f64 = 0.01;

/// Frames read to measure the rate of a log that states none.
const RATE_FRAMES: usize = 2001;

/// The log's rate: where it comes from and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LogRate {
    /// The rate the log states (or its grid's rate).
    Nominal(f64),
    /// Measured from the time stamps: the mean rate of the first frames.
    Measured(f64),
}

impl LogRate {
    /// The rate, Hz.
    pub fn hz(self) -> f64 {
        match self {
            LogRate::Nominal(r) | LogRate::Measured(r) => r,
        }
    }

    fn how(self) -> &'static str {
        match self {
            LogRate::Nominal(_) => "nominal",
            LogRate::Measured(_) => "measured from its stamps",
        }
    }
}

/// The rate of a log: `nominal_hz` (the rate its metadata states), else the mean rate of its
/// first frames, read from a reader that `open` opens only then (the frames it reads are used
/// up).
pub fn log_rate(
    nominal_hz: Option<f64>,
    open: impl FnOnce() -> Result<Box<dyn FrameReader>>,
) -> Result<Option<LogRate>> {
    if let Some(r) = nominal_hz {
        return Ok(Some(LogRate::Nominal(r)));
    }
    let mut reader = open()?;
    if let Some(r) = reader.meta().nominal_rate_hz {
        return Ok(Some(LogRate::Nominal(r)));
    }
    let mut frame = Frame::for_meta(reader.meta());
    let mut t_s = Vec::with_capacity(RATE_FRAMES);
    let mut t0_ns = None;
    while t_s.len() < RATE_FRAMES && reader.next_frame(&mut frame)? {
        // from integer stamps: epoch seconds as f64 lose 0.24 us
        let t0 = *t0_ns.get_or_insert(frame.t_ns);
        t_s.push((frame.t_ns - t0) as f64 * 1e-9);
    }
    Ok(mean_rate_hz(&t_s).map(LogRate::Measured))
}

/// Whether a log at `log_hz` may use a calibration made at `calib_hz`: within
/// [`RATE_TOLERANCE`] of it (a NaN rate never is).
pub fn rates_agree(calib_hz: f64, log_hz: f64) -> bool {
    (log_hz / calib_hz - 1.0).abs() <= RATE_TOLERANCE
}

/// Checks `calib` (read from `path`) against a log at `rate` whose gyro values are in `unit`:
/// an error if the rates differ by more than [`RATE_TOLERANCE`]; a note (returned) if the
/// units differ (the caller converts with `calib.gyro_unit.factor_to(unit)`).
pub fn check(
    calib: &Calibration,
    path: &Path,
    log_name: &str,
    rate: Option<LogRate>,
    unit: GyroUnit,
) -> Result<Option<String>> {
    if let Some(rate) = rate {
        let (c, l) = (calib.rate_hz, rate.hz());
        if !rates_agree(c, l) {
            fail!(
                "{}: the calibration is for {c} Hz but the log {log_name} is at {l:.6} Hz ({}): \
                 more than {} % apart; calibrate from a log at the same rate",
                path.display(),
                rate.how(),
                RATE_TOLERANCE * 100.0
            );
        }
    }
    Ok((calib.gyro_unit != unit).then(|| {
        format!(
            "calibration in {}, log in {unit}: calibration converted",
            calib.gyro_unit
        )
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calib(rate_hz: f64) -> Calibration {
        Calibration::parse(
            &format!(
                "rate_hz = {rate_hz}\ngyro_unit = \"deg/s\"\n[[imu]]\nindex = 0\nbias = [0, 0, 0]\narw = [0.01, 0.01, 0.01]\n"
            ),
            Path::new("c.toml"),
        )
        .unwrap()
    }

    #[test]
    fn rates_within_one_percent_pass_and_others_fail_naming_both() {
        let c = calib(200.0);
        let p = Path::new("c.toml");
        check(
            &c,
            p,
            "log",
            Some(LogRate::Measured(201.9)),
            GyroUnit::DegPerS,
        )
        .unwrap();
        check(&c, p, "log", None, GyroUnit::DegPerS).unwrap();
        let err = check(
            &c,
            p,
            "log",
            Some(LogRate::Nominal(100.0)),
            GyroUnit::DegPerS,
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("200 Hz") && err.contains("100.000000 Hz"),
            "{err}"
        );
        assert!(
            check(
                &c,
                p,
                "log",
                Some(LogRate::Measured(202.1)),
                GyroUnit::DegPerS
            )
            .is_err()
        );
    }

    #[test]
    fn the_mean_rate_reads_jittered_millisecond_stamps_right() {
        use crate::methods::mean_rate_hz;
        // 105 Hz stamped in whole ms: intervals of 9 and 10 ms, median 9 ms (111 Hz)
        let t: Vec<f64> = (0..2001)
            .map(|k| (k as f64 * 1000.0 / 105.0).round() * 1e-3)
            .collect();
        assert!((mean_rate_hz(&t).unwrap() - 105.0).abs() < 0.01);
        assert_eq!(mean_rate_hz(&[1.0]), None);
    }
}
