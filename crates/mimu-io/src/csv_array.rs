//! The mimu array CSV (`t,imu0.gx,imu0.gy,imu0.gz,imu1.gx,...`, optional `imuI.ax/ay/az`) and the
//! single-IMU sample-index CSV (`n_samples,gyr_x,gyr_y,gyr_z,acc_x,...`, as imucal writes it).
//!
//! `t` is in seconds. Comment lines start with `#`; `# gyro_unit=deg/s|rad/s`, `# rate_hz=200` and
//! `# accel_unit=m/s^2|g` set the units and the nominal rate. An IMU whose three gyro cells are
//! empty has no sample at that time (it is marked invalid, never invented).
use std::path::Path;

use crate::error::{Reason, Result};
use crate::frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
use crate::text::{LineReader, comment_setting, is_comment_or_blank, parse_f64, parse_i64};

/// Options shared by the readers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// Overrides the gyro unit the file states (or the format's default).
    pub gyro_unit: Option<GyroUnit>,
    /// Sample rate [Hz]: needed by sample-index logs; sets the grid of per-IMU logs.
    pub rate_hz: Option<f64>,
    /// Largest gap [s] between two samples of one IMU that may be interpolated across on the grid
    /// (default: 2.5 grid periods).
    pub max_gap_s: Option<f64>,
    /// The topics of a ROS log (MCAP, ROS 2 or ROS 1 bag) to read, one IMU each, in this order;
    /// empty: every `sensor_msgs/Imu` / `sensor_msgs/msg/Imu` topic.
    pub topics: Vec<String>,
}

#[derive(Debug, Clone, Copy)]
enum Column {
    Time,
    SampleIndex,
    Gyro(usize, usize),
    Accel(usize, usize),
}

/// Streaming reader of the array CSV and the sample-index CSV.
pub struct ArrayCsvReader {
    lines: LineReader,
    meta: LogMeta,
    columns: Vec<Column>,
    names: Vec<String>,
    pending: Option<Frame>,
    last_t_s: Option<f64>,
    rate_hz: Option<f64>,
    stats: ReadStats,
    seen: Vec<[bool; 3]>,
}

fn channel_index(name: &str) -> Option<(bool, usize)> {
    match name {
        "gx" | "wx" => Some((true, 0)),
        "gy" | "wy" => Some((true, 1)),
        "gz" | "wz" => Some((true, 2)),
        "ax" => Some((false, 0)),
        "ay" => Some((false, 1)),
        "az" => Some((false, 2)),
        _ => None,
    }
}

fn parse_column(name: &str) -> Option<Column> {
    let name = name.trim();
    match name {
        "t" | "t_s" | "time" => return Some(Column::Time),
        "n_samples" | "sample" => return Some(Column::SampleIndex),
        "gyr_x" => return Some(Column::Gyro(0, 0)),
        "gyr_y" => return Some(Column::Gyro(0, 1)),
        "gyr_z" => return Some(Column::Gyro(0, 2)),
        "acc_x" => return Some(Column::Accel(0, 0)),
        "acc_y" => return Some(Column::Accel(0, 1)),
        "acc_z" => return Some(Column::Accel(0, 2)),
        _ => {}
    }
    let rest = name.strip_prefix("imu")?;
    let (index, channel) = rest.split_once('.')?;
    let index: usize = index.parse().ok()?;
    let (is_gyro, axis) = channel_index(channel)?;
    Some(if is_gyro {
        Column::Gyro(index, axis)
    } else {
        Column::Accel(index, axis)
    })
}

/// Whether a header line is one this reader understands.
pub fn header_matches(header: &str) -> bool {
    let mut has_time = false;
    let mut has_gyro = false;
    for name in header.split(',') {
        match parse_column(name) {
            Some(Column::Time | Column::SampleIndex) => has_time = true,
            Some(Column::Gyro(..)) => has_gyro = true,
            Some(Column::Accel(..)) => {}
            None => return false,
        }
    }
    has_time && has_gyro
}

impl ArrayCsvReader {
    /// Opens an array CSV (or sample-index CSV) and reads its header and first row.
    pub fn open(path: &Path, options: &ReadOptions) -> Result<Self> {
        let mut lines = LineReader::open(path)?;
        let mut gyro_unit = None;
        let mut accel_unit = AccelUnit::MPerS2;
        let mut rate_hz = None;
        let mut header = None;
        let mut any_line = false;
        while let Some(line) = lines.next_line()? {
            any_line = true;
            if let Some((key, value)) = comment_setting(line) {
                let (key, value) = (key.to_string(), value.to_string());
                match key.as_str() {
                    "gyro_unit" => {
                        gyro_unit = Some(
                            value
                                .parse::<GyroUnit>()
                                .map_err(|e| lines.error(Reason::Invalid(e)))?,
                        )
                    }
                    "accel_unit" => {
                        accel_unit = match value.as_str() {
                            "g" => AccelUnit::G,
                            "m/s^2" | "m/s2" => AccelUnit::MPerS2,
                            other => {
                                return Err(lines.error(Reason::Invalid(format!(
                                    "unknown accel unit `{other}` (use m/s^2 or g)"
                                ))));
                            }
                        }
                    }
                    "rate_hz" => {
                        let r: f64 = value.parse().map_err(|_| {
                            lines.error(Reason::Invalid(format!(
                                "rate_hz `{value}` is not a number"
                            )))
                        })?;
                        if !(r.is_finite() && r > 0.0) {
                            return Err(lines.error(Reason::Invalid(format!(
                                "rate_hz {r} Hz must be positive"
                            ))));
                        }
                        rate_hz = Some(r);
                    }
                    _ => {}
                }
                continue;
            }
            if is_comment_or_blank(line) {
                continue;
            }
            header = Some(String::from_utf8_lossy(line).into_owned());
            break;
        }
        let header = match header {
            Some(h) => h,
            None if !any_line => return Err(lines.error(Reason::Empty)),
            None => return Err(lines.error(Reason::NoData)),
        };
        let mut columns = Vec::new();
        let mut names = Vec::new();
        for name in header.split(',') {
            let column = parse_column(name).ok_or_else(|| {
                lines.error(Reason::BadHeader(format!(
                    "unknown column `{}` (expected t, imuI.gx/gy/gz, imuI.ax/ay/az)",
                    name.trim()
                )))
            })?;
            columns.push(column);
            names.push(name.trim().to_string());
        }
        let time_columns = columns
            .iter()
            .filter(|c| matches!(c, Column::Time | Column::SampleIndex))
            .count();
        if time_columns != 1 {
            return Err(lines.error(Reason::BadHeader(
                "exactly one time column (`t` in s or `n_samples`) is needed".into(),
            )));
        }
        let sample_index = columns.iter().any(|c| matches!(c, Column::SampleIndex));
        let imu_count = columns
            .iter()
            .filter_map(|c| match c {
                Column::Gyro(i, _) | Column::Accel(i, _) => Some(*i + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        let mut gyro_seen = vec![[false; 3]; imu_count];
        let mut accel_seen = vec![[false; 3]; imu_count];
        for c in &columns {
            let (seen, i, a) = match *c {
                Column::Gyro(i, a) => (&mut gyro_seen, i, a),
                Column::Accel(i, a) => (&mut accel_seen, i, a),
                _ => continue,
            };
            if seen[i][a] {
                return Err(
                    lines.error(Reason::BadHeader(format!("imu{i} axis {a} appears twice")))
                );
            }
            seen[i][a] = true;
        }
        for (i, g) in gyro_seen.iter().enumerate() {
            if g != &[true; 3] {
                return Err(lines.error(Reason::BadHeader(format!(
                    "imu{i} needs all of gx, gy, gz (IMUs are numbered from 0 without holes)"
                ))));
            }
        }
        let any_accel = accel_seen.iter().any(|a| a.iter().any(|&s| s));
        if any_accel && accel_seen.iter().any(|a| a != &[true; 3]) {
            return Err(lines.error(Reason::BadHeader(
                "accelerometer columns must be complete (ax, ay, az) for every IMU or absent"
                    .into(),
            )));
        }
        let rate_hz = options.rate_hz.or(rate_hz);
        if sample_index && rate_hz.is_none() {
            return Err(lines.error(Reason::Invalid(
                "a log indexed by sample number needs the sample rate (--rate-hz)".into(),
            )));
        }
        let default_unit = GyroUnit::DegPerS;
        let meta = LogMeta {
            format: if sample_index {
                Format::SampleIndexCsv
            } else {
                Format::ArrayCsv
            },
            imu_count,
            gyro_unit: options.gyro_unit.or(gyro_unit).unwrap_or(default_unit),
            accel_unit: any_accel.then_some(accel_unit),
            nominal_rate_hz: rate_hz,
            imu_names: (0..imu_count).map(|i| format!("imu{i}")).collect(),
        };
        let mut reader = ArrayCsvReader {
            lines,
            columns,
            names,
            pending: None,
            last_t_s: None,
            rate_hz,
            stats: ReadStats::default(),
            seen: vec![[false; 3]; imu_count],
            meta,
        };
        let mut first = Frame::for_meta(&reader.meta);
        if !reader.read_row(&mut first)? {
            return Err(reader.lines.error(Reason::NoData));
        }
        reader.pending = Some(first);
        Ok(reader)
    }

    fn read_row(&mut self, frame: &mut Frame) -> Result<bool> {
        loop {
            if !self.lines.advance()? {
                return Ok(false);
            }
            if !is_comment_or_blank(self.lines.current()) {
                break;
            }
        }
        parse_row(
            self.lines.current(),
            &self.columns,
            &self.names,
            self.rate_hz,
            frame,
            &mut self.seen,
        )
        .map_err(|r| self.lines.error(r))?;
        if let Some(prev) = self.last_t_s
            && frame.t_s <= prev
        {
            return Err(self.lines.error(Reason::NonMonotonicTime {
                previous_s: prev,
                t_s: frame.t_s,
            }));
        }
        self.last_t_s = Some(frame.t_s);
        Ok(true)
    }
}

fn parse_row(
    line: &[u8],
    columns: &[Column],
    names: &[String],
    rate_hz: Option<f64>,
    frame: &mut Frame,
    seen: &mut [[bool; 3]],
) -> std::result::Result<(), Reason> {
    let mut count = 0;
    for s in seen.iter_mut() {
        *s = [false; 3];
    }
    for (k, cell) in line.split(|&b| b == b',').enumerate() {
        count += 1;
        let Some(column) = columns.get(k) else {
            continue;
        };
        match *column {
            Column::Time => frame.t_s = parse_f64(cell, k + 1, &names[k])?,
            Column::SampleIndex => {
                let n = parse_i64(cell, k + 1, &names[k])?;
                frame.t_s = n as f64 / rate_hz.unwrap_or(1.0);
            }
            Column::Gyro(i, a) => {
                if cell.trim_ascii().is_empty() {
                    seen[i][a] = true;
                    frame.gyro[i][a] = 0.0;
                } else {
                    frame.gyro[i][a] = parse_f64(cell, k + 1, &names[k])?;
                }
            }
            Column::Accel(i, a) => {
                if cell.trim_ascii().is_empty() {
                    frame.accel[i][a] = 0.0;
                } else {
                    frame.accel[i][a] = parse_f64(cell, k + 1, &names[k])?;
                }
            }
        }
    }
    if count != columns.len() {
        return Err(Reason::ColumnCount {
            expected: columns.len(),
            found: count,
        });
    }
    for (i, s) in seen.iter().enumerate() {
        frame.valid[i] = match s {
            [false, false, false] => true,
            [true, true, true] => false,
            _ => {
                return Err(Reason::Invalid(format!(
                    "imu{i}: some gyro cells are empty and some are not"
                )));
            }
        };
    }
    Ok(())
}

impl FrameReader for ArrayCsvReader {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }

    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        if let Some(first) = self.pending.take() {
            *frame = first;
        } else if !self.read_row(frame)? {
            return Ok(false);
        }
        self.stats.frames += 1;
        let invalid = frame.valid.iter().filter(|v| !**v).count() as u64;
        self.stats.invalid += invalid;
        self.stats.exact += frame.valid.len() as u64 - invalid;
        Ok(true)
    }

    fn stats(&self) -> ReadStats {
        self.stats.clone()
    }

    fn bytes_read(&self) -> u64 {
        self.lines.bytes_read()
    }

    fn bytes_total(&self) -> u64 {
        self.lines.bytes_total()
    }
}
