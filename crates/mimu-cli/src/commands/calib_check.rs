//! The calibration-against-log check of [`mimu::calib_check`], with its note printed.
use std::path::Path;

pub use mimu::calib_check::LogRate;
use mimu_io::{Calibration, GyroUnit};

use super::log_input::LogArgs;
use crate::messages::message;

/// The log's rate ([`mimu::calib_check::log_rate`]: the log is opened once more only when it
/// states no rate).
pub fn log_rate(log: &LogArgs, nominal_hz: Option<f64>) -> anyhow::Result<Option<LogRate>> {
    let (paths, options) = (log.paths()?, log.options()?);
    Ok(mimu::calib_check::log_rate(nominal_hz, || {
        Ok(mimu_io::open_log(&paths, &options)?)
    })?)
}

/// [`mimu::calib_check::check`], the unit note on stderr.
pub fn check(
    calib: &Calibration,
    path: &Path,
    log_name: &str,
    rate: Option<LogRate>,
    unit: GyroUnit,
) -> anyhow::Result<()> {
    if let Some(note) = mimu::calib_check::check(calib, path, log_name, rate, unit)? {
        message!("note: {note}");
    }
    Ok(())
}
