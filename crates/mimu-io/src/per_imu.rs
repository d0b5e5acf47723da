//! Single-IMU sample streams with nanosecond stamps: one CSV per IMU (any of the layouts
//! [`crate::csv_array`] reads, with a time column: ROS-style `t,gx,gy,gz,ax,ay,az`, EuRoC's
//! `imu0/data.csv`, `rostopic echo -p`, ...), as one [`SampleStream`] each.
use std::path::Path;

use crate::csv_array::{ArrayCsvReader, ReadOptions};
use crate::error::{Reason, Result};
use crate::frame::{Format, Frame, FrameReader, GyroUnit};
use crate::table::TimeSource;

/// One sample of one IMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuSample {
    /// Time stamp \[ns\].
    pub t_ns: i64,
    /// Angular rate `[x, y, z]` in the stream's gyro unit.
    pub gyro: [f64; 3],
    /// Specific force `[x, y, z]` [m/s^2] (zeros if the stream has none).
    pub accel: [f64; 3],
}

/// A time-ordered stream of samples of one IMU.
pub trait SampleStream {
    /// A name for messages (file name or topic).
    fn name(&self) -> &str;
    /// Whether samples carry accelerometer values.
    fn has_accel(&self) -> bool;
    /// The unit of [`ImuSample::gyro`] (rad/s unless the stream says otherwise).
    fn gyro_unit(&self) -> GyroUnit {
        GyroUnit::RadPerS
    }
    /// The next sample, `None` at the end. Stamps strictly increase (an error otherwise).
    fn next_sample(&mut self) -> Result<Option<ImuSample>>;
    /// Bytes consumed so far (0 if unknown).
    fn bytes_read(&self) -> u64 {
        0
    }
    /// Total bytes (0 if unknown).
    fn bytes_total(&self) -> u64 {
        0
    }
}

/// Which single-IMU CSV flavour a header is, if any: a time column and the three gyro axes of
/// one IMU (no `imuN.` prefix).
///
/// # Examples
/// ```
/// use mimu_io::{Format, per_imu::header_format};
/// assert_eq!(header_format("t,gx,gy,gz,ax,ay,az"), Some(Format::RosCsv));
/// assert_eq!(header_format("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1]"), Some(Format::Euroc));
/// assert_eq!(header_format("t,imu0.gx,imu0.gy,imu0.gz"), None);
/// ```
pub fn header_format(header: &str) -> Option<Format> {
    let header = header.trim_start_matches('#');
    if !crate::csv_array::header_matches(header) || header.contains("imu0.") {
        return None;
    }
    Some(if header.contains("w_RS_S") {
        Format::Euroc
    } else {
        Format::RosCsv
    })
}

/// Streaming reader of one IMU's CSV as a sample stream.
pub struct PerImuCsv {
    reader: ArrayCsvReader,
    name: String,
    frame: Frame,
}

impl PerImuCsv {
    /// Opens the file and reads its header. It must hold one IMU and a time column.
    pub fn open(path: &Path, options: &ReadOptions) -> Result<Self> {
        let options = ReadOptions {
            rate_hz: None,
            ..options.clone()
        };
        let reader = ArrayCsvReader::open(path, &options)?;
        let bad =
            |why: String| crate::Error::content(path, crate::Location::File, Reason::Invalid(why));
        if reader.meta().imu_count != 1 {
            return Err(bad(format!(
                "holds {} IMUs; one file per IMU is expected here",
                reader.meta().imu_count
            )));
        }
        if matches!(reader.table().time_source(), TimeSource::None) {
            return Err(bad(
                "has no time column, so it cannot be aligned with other IMUs".into(),
            ));
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let frame = Frame::for_meta(reader.meta());
        Ok(PerImuCsv {
            reader,
            name,
            frame,
        })
    }

    /// The flavour of the file.
    pub fn format(&self) -> Format {
        self.reader.meta().format
    }

    /// The reader underneath (its meta carries the time note and assumed units).
    pub fn reader(&self) -> &ArrayCsvReader {
        &self.reader
    }
}

impl SampleStream for PerImuCsv {
    fn name(&self) -> &str {
        &self.name
    }

    fn has_accel(&self) -> bool {
        self.reader.meta().has_accel()
    }

    fn gyro_unit(&self) -> GyroUnit {
        self.reader.meta().gyro_unit
    }

    fn next_sample(&mut self) -> Result<Option<ImuSample>> {
        loop {
            if !self.reader.next_frame(&mut self.frame)? {
                return Ok(None);
            }
            if !self.frame.valid[0] {
                continue; // a row without this IMU's sample
            }
            return Ok(Some(ImuSample {
                t_ns: self.frame.t_ns,
                gyro: self.frame.gyro[0],
                accel: self.frame.accel.first().copied().unwrap_or([0.0; 3]),
            }));
        }
    }

    fn bytes_read(&self) -> u64 {
        self.reader.bytes_read()
    }

    fn bytes_total(&self) -> u64 {
        self.reader.bytes_total()
    }
}

/// A stream of samples held in memory (for tests of the readers that join streams).
#[cfg(test)]
pub(crate) struct VecStream(pub std::collections::VecDeque<ImuSample>);

#[cfg(test)]
impl SampleStream for VecStream {
    fn name(&self) -> &str {
        "vec"
    }
    fn has_accel(&self) -> bool {
        false
    }
    fn next_sample(&mut self) -> Result<Option<ImuSample>> {
        Ok(self.0.pop_front())
    }
}
