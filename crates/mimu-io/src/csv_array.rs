//! IMU logs in CSV, from any tool, read through the one [`TableReader`]: the mimu array CSV
//! (`t,imu0.gx,imu0.gy,imu0.gz,imu1.gx,...`), a single IMU under the names people use
//! (`gx`, `gyro_x`, `wx`, `w_RS_S_x`, `angular_velocity_x`, `field.angular_velocity.x`, ...;
//! see [`crate::table::names`]), EuRoC's `imu0/data.csv`, and imucal's sample-index CSV.
//!
//! - Time: integer nanoseconds, read exactly (see [`crate::table::time`]); its unit comes from
//!   `--time-unit`, the header, or the values of the column.
//! - Units: from the header (`gx [deg/s]`, `gx(rad/s)`, `gx_dps`, a units row) or a
//!   `# gyro_unit=deg/s|rad/s` / `# accel_unit=m/s^2|g` comment; `# rate_hz=200` sets the nominal
//!   rate. A file that states no gyro unit is taken as deg/s if it is a mimu array CSV or an
//!   imucal CSV (their documented units) and as rad/s otherwise (ROS, REP 103), and
//!   [`LogMeta::notes`] says it was assumed. An accelerometer column labelled with a rate unit,
//!   or a gyro column with an acceleration unit, is an error.
//! - An IMU whose three gyro cells are empty has no sample at that time (it is marked invalid,
//!   never invented).
use std::path::Path;

use crate::error::{Reason, Result};
use crate::frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
use crate::table::names::{Quantity, Role};
use crate::table::units::{TimeUnit, Unit};
use crate::table::{TableOptions, TableReader, TimeSource};

/// Options shared by the readers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// Overrides the gyro unit the file states (or the format's default).
    pub gyro_unit: Option<GyroUnit>,
    /// Sample rate \[Hz\]: needed by sample-index logs; sets the grid of per-IMU logs.
    pub rate_hz: Option<f64>,
    /// Largest gap \[s\] between two samples of one IMU that may be interpolated across on the grid
    /// (default: 2.5 grid periods).
    pub max_gap_s: Option<f64>,
    /// The unit of a CSV's time column, overriding the header and the values.
    pub time_unit: Option<TimeUnit>,
    /// Largest difference \[s\] between the stamps of the IMUs of one frame for them to count as
    /// sharing stamps (taken as they are, no grid); default [`crate::merge::DEFAULT_SYNC_TOLERANCE`]
    /// of the median sample interval.
    pub sync_tolerance_s: Option<f64>,
    /// The topics of a ROS log (MCAP, ROS 2 or ROS 1 bag) to read, one IMU each, in this order;
    /// empty: every `sensor_msgs/Imu` / `sensor_msgs/msg/Imu` topic.
    pub topics: Vec<String>,
}

#[derive(Debug, Clone, Copy)]
enum Slot {
    Gyro(usize, usize, f64),
    Accel(usize, usize, f64),
}

/// Streaming reader of IMU logs in CSV (one row per frame).
pub struct ArrayCsvReader {
    table: TableReader,
    meta: LogMeta,
    slots: Vec<(usize, Slot)>,
    sample_index: Option<usize>,
    period_ns: Option<f64>,
    stats: ReadStats,
    seen: Vec<[bool; 3]>,
    pending: Option<Frame>,
    tally: crate::stream_stats::StreamStats,
}

/// Whether a header line names IMU columns this reader understands (a time or sample column
/// and all three gyro axes of at least one IMU).
pub fn header_matches(header: &str) -> bool {
    let sep = crate::table::dialect::Separator::detect(header);
    let mut cells = Vec::new();
    crate::table::dialect::split(header.as_bytes(), sep, &mut cells);
    let mut time = false;
    let mut gyro = [false; 3];
    for r in cells {
        let (name, _) = crate::table::units::split_name_unit(&header[r]);
        match crate::table::names::role_of(&name) {
            Role::Time(_) | Role::SampleIndex => time = true,
            Role::Channel {
                quantity: Quantity::Gyro,
                axis,
                ..
            } => gyro[axis] = true,
            _ => {}
        }
    }
    time && gyro == [true; 3]
}

/// The gyro unit mimu assumes for a CSV whose header states none: its `# gyro_unit=` setting,
/// else deg/s for the mimu array CSV (`imuN.` columns) and imucal's CSV (`gyr_*` with a
/// sample counter), their documented units, else rad/s (ROS, REP 103).
pub fn assumed_gyro_unit(columns: &[crate::table::Column], setting: Option<&str>) -> GyroUnit {
    if let Some(u) = setting.and_then(|s| s.parse().ok()) {
        return u;
    }
    let array = columns
        .iter()
        .any(|c| matches!(c.role, Role::Channel { imu: Some(_), .. }));
    let imucal = columns.iter().any(|c| c.role == Role::SampleIndex)
        && columns
            .iter()
            .any(|c| c.name.to_ascii_lowercase().starts_with("gyr_"));
    if array || imucal {
        GyroUnit::DegPerS
    } else {
        GyroUnit::RadPerS
    }
}

fn parse_gyro_setting(value: &str) -> std::result::Result<GyroUnit, String> {
    value.parse::<GyroUnit>()
}

impl ArrayCsvReader {
    /// Opens a CSV log and reads its header and first row.
    pub fn open(path: &Path, options: &ReadOptions) -> Result<Self> {
        let mut table = TableReader::open(
            path,
            &TableOptions {
                time_unit: options.time_unit,
                time_as_text: false,
                ..TableOptions::default()
            },
        )?;
        let bad = |reason: Reason| crate::Error::content(path, crate::Location::File, reason);
        let header_error = |why: String| bad(Reason::BadHeader(why));
        let columns = table.columns().to_vec();
        let prefixed = columns
            .iter()
            .any(|c| matches!(c.role, Role::Channel { imu: Some(_), .. }));
        let unprefixed = columns
            .iter()
            .any(|c| matches!(c.role, Role::Channel { imu: None, .. }));
        if prefixed && unprefixed {
            return Err(header_error(
                "some IMU columns have an `imuN.` prefix and some do not".into(),
            ));
        }
        let sample_index = columns.iter().position(|c| c.role == Role::SampleIndex);
        let imu_count = columns
            .iter()
            .filter_map(|c| match c.role {
                Role::Channel { imu, .. } => Some(imu.unwrap_or(0) + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        if imu_count == 0 {
            let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
            return Err(header_error(format!(
                "no gyro columns among `{}` (names like gx, gyro_x, wx, w_RS_S_x, angular_velocity_x, imu0.gx)",
                names.join("`, `")
            )));
        }
        let is_array = prefixed;
        let is_imucal = sample_index.is_some()
            && columns
                .iter()
                .any(|c| c.name.to_ascii_lowercase().starts_with("gyr_"));
        let mut notes = Vec::new();
        let setting_gyro = match table.setting("gyro_unit") {
            Some(v) => Some(parse_gyro_setting(v).map_err(|e| bad(Reason::Invalid(e)))?),
            None => None,
        };
        let setting_accel = match table.setting("accel_unit") {
            Some("g") => Some(AccelUnit::G),
            Some("m/s^2" | "m/s2") => Some(AccelUnit::MPerS2),
            Some(other) => {
                return Err(bad(Reason::Invalid(format!(
                    "unknown accel unit `{other}` (use m/s^2 or g)"
                ))));
            }
            None => None,
        };
        // the log's gyro unit: forced, else the first stated, else the format's default
        let first_stated = columns.iter().find_map(|c| match (c.role, c.unit) {
            (
                Role::Channel {
                    quantity: Quantity::Gyro,
                    ..
                },
                Some(Unit::Gyro(u)),
            ) => Some(u),
            _ => None,
        });
        let gyro_unit = match (options.gyro_unit, setting_gyro.or(first_stated)) {
            (Some(u), _) => u,
            (None, Some(u)) => u,
            (None, None) => {
                let u = if is_array || is_imucal {
                    GyroUnit::DegPerS
                } else {
                    GyroUnit::RadPerS
                };
                notes.push(format!(
                    "the file states no gyro unit: {u} assumed ({}); --gyro-unit sets it",
                    if is_array || is_imucal {
                        "the unit of this CSV layout"
                    } else {
                        "the ROS convention"
                    }
                ));
                u
            }
        };
        let accel_unit = setting_accel.unwrap_or(AccelUnit::MPerS2);
        let mut slots = Vec::new();
        let mut gyro_seen = vec![[false; 3]; imu_count];
        let mut accel_seen = vec![[false; 3]; imu_count];
        for (k, c) in columns.iter().enumerate() {
            let Role::Channel {
                imu,
                quantity,
                axis,
            } = c.role
            else {
                continue;
            };
            let i = imu.unwrap_or(0);
            let seen = match quantity {
                Quantity::Gyro => &mut gyro_seen,
                Quantity::Accel => &mut accel_seen,
            };
            if seen[i][axis] {
                return Err(header_error(format!(
                    "column `{}`: imu{i} {} axis {} appears twice",
                    c.name,
                    if quantity == Quantity::Gyro {
                        "gyro"
                    } else {
                        "accelerometer"
                    },
                    ["x", "y", "z"][axis]
                )));
            }
            seen[i][axis] = true;
            let unknown = |what: &str| {
                header_error(format!(
                    "column `{}` is {what} but its unit `{}` is {}",
                    c.name,
                    c.unit_text.as_deref().unwrap_or(""),
                    match c.unit {
                        Some(u) => format!("{u}, not one for {what}"),
                        None => "not one mimu knows".into(),
                    }
                ))
            };
            let slot = match quantity {
                Quantity::Gyro => {
                    let from = match (c.unit, &c.unit_text) {
                        (Some(Unit::Gyro(u)), _) if options.gyro_unit.is_some_and(|o| o != u) => {
                            return Err(header_error(format!(
                                "column `{}` is in {u} by its header; --gyro-unit {} contradicts it",
                                c.name, gyro_unit
                            )));
                        }
                        (Some(Unit::Gyro(u)), _) => u,
                        (None, None) => setting_gyro.unwrap_or(gyro_unit),
                        _ => return Err(unknown("an angular rate")),
                    };
                    let factor = if options.gyro_unit.is_some() {
                        1.0
                    } else {
                        from.factor_to(gyro_unit)
                    };
                    Slot::Gyro(i, axis, factor)
                }
                Quantity::Accel => {
                    let factor = match (c.unit, &c.unit_text) {
                        (Some(Unit::Accel(u)), _) => accel_factor(u, accel_unit),
                        (None, None) => 1.0,
                        _ => return Err(unknown("a specific force")),
                    };
                    Slot::Accel(i, axis, factor)
                }
            };
            slots.push((k, slot));
        }
        for (i, g) in gyro_seen.iter().enumerate() {
            if g != &[true; 3] {
                return Err(header_error(format!(
                    "imu{i} needs all three gyro axes (x, y, z; IMUs are numbered from 0 without holes)"
                )));
            }
        }
        let any_accel = accel_seen.iter().any(|a| a.iter().any(|&s| s));
        if any_accel && accel_seen.iter().any(|a| a != &[true; 3]) {
            return Err(header_error(
                "accelerometer columns must be complete (x, y, z) for every IMU or absent".into(),
            ));
        }
        if !any_accel {
            slots.retain(|(_, s)| matches!(s, Slot::Gyro(..)));
        }
        let setting_rate = match table.setting("rate_hz") {
            Some(v) => {
                let r: f64 = v
                    .parse()
                    .map_err(|_| bad(Reason::Invalid(format!("rate_hz `{v}` is not a number"))))?;
                if !(r.is_finite() && r > 0.0) {
                    return Err(bad(Reason::Invalid(format!(
                        "rate_hz {r} Hz must be positive"
                    ))));
                }
                Some(r)
            }
            None => None,
        };
        let rate_hz = options.rate_hz.or(setting_rate);
        let has_time = !matches!(table.time_source(), TimeSource::None);
        let time_note = if has_time {
            table.time_source().describe(table.columns())
        } else if let Some(k) = sample_index {
            match rate_hz {
                Some(r) => format!(
                    "sample counter `{}` at {r} Hz (no time column)",
                    columns[k].name
                ),
                None => {
                    return Err(bad(Reason::Invalid(
                        "a log indexed by sample number needs the sample rate (--rate)".into(),
                    )));
                }
            }
        } else {
            match rate_hz {
                Some(r) => format!("row number at {r} Hz (no time column)"),
                None => {
                    return Err(bad(Reason::Invalid(
                        "no time column (t, time, timestamp, ...) and no sample counter: give the rate (--rate)"
                            .into(),
                    )));
                }
            }
        };
        let format = if sample_index.is_some() && !has_time {
            Format::SampleIndexCsv
        } else if is_array {
            Format::ArrayCsv
        } else if columns
            .iter()
            .any(|c| c.name.to_ascii_lowercase().starts_with("w_rs_s"))
        {
            Format::Euroc
        } else {
            Format::RosCsv
        };
        let file_name = path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let meta = LogMeta {
            format,
            imu_count,
            gyro_unit,
            accel_unit: any_accel.then_some(accel_unit),
            nominal_rate_hz: rate_hz,
            imu_names: if is_array {
                (0..imu_count).map(|i| format!("imu{i}")).collect()
            } else {
                vec![file_name.clone()]
            },
            time_note: Some(time_note),
            interpolated: false,
            notes,
        };
        // the blocks parse only the cells this reader takes
        let mut read: Vec<usize> = slots.iter().map(|&(k, _)| k).collect();
        read.extend(sample_index.filter(|_| !has_time));
        table.read_only(&read);
        let mut reader = ArrayCsvReader {
            table,
            slots,
            sample_index: if has_time { None } else { sample_index },
            period_ns: if has_time {
                None
            } else {
                rate_hz.map(|r| 1e9 / r)
            },
            stats: ReadStats::default(),
            seen: vec![[false; 3]; imu_count],
            pending: None,
            tally: crate::stream_stats::StreamStats::new(&file_name),
            meta,
        };
        let mut first = Frame::for_meta(&reader.meta);
        if !reader.read_row(&mut first)? {
            return Err(reader.table.error(Reason::NoData));
        }
        reader.pending = Some(first);
        Ok(reader)
    }

    /// The table underneath (columns, time source, settings).
    pub fn table(&self) -> &TableReader {
        &self.table
    }

    fn read_row(&mut self, frame: &mut Frame) -> Result<bool> {
        if !self.table.next_row()? {
            return Ok(false);
        }
        frame.t_ns = match (self.table.t_ns()?, self.sample_index, self.period_ns) {
            (Some(t), _, _) => t,
            (None, Some(k), Some(p)) => {
                let n = self.table.required(k)?;
                if n.fract() != 0.0 {
                    return Err(self.table.error(Reason::Invalid(format!(
                        "column {} (`{}`): sample number {n} is not a whole number",
                        k + 1,
                        self.table.columns()[k].name
                    ))));
                }
                (n * p).round() as i64
            }
            (None, _, Some(p)) => ((self.table.rows() - 1) as f64 * p).round() as i64,
            _ => 0,
        };
        for s in self.seen.iter_mut() {
            *s = [false; 3];
        }
        for &(k, slot) in &self.slots {
            let v = self.table.number(k)?;
            match slot {
                Slot::Gyro(i, a, f) => match v {
                    Some(v) => frame.gyro[i][a] = v * f,
                    None => {
                        self.seen[i][a] = true;
                        frame.gyro[i][a] = 0.0;
                    }
                },
                Slot::Accel(i, a, f) => frame.accel[i][a] = v.map_or(0.0, |v| v * f),
            }
        }
        for (i, s) in self.seen.iter().enumerate() {
            frame.valid[i] = match s {
                [false, false, false] => true,
                [true, true, true] => false,
                _ => {
                    return Err(self.table.error(Reason::Invalid(format!(
                        "imu{i}: some gyro cells are empty and some are not"
                    ))));
                }
            };
        }
        Ok(true)
    }
}

fn accel_factor(from: AccelUnit, to: AccelUnit) -> f64 {
    const G: f64 = crate::frame::STANDARD_GRAVITY_M_S2;
    match (from, to) {
        (AccelUnit::G, AccelUnit::MPerS2) => G,
        (AccelUnit::MPerS2, AccelUnit::G) => 1.0 / G,
        _ => 1.0,
    }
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
        self.tally.add(frame.t_ns);
        let invalid = frame.valid.iter().filter(|v| !**v).count() as u64;
        self.stats.invalid += invalid;
        self.stats.exact += frame.valid.len() as u64 - invalid;
        Ok(true)
    }

    fn stats(&self) -> ReadStats {
        let mut s = self.stats.clone();
        s.streams = vec![self.tally.finished()];
        s
    }

    fn bytes_read(&self) -> u64 {
        self.table.bytes_read()
    }

    fn bytes_total(&self) -> u64 {
        self.table.bytes_total()
    }
}
