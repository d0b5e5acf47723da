//! Format detection and opening a log as a stream of frames.
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::csv_array::{self, ArrayCsvReader, ReadOptions};
use crate::error::{Error, Location, Reason, Result};
use crate::frame::{Format, FrameReader, GyroUnit};
use crate::per_imu::{self, PerImuCsv, SampleStream};
use crate::{mcap_imu, openshoe, ros1_bag, ros2_bag};

/// Bytes looked at to detect a format.
const HEAD: usize = 8192;

/// Detects the format of one file from its first bytes, or of a directory: a ROS 2 bag when it
/// has a `metadata.yaml` (an error otherwise). A `metadata.yaml` itself is its bag.
pub fn detect(path: &Path) -> Result<Format> {
    if path.is_dir() {
        if ros2_bag::is_bag_dir(path) {
            return Ok(Format::Ros2Bag);
        }
        return Err(Error::content(
            path,
            Location::File,
            Reason::Invalid(format!(
                "a directory, not a log (no {}: not a ROS 2 bag)",
                ros2_bag::METADATA
            )),
        ));
    }
    if path.file_name().is_some_and(|n| n == ros2_bag::METADATA) {
        return Ok(Format::Ros2Bag);
    }
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut head = vec![0u8; HEAD];
    let mut n = 0;
    while n < HEAD {
        let k = file.read(&mut head[n..]).map_err(|e| Error::io(path, e))?;
        if k == 0 {
            break;
        }
        n += k;
    }
    head.truncate(n);
    if head.is_empty() {
        return Err(Error::content(path, Location::File, Reason::Empty));
    }
    if head.starts_with(mcap_imu::MAGIC) {
        return Ok(Format::Mcap);
    }
    if head.starts_with(ros1_bag::MAGIC_ANY_VERSION) {
        return Ok(Format::Ros1Bag);
    }
    if head.starts_with(ros2_bag::SQLITE_MAGIC) {
        return Ok(Format::Ros2Bag);
    }
    if crate::mimu_log_stream::detect(&head) {
        return Ok(Format::MimuLog);
    }
    if openshoe::detect(&head) {
        return Ok(Format::OpenShoe);
    }
    let unknown = |why: String| Error::content(path, Location::File, Reason::UnknownFormat(why));
    // Text: cut at the last full line of the head (a multi-byte char may be split at the end).
    let text = match std::str::from_utf8(&head) {
        Ok(t) => t,
        Err(e) if e.error_len().is_none() => {
            std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or("")
        }
        Err(_) => {
            return Err(unknown(
                "binary content that is neither MCAP, a ROS bag, a mimu log nor OpenShoe packets"
                    .into(),
            ));
        }
    };
    for line in text.lines() {
        let line = line.trim_start_matches('\u{feff}').trim();
        if line.is_empty() {
            continue;
        }
        if line.starts_with('#') && crate::text::comment_setting(line.as_bytes()).is_some() {
            continue;
        }
        if let Some(format) = per_imu::header_format(line) {
            return Ok(format);
        }
        if csv_array::header_matches(line.trim_start_matches('#')) {
            return Ok(if line.contains("imu0") {
                Format::ArrayCsv
            } else {
                Format::SampleIndexCsv
            });
        }
        if line.starts_with('#') {
            continue;
        }
        let shown: String = line.chars().take(80).collect();
        return Err(unknown(format!(
            "the header `{shown}` names no time column and three gyro axes (t/time/timestamp and \
             gx,gy,gz / gyro_x.. / wx.. / w_RS_S_x.. / angular_velocity_x.. / imu0.gx..)"
        )));
    }
    Err(Error::content(path, Location::File, Reason::NoData))
}

/// Opens one or more files as one array log.
///
/// One file: any format (a per-IMU CSV alone is an array of one; an MCAP, a ROS 2 bag (its
/// directory, its `metadata.yaml` or one `.db3`) or a ROS 1 bag gives one IMU per IMU topic, or
/// per topic of [`ReadOptions::topics`]). Several files: one per IMU, each a ROS-style or EuRoC CSV, put on
/// a common grid (see [`GridReader`](crate::grid::GridReader)).
pub fn open_log(paths: &[PathBuf], options: &ReadOptions) -> Result<Box<dyn FrameReader>> {
    let Some(first) = paths.first() else {
        return Err(Error::content(
            Path::new("(no input)"),
            Location::File,
            Reason::Invalid("no log given".into()),
        ));
    };
    let topics_in = |format: Format| {
        let ros = matches!(format, Format::Mcap | Format::Ros2Bag | Format::Ros1Bag);
        if options.topics.is_empty() || ros {
            return Ok(());
        }
        Err(Error::content(
            first,
            Location::File,
            Reason::Invalid(format!(
                "is a {format}: topics are chosen in a ROS log (MCAP, ROS 2 or ROS 1 bag)"
            )),
        ))
    };
    if paths.len() == 1 {
        let format = detect(first)?;
        topics_in(format)?;
        return match format {
            Format::ArrayCsv | Format::SampleIndexCsv | Format::RosCsv | Format::Euroc => {
                Ok(Box::new(ArrayCsvReader::open(first, options)?))
            }
            Format::OpenShoe => {
                let reader = openshoe::OpenShoeReader::open(first)?;
                reject_unit_override(first, options, format, GyroUnit::DegPerS)?;
                Ok(Box::new(reader))
            }
            Format::MimuLog => {
                reject_unit_override(first, options, format, GyroUnit::DegPerS)?;
                Ok(Box::new(crate::mimu_log_stream::MimuLogReader::open(
                    first,
                )?))
            }
            Format::Mcap => {
                reject_unit_override(first, options, format, GyroUnit::RadPerS)?;
                let streams = mcap_imu::open_topics(first, &options.topics)?;
                grid(streams, Format::Mcap, options)
            }
            Format::Ros2Bag => {
                reject_unit_override(first, options, format, GyroUnit::RadPerS)?;
                let streams = ros2_bag::open_topics(first, &options.topics)?;
                grid(streams, Format::Ros2Bag, options)
            }
            Format::Ros1Bag => {
                reject_unit_override(first, options, format, GyroUnit::RadPerS)?;
                let streams = ros1_bag::open_topics(first, &options.topics)?;
                grid(streams, Format::Ros1Bag, options)
            }
            // detect() never says so; arrays in memory are read by memory::MemoryLog
            Format::Memory => Err(Error::content(
                first,
                Location::File,
                Reason::UnknownFormat(format.to_string()),
            )),
        };
    }
    topics_in(Format::RosCsv)?;
    let mut streams: Vec<Box<dyn SampleStream>> = Vec::new();
    let mut format = None;
    for path in paths {
        let f = detect(path)?;
        if !matches!(f, Format::RosCsv | Format::Euroc) {
            return Err(Error::content(
                path,
                Location::File,
                Reason::Invalid(format!(
                    "is a {f}; several files must be one IMU's CSV each (with a time column)"
                )),
            ));
        }
        format.get_or_insert(f);
        streams.push(Box::new(PerImuCsv::open(path, options)?));
    }
    grid(streams, format.unwrap_or(Format::RosCsv), options)
}

fn reject_unit_override(
    path: &Path,
    options: &ReadOptions,
    format: Format,
    unit: GyroUnit,
) -> Result<()> {
    if options.gyro_unit.is_some_and(|u| u != unit) {
        return Err(Error::content(
            path,
            Location::File,
            Reason::Invalid(format!(
                "a {format} is in {unit} by definition; --gyro-unit cannot change it"
            )),
        ));
    }
    Ok(())
}

/// Joins the single-IMU streams of a log into frames (see [`crate::merge::align`]): as they are
/// when they share stamps, else on a common grid.
fn grid(
    streams: Vec<Box<dyn SampleStream>>,
    format: Format,
    options: &ReadOptions,
) -> Result<Box<dyn FrameReader>> {
    crate::merge::align(streams, format, options)
}
