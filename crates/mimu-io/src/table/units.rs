//! Units written in CSV headers (`gx [deg/s]`, `gx(rad/s)`, `gx_dps`, a units row): parsed into
//! the quantities mimu knows, so that a column's unit is never guessed when the file states it.
use std::fmt;

use crate::frame::{AccelUnit, GyroUnit};

/// A unit of time for a time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds.
    Ns,
}

impl TimeUnit {
    /// Nanoseconds in one of this unit.
    pub fn ns_per_unit(self) -> i64 {
        match self {
            TimeUnit::S => 1_000_000_000,
            TimeUnit::Ms => 1_000_000,
            TimeUnit::Us => 1_000,
            TimeUnit::Ns => 1,
        }
    }

    /// Power of ten of [`Self::ns_per_unit`].
    pub fn ns_exponent(self) -> i32 {
        match self {
            TimeUnit::S => 9,
            TimeUnit::Ms => 6,
            TimeUnit::Us => 3,
            TimeUnit::Ns => 0,
        }
    }
}

impl fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TimeUnit::S => "s",
            TimeUnit::Ms => "ms",
            TimeUnit::Us => "us",
            TimeUnit::Ns => "ns",
        })
    }
}

impl std::str::FromStr for TimeUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match parse_unit(s) {
            Some(Unit::Time(t)) => Ok(t),
            _ => Err(format!("`{s}` is not a time unit (s, ms, us, ns)")),
        }
    }
}

/// A unit a header can state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A time unit.
    Time(TimeUnit),
    /// An angular-rate unit.
    Gyro(GyroUnit),
    /// A specific-force unit.
    Accel(AccelUnit),
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unit::Time(u) => u.fmt(f),
            Unit::Gyro(u) => u.fmt(f),
            Unit::Accel(u) => u.fmt(f),
        }
    }
}

/// Parses a unit as people write it (`deg/s`, `°/s`, `dps`, `rad s^-1`, `m/s^2`, `g`, `ns`, ...);
/// `None` for anything else.
///
/// # Examples
/// ```
/// use mimu_io::table::units::{parse_unit, Unit, TimeUnit};
/// use mimu_io::GyroUnit;
/// assert_eq!(parse_unit("rad s^-1"), Some(Unit::Gyro(GyroUnit::RadPerS)));
/// assert_eq!(parse_unit(" °/s "), Some(Unit::Gyro(GyroUnit::DegPerS)));
/// assert_eq!(parse_unit("ns"), Some(Unit::Time(TimeUnit::Ns)));
/// assert_eq!(parse_unit("furlong"), None);
/// ```
pub fn parse_unit(text: &str) -> Option<Unit> {
    let t: String = text
        .trim()
        .to_ascii_lowercase()
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    Some(match t.as_str() {
        "s" | "sec" | "secs" | "second" | "seconds" => Unit::Time(TimeUnit::S),
        "ms" | "msec" | "millisecond" | "milliseconds" => Unit::Time(TimeUnit::Ms),
        "us" | "µs" | "μs" | "usec" | "microsecond" | "microseconds" => Unit::Time(TimeUnit::Us),
        "ns" | "nsec" | "nanosecond" | "nanoseconds" => Unit::Time(TimeUnit::Ns),
        "deg/s" | "°/s" | "dps" | "degs^-1" | "deg/sec" | "degree/s" | "degrees/s" | "degps" => {
            Unit::Gyro(GyroUnit::DegPerS)
        }
        "rad/s" | "rads^-1" | "rad/sec" | "radps" | "rads" => Unit::Gyro(GyroUnit::RadPerS),
        "m/s^2" | "m/s2" | "ms^-2" | "m/s/s" | "mps2" | "m/s²" => Unit::Accel(AccelUnit::MPerS2),
        "g" => Unit::Accel(AccelUnit::G),
        _ => return None,
    })
}

/// Splits a header cell into its name and the unit it states, if any: `gx [deg/s]`,
/// `gx(rad/s)`, `gx_dps`, `t_ns`, `#timestamp [ns]`. A bracketed text that is not a unit mimu
/// knows is returned as the unit text, so the caller can refuse it rather than guess.
///
/// # Examples
/// ```
/// use mimu_io::table::units::split_name_unit;
/// assert_eq!(split_name_unit("gx [deg/s]"), ("gx".to_string(), Some("deg/s".to_string())));
/// assert_eq!(split_name_unit("gx(rad/s)"), ("gx".to_string(), Some("rad/s".to_string())));
/// assert_eq!(split_name_unit("gx_dps"), ("gx".to_string(), Some("dps".to_string())));
/// assert_eq!(split_name_unit("t_ns"), ("t".to_string(), Some("ns".to_string())));
/// assert_eq!(split_name_unit("angular_velocity_x"), ("angular_velocity_x".to_string(), None));
/// ```
pub fn split_name_unit(cell: &str) -> (String, Option<String>) {
    let h = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')'), ('{', '}')] {
        if h.ends_with(close)
            && let Some(a) = h.rfind(open)
        {
            let name = h[..a].trim().to_string();
            let unit = h[a + 1..h.len() - 1].trim().to_string();
            if !name.is_empty() {
                return (name, Some(unit).filter(|u| !u.is_empty()));
            }
        }
    }
    // a unit suffix after the last `_`: only the unambiguous ones
    if let Some(k) = h.rfind('_') {
        let (name, suffix) = (&h[..k], &h[k + 1..]);
        let known = matches!(
            suffix.to_ascii_lowercase().as_str(),
            "dps" | "degps" | "radps" | "rads" | "mps2" | "ns" | "us" | "ms" | "s"
        );
        if known && !name.is_empty() {
            return (name.to_string(), Some(suffix.to_string()));
        }
    }
    (h.to_string(), None)
}
