//! The channels `mimu allan` analyses, from any input: every stamped IMU stream of a ROS log or
//! per-IMU CSV sample by sample (each at its own rate), the mimu binary log, a NumPy `.npy`
//! array (columns named by index, at `--rate`), or a CSV through the one table reader; then the column pick (`--columns`), sample counters left out, and each
//! channel's unit resolved (header, then `--unit`, then the layout's assumption, then the data
//! kind's default: deg/s for rate, deg for phase).
//!
//! # Examples
//! ```
//! use mimu::allan_channels::UnitMap;
//! let map: UnitMap = "gyr_*=deg/s,acc_*=m/s^2".parse().unwrap();
//! assert_eq!(map.unit_for("gyr_x"), Some("deg/s"));
//! assert_eq!(map.unit_for("acc_z"), Some("m/s^2"));
//! assert_eq!(map.unit_for("temp"), None);
//! assert!(map.check_used(&["gyr_x", "temp"]).is_err()); // acc_* matches nothing
//! ```
use std::path::{Path, PathBuf};
use std::str::FromStr;

use mimu_allan::input::{Channel, Table, pick_named};
use mimu_allan::{DataKind, TauGrid};
use mimu_io::table::units::TimeUnit;

use crate::allan_input::{
    OnGap, is_framed_binary, read_csv, read_log, read_stream, stamped_streams,
};
use crate::error::{Result, fail};

/// `--unit`: one unit for every channel, or units by channel name (a trailing `*` matches a
/// prefix).
#[derive(Debug, Clone, PartialEq)]
pub enum UnitMap {
    /// The same unit for every channel whose header states none.
    All(String),
    /// `(pattern, unit)` pairs.
    ByName(Vec<(String, String)>),
}

impl FromStr for UnitMap {
    type Err = String;

    /// `UNIT`, or `NAME=UNIT` pairs separated by commas.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if !s.contains('=') {
            return Ok(UnitMap::All(s.trim().to_string()));
        }
        let mut pairs = Vec::new();
        for item in s.split(',') {
            let (name, unit) = item
                .split_once('=')
                .ok_or_else(|| format!("'{item}' is not NAME=UNIT"))?;
            let (name, unit) = (name.trim(), unit.trim());
            if name.is_empty() || unit.is_empty() {
                return Err(format!("'{item}' is not NAME=UNIT"));
            }
            pairs.push((name.to_string(), unit.to_string()));
        }
        Ok(UnitMap::ByName(pairs))
    }
}

fn pattern_matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_suffix('*') {
        Some(prefix) => name.starts_with(prefix),
        None => name == pattern,
    }
}

impl UnitMap {
    /// The unit this map gives channel `name`, if any.
    pub fn unit_for(&self, name: &str) -> Option<&str> {
        match self {
            UnitMap::All(u) => Some(u),
            UnitMap::ByName(pairs) => pairs
                .iter()
                .find(|(p, _)| pattern_matches(p, name))
                .map(|(_, u)| u.as_str()),
        }
    }

    /// Every NAME=UNIT pattern must match a channel, so that a typo is not ignored.
    pub fn check_used(&self, names: &[&str]) -> Result<()> {
        if let UnitMap::ByName(pairs) = self {
            for (p, _) in pairs {
                if !names.iter().any(|n| pattern_matches(p, n)) {
                    fail!(
                        "--unit {p}=...: no channel matches '{p}' (there are: {})",
                        names.join(", ")
                    );
                }
            }
        }
        Ok(())
    }
}

/// What to read and how (the `mimu allan` input options).
#[derive(Debug, Clone)]
pub struct ChannelRequest {
    /// The log.
    pub input: PathBuf,
    /// IMU topics of a ROS log, in order (empty: every `sensor_msgs/Imu` topic).
    pub topics: Vec<String>,
    /// Rate or phase samples.
    pub data: DataKind,
    /// The sample rate \[Hz\], required for plain numbers and checked against stamps.
    pub rate_hz: Option<f64>,
    /// Channels to analyse, in that order (default: every measured column).
    pub columns: Option<Vec<String>>,
    /// Units where the header states none.
    pub unit: Option<UnitMap>,
    /// What a gap in the stamps does.
    pub on_gap: OnGap,
    /// The unit of a CSV's time column, overriding the header.
    pub time_unit: Option<TimeUnit>,
}

/// The spellings of a gyroscope or accelerometer axis at the end of a channel name, before
/// the axis letter: `gx`, `gyr_x` (imucal), `gyro_x`, `ax`, `acc_x`, `accel_x`.
const AXIS_STEMS: [&str; 6] = ["gyro_", "gyr_", "accel_", "acc_", "g", "a"];

/// The channel's axis suffix (`gx`, `gyr_x`, ...) and its axis `x`, `y` or `z`, if it has one.
fn axis_suffix(channel: &str) -> Option<(&str, char)> {
    let axis = channel
        .chars()
        .last()
        .filter(|c| matches!(c, 'x' | 'y' | 'z'))?;
    let head = &channel[..channel.len() - 1];
    AXIS_STEMS
        .iter()
        .find(|stem| head.ends_with(*stem))
        .map(|stem| (&channel[channel.len() - 1 - stem.len()..], axis))
}

/// The axis (`x`, `y`, `z`) a channel named by [`imu_of`]'s rules measures, if any.
///
/// # Examples
/// ```
/// use mimu::allan_channels::axis_of;
/// assert_eq!(axis_of("imu0.gx"), Some('x'));
/// assert_eq!(axis_of("gyr_z"), Some('z'));
/// assert_eq!(axis_of("temperature"), None);
/// ```
pub fn axis_of(channel: &str) -> Option<char> {
    axis_suffix(channel).map(|(_, a)| a)
}

/// The IMU a channel belongs to: its name without the axis suffix (`gx`, `gyr_x`, `gyro_x`,
/// `ax`, `acc_x`, `accel_x`, for each axis) and separator; a bare axis belongs to `imu0`.
///
/// # Examples
/// ```
/// use mimu::allan_channels::imu_of;
/// assert_eq!(imu_of("imu0.gx"), "imu0");
/// assert_eq!(imu_of("imu12_az"), "imu12");
/// assert_eq!(imu_of("/imu/data_gy"), "/imu/data");
/// assert_eq!(imu_of("gz"), "imu0");
/// assert_eq!(imu_of("gyr_x"), "imu0");
/// assert_eq!(imu_of("left.acc_z"), "left");
/// assert_eq!(imu_of("temperature"), "temperature");
/// ```
pub fn imu_of(channel: &str) -> String {
    match axis_suffix(channel) {
        Some((suffix, _)) => {
            let stem =
                channel[..channel.len() - suffix.len()].trim_end_matches(['.', '_', '/', '-', ' ']);
            if stem.is_empty() {
                "imu0".into()
            } else {
                stem.into()
            }
        }
        None => channel.to_string(),
    }
}

/// A channel with its unit and its rate \[Hz\].
pub type UnitChannel = (Channel, String, f64);

/// The channels read, ready for [`crate::allan_report::analyze`].
#[derive(Debug)]
pub struct Channels {
    /// Every channel with its unit and rate.
    pub channels: Vec<UnitChannel>,
    /// What the reader decided or assumed, one sentence each.
    pub notes: Vec<String>,
}

/// Reads the tables of `req.input`; `true` when the reader applied `--columns` itself.
fn read_tables(req: &ChannelRequest, notes: &mut Vec<String>) -> Result<(Vec<Table>, bool)> {
    let input = &req.input;
    if mimu_io::npy::is_npy(input) {
        return Ok((vec![read_npy(input, req.rate_hz)?], false));
    }
    Ok(match stamped_streams(input, &req.topics)? {
        // single-IMU streams with ns stamps, each at its own rate
        Some(streams) => (
            streams
                .into_iter()
                .map(|(prefix, s)| {
                    read_stream(input, prefix.as_deref(), s, req.rate_hz, req.on_gap, notes)
                })
                .collect::<Result<Vec<_>>>()?,
            false,
        ),
        None if is_framed_binary(input) => (vec![read_log(input, req.rate_hz)?], false),
        None => (
            vec![read_csv(
                input,
                req.rate_hz,
                req.columns.as_deref(),
                req.time_unit,
                req.on_gap,
                notes,
            )?],
            true,
        ),
    })
}

/// A NumPy `.npy` array (`mimu_io::npy`): one channel per column, named by its index (`0`,
/// `1`, ...), at `rate_hz` (an array has no stamps, so the rate must be given).
fn read_npy(path: &Path, rate_hz: Option<f64>) -> Result<Table> {
    let Some(rate_hz) = rate_hz else {
        fail!(
            "{}: a .npy array has no time stamps: give its sample rate with --rate",
            path.display()
        );
    };
    let array = mimu_io::npy::read(path)?;
    Ok(Table {
        channels: array
            .columns
            .into_iter()
            .enumerate()
            .map(|(k, samples)| Channel {
                name: k.to_string(),
                unit: None,
                assumed_unit: None,
                samples,
            })
            .collect(),
        rate_hz,
    })
}

/// The columns asked for, or every column that is not a sample counter (0, 1, 2, ...).
fn pick(
    path: &Path,
    channels: Vec<(Channel, f64)>,
    columns: Option<&[String]>,
    picked: bool,
    notes: &mut Vec<String>,
) -> Result<Vec<(Channel, f64)>> {
    if let Some(names) = columns {
        if picked {
            return Ok(channels);
        }
        return pick_named(channels, names, |(c, _)| &c.name)
            .map_err(|e| crate::Error::invalid(format!("{}: {e}", path.display())));
    }
    if channels.len() <= 1 {
        return Ok(channels);
    }
    let (counters, measured): (Vec<_>, Vec<_>) =
        channels.into_iter().partition(|(c, _)| c.counts_samples());
    if measured.is_empty() {
        fail!(
            "{}: every column counts samples (0, 1, 2, ...): nothing to analyse",
            path.display()
        );
    }
    for (c, _) in &counters {
        notes.push(format!(
            "{}: column '{}' counts samples ({}, {}, {}, ...), so it is not analysed; --columns chooses the columns",
            path.display(),
            c.name,
            c.samples[0],
            c.samples[1],
            c.samples[2]
        ));
    }
    Ok(measured)
}

/// Each channel's unit: its header's, else `--unit`'s, else the layout's assumption (noted),
/// else deg/s for rate and deg for phase. A header that contradicts a `NAME=UNIT` is an error.
fn resolve_units(
    req: &ChannelRequest,
    channels: Vec<(Channel, f64)>,
    notes: &mut Vec<String>,
) -> Result<Vec<UnitChannel>> {
    if let Some(map) = &req.unit {
        let names: Vec<&str> = channels.iter().map(|(c, _)| c.name.as_str()).collect();
        map.check_used(&names)?;
    }
    let default_unit = match req.data {
        DataKind::Rate => "deg/s",
        DataKind::Phase => "deg",
    };
    let mut resolved = Vec::new();
    let mut assumed = Vec::new();
    for (ch, rate_hz) in channels {
        let given = req.unit.as_ref().and_then(|m| m.unit_for(&ch.name));
        if let (Some(header), Some(UnitMap::ByName(_)), Some(given)) = (&ch.unit, &req.unit, given)
            && header != given
        {
            fail!(
                "{}: column '{}' is in {header} by its header, but --unit says {given}",
                req.input.display(),
                ch.name
            );
        }
        let unit = match (&ch.unit, given, &ch.assumed_unit) {
            (Some(u), _, _) => u.clone(),
            (None, Some(g), _) => g.to_string(),
            (None, None, Some(a)) => {
                assumed.push(format!("'{}' in {a}", ch.name));
                a.clone()
            }
            (None, None, None) => default_unit.to_string(),
        };
        resolved.push((ch, unit, rate_hz));
    }
    if !assumed.is_empty() {
        notes.push(format!(
            "{}: the header states no unit for {}: assumed for this layout (--unit NAME=UNIT sets it)",
            req.input.display(),
            assumed.join(", ")
        ));
    }
    Ok(resolved)
}

/// Reads the channels of `req` (see the module documentation).
pub fn load(req: &ChannelRequest) -> Result<Channels> {
    let mut notes = Vec::new();
    let (tables, picked) = read_tables(req, &mut notes)?;
    let channels: Vec<(Channel, f64)> = tables
        .into_iter()
        .flat_map(|t| {
            let r = t.rate_hz;
            t.channels.into_iter().map(move |c| (c, r))
        })
        .collect();
    let channels = pick(
        &req.input,
        channels,
        req.columns.as_deref(),
        picked,
        &mut notes,
    )?;
    let channels = resolve_units(req, channels, &mut notes)?;
    Ok(Channels { channels, notes })
}

/// Difference terms above which `--taus all` gets a note on its cost (about 20 s on one core
/// of the benchmark machine at 0.2 ns per term).
const ALL_TAUS_NOTE_TERMS: f64 = 1e11;

/// A note on the cost of `--taus all` (every m up to N/2: about N^2/4 difference terms per
/// channel and deviation) when it is minutes or more; `None` for other grids.
pub fn all_taus_cost_note(
    channels: &[UnitChannel],
    data: DataKind,
    taus: &TauGrid,
    deviations: usize,
) -> Option<String> {
    if *taus != TauGrid::All {
        return None;
    }
    // rate data are integrated to phase: one point more than the samples
    let points = |c: &UnitChannel| c.0.samples.len() + usize::from(data == DataKind::Rate);
    let n = channels.first().map_or(0, points);
    let terms: f64 = channels
        .iter()
        .map(|c| (points(c) as f64).powi(2) / 4.0)
        .sum::<f64>()
        * deviations as f64;
    (terms > ALL_TAUS_NOTE_TERMS).then(|| {
        format!(
            "--taus all on {n} sample(s) per channel is about {terms:.1e} difference terms (N^2/4 per channel and deviation), minutes or more; per-decade:K covers the same range in a fraction of a second"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_map_parses_one_unit_or_pairs() {
        assert_eq!("rad/s".parse::<UnitMap>(), Ok(UnitMap::All("rad/s".into())));
        assert!("gx=".parse::<UnitMap>().is_err());
        assert!("gx=deg/s,=rad".parse::<UnitMap>().is_err());
        let m: UnitMap = "gx=rad/s,a*=g".parse().unwrap();
        assert_eq!(m.unit_for("gx"), Some("rad/s"));
        assert_eq!(m.unit_for("gxx"), None);
        assert_eq!(m.unit_for("ay"), Some("g"));
    }

    fn channel(name: &str, samples: Vec<f64>) -> (Channel, f64) {
        (
            Channel {
                name: name.into(),
                unit: None,
                assumed_unit: None,
                samples,
            },
            100.0,
        )
    }

    #[test]
    fn counters_are_left_out_with_a_note() {
        let chans = vec![
            channel("n", (0..10).map(f64::from).collect()),
            channel(
                "gx",
                vec![0.1, -0.2, 0.3, 0.0, 0.1, 0.2, -0.1, 0.0, 0.2, 0.1],
            ),
        ];
        let mut notes = Vec::new();
        let kept = pick(Path::new("f.csv"), chans, None, false, &mut notes).unwrap();
        assert_eq!(kept.len(), 1);
        assert_eq!(kept[0].0.name, "gx");
        assert!(notes[0].contains("'n' counts samples"), "{notes:?}");
    }

    #[test]
    fn header_unit_contradicting_unit_map_is_an_error() {
        let mut ch = channel("gx", vec![0.0; 4]);
        ch.0.unit = Some("deg/s".into());
        let req = ChannelRequest {
            input: "f.csv".into(),
            topics: vec![],
            data: DataKind::Rate,
            rate_hz: None,
            columns: None,
            unit: Some("gx=rad/s".parse().unwrap()),
            on_gap: OnGap::Error,
            time_unit: None,
        };
        let e = resolve_units(&req, vec![ch], &mut Vec::new()).unwrap_err();
        assert!(e.to_string().contains("but --unit says rad/s"), "{e}");
    }
}
