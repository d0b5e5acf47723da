//! The true body rate of a log (`mimu compare --truth`), read through mimu-io's one table reader: the
//! gyro columns found by name (`gx`, `wx`, `angular_velocity_x`, ...; never accelerometer
//! columns), their units converted to deg/s, and the truth's time base aligned with the log's.
use std::path::Path;

use mimu_io::GyroUnit;
use mimu_io::table::names::{Quantity, Role};
use mimu_io::table::units::Unit;
use mimu_io::table::{TableOptions, TableReader, TimeSource};

use crate::error::{Result, fail};
use crate::methods::Loaded;

/// The truth at the log's frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// The true body rate at each frame \[deg/s\].
    pub rate_dps: Vec<[f64; 3]>,
    /// What was assumed or decided (time base, columns, units, frames outside its span).
    pub notes: Vec<String>,
}

/// The truth at each frame of `log`, deg/s, linearly interpolated between truth rows.
///
/// Time base: if the truth's stamps overlap the log's (same clock, e.g. both from `mimu
/// simulate`, or both Unix time), they are used as they are; otherwise the truth counts
/// seconds from the start, and its `t = 0` is the first stamp of the log's first input (for
/// per-IMU files, the first file; the authors' `*_imuv.csv` is stamped that way). No overlap
/// either way is an error; frames outside the truth's span are held at its ends, with a note.
pub fn read_truth(path: &Path, log: &Loaded) -> Result<Truth> {
    let mut notes = Vec::new();
    let mut table = TableReader::open(path, &TableOptions::default())?;
    let columns = table.columns().to_vec();
    if matches!(table.time_source(), TimeSource::None) {
        fail!(
            "{}: the truth needs a time column (t, time, timestamp, ...)",
            path.display()
        );
    }
    let mut gyro: [Option<usize>; 3] = [None; 3];
    for (k, c) in columns.iter().enumerate() {
        if let Role::Channel {
            imu: None | Some(0),
            quantity: Quantity::Gyro,
            axis,
        } = c.role
            && gyro[axis].is_none()
        {
            gyro[axis] = Some(k);
        }
    }
    let [Some(gx), Some(gy), Some(gz)] = gyro else {
        fail!(
            "{}: the truth has no gyro columns for all of x, y, z among `{}` (names like gx, wx, gyro_x, angular_velocity_x)",
            path.display(),
            columns
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join("`, `")
        );
    };
    let assumed = mimu_io::csv_array::assumed_gyro_unit(&columns, table.setting("gyro_unit"));
    let mut factor = [1.0; 3];
    let mut units = Vec::new();
    for (a, &k) in [gx, gy, gz].iter().enumerate() {
        let c = &columns[k];
        let unit = match (c.unit, &c.unit_text) {
            (Some(Unit::Gyro(u)), _) => u,
            (None, None) => assumed,
            _ => fail!(
                "{}: truth column `{}` has the unit `{}`, not an angular rate",
                path.display(),
                c.name,
                c.unit_text.as_deref().unwrap_or("")
            ),
        };
        factor[a] = unit.factor_to(GyroUnit::DegPerS);
        units.push(unit);
    }
    let stated = [gx, gy, gz].iter().all(|&k| columns[k].unit.is_some())
        || table.setting("gyro_unit").is_some();
    let mut rows: Vec<(i64, [f64; 3])> = Vec::new();
    while table.next_row()? {
        let t = table.t_ns()?.unwrap_or(0);
        rows.push((
            t,
            [
                table.required(gx)? * factor[0],
                table.required(gy)? * factor[1],
                table.required(gz)? * factor[2],
            ],
        ));
    }
    if rows.len() < 2 {
        fail!("{}: fewer than 2 truth rows", path.display());
    }
    let log_first = log.t0_ns;
    let log_last = log.t0_ns + ((log.t_s.last().copied().unwrap_or(0.0)) * 1e9).round() as i64;
    let (t_first, t_last) = (rows[0].0, rows[rows.len() - 1].0);
    let overlaps = |offset: i64| t_first + offset <= log_last && t_last + offset >= log_first;
    let offset = if overlaps(0) {
        0
    } else if overlaps(log.input_start_ns) {
        notes.push(
            "the truth's times are seconds from the start: t = 0 taken as the log's first input stamp"
                .to_string(),
        );
        log.input_start_ns
    } else {
        fail!(
            "{}: the truth ({} .. {} s) does not overlap the log ({} .. {} s), as absolute times or as seconds from the log's start",
            path.display(),
            t_first as f64 * 1e-9,
            t_last as f64 * 1e-9,
            log_first as f64 * 1e-9,
            log_last as f64 * 1e-9
        );
    };
    notes.push(format!(
        "truth columns `{}`, `{}`, `{}` in {}{}",
        columns[gx].name,
        columns[gy].name,
        columns[gz].name,
        units[0],
        if stated {
            ""
        } else {
            " (not stated: assumed for this layout)"
        }
    ));
    let mut outside = 0usize;
    let mut j = 0;
    let out = log
        .t_s
        .iter()
        .map(|&t_rel| {
            let t = log.t0_ns + (t_rel * 1e9).round() as i64 - offset;
            while j + 2 < rows.len() && rows[j + 1].0 <= t {
                j += 1;
            }
            let (a, b) = (rows[j], rows[j + 1]);
            if t < a.0 || t > b.0 {
                outside += 1;
            }
            let u = ((t - a.0) as f64 / (b.0 - a.0) as f64).clamp(0.0, 1.0);
            std::array::from_fn(|k| a.1[k] + u * (b.1[k] - a.1[k]))
        })
        .collect();
    if outside > 0 {
        notes.push(format!(
            "{outside} of {} frames lie outside the truth's span; the truth is held at its ends there",
            log.t_s.len()
        ));
    }
    Ok(Truth {
        rate_dps: out,
        notes,
    })
}
