//! Time cells read exactly: a decimal number (`0.01`, `1700000000.123456789`, `1.5e-3`) in a
//! stated unit becomes integer nanoseconds without passing through `f64`, so a Unix-epoch stamp
//! keeps its last nanosecond (an `f64` near 1.7e9 s resolves only 0.24 us).
use super::units::TimeUnit;

/// A decimal number as written: `mantissa * 10^exponent`, exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimal {
    /// The digits as an integer, with the sign.
    pub mantissa: i128,
    /// The power of ten.
    pub exponent: i32,
    /// True when the text was a plain integer (digits and a sign only).
    pub integral: bool,
}

impl Decimal {
    /// Parses `text` (leading and trailing blanks allowed; a `,` decimal separator when
    /// `decimal_comma`). `None` if it is not a finite decimal number.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::table::time::Decimal;
    /// let d = Decimal::parse("-12.50e1", false).unwrap();
    /// assert_eq!((d.mantissa, d.exponent, d.integral), (-1250, -1, false));
    /// assert_eq!(d.to_string(), "-125.0");
    /// assert_eq!(Decimal::parse("0.0", false).unwrap().to_string(), "0.0");
    /// assert!(Decimal::parse("1700000000123456789", false).unwrap().integral);
    /// assert_eq!(Decimal::parse("0,25", true).unwrap().mantissa, 25);
    /// assert!(Decimal::parse("nan", false).is_none());
    /// ```
    pub fn parse(text: &str, decimal_comma: bool) -> Option<Decimal> {
        let b = text.trim().as_bytes();
        let (neg, mut i) = match b.first()? {
            b'-' => (true, 1),
            b'+' => (false, 1),
            _ => (false, 0),
        };
        let mut mantissa: i128 = 0;
        let mut exponent: i32 = 0;
        let mut digits = 0usize;
        let mut integral = true;
        let mut seen_point = false;
        while i < b.len() {
            let c = b[i];
            if c.is_ascii_digit() {
                if mantissa < 10i128.pow(36) {
                    mantissa = mantissa * 10 + i128::from(c - b'0');
                    if seen_point {
                        exponent -= 1;
                    }
                } else if !seen_point {
                    exponent += 1; // digits beyond 36 significant ones only scale
                }
                digits += 1;
            } else if (c == b'.' || (decimal_comma && c == b',')) && !seen_point {
                seen_point = true;
                integral = false;
            } else {
                break;
            }
            i += 1;
        }
        if digits == 0 {
            return None;
        }
        if i < b.len() {
            if !matches!(b[i], b'e' | b'E') {
                return None;
            }
            integral = false;
            let e: i32 = std::str::from_utf8(&b[i + 1..]).ok()?.parse().ok()?;
            exponent = exponent.checked_add(e)?;
        }
        Some(Decimal {
            mantissa: if neg { -mantissa } else { mantissa },
            exponent,
            integral,
        })
    }

    /// The value in nanoseconds when the number is in `unit`, rounded to the nearest
    /// nanosecond (half away from zero); `None` beyond the range of `i64` nanoseconds.
    ///
    /// # Examples
    /// ```
    /// use mimu_io::table::{time::Decimal, units::TimeUnit};
    /// let ns = |s: &str, u| Decimal::parse(s, false).unwrap().to_ns(u);
    /// assert_eq!(ns("0.01", TimeUnit::S), Some(10_000_000));
    /// assert_eq!(ns("1700000000.123456789", TimeUnit::S), Some(1_700_000_000_123_456_789));
    /// assert_eq!(ns("2.5", TimeUnit::Ms), Some(2_500_000));
    /// assert_eq!(ns("1e-10", TimeUnit::S), Some(0));
    /// assert_eq!(ns("1e30", TimeUnit::S), None);
    /// ```
    pub fn to_ns(self, unit: TimeUnit) -> Option<i64> {
        let p = self.exponent.checked_add(unit.ns_exponent())?;
        let v: i128 = if p >= 0 {
            if p > 38 {
                return if self.mantissa == 0 { Some(0) } else { None };
            }
            self.mantissa.checked_mul(10i128.checked_pow(p as u32)?)?
        } else {
            let q = -p;
            if q > 38 {
                0
            } else {
                let d = 10i128.pow(q as u32);
                let (quot, rem) = (self.mantissa / d, self.mantissa % d);
                if rem.abs() * 2 >= d {
                    quot + self.mantissa.signum()
                } else {
                    quot
                }
            }
        };
        i64::try_from(v).ok()
    }

    /// The value as `f64` (for the magnitude tests of the time-unit rule).
    pub fn to_f64(self) -> f64 {
        self.mantissa as f64 * 10f64.powi(self.exponent)
    }
}

impl std::fmt::Display for Decimal {
    /// The number as a plain decimal (`0.0`, `-12.5`, `1700000000123`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = self.mantissa.unsigned_abs().to_string();
        let sign = if self.mantissa < 0 { "-" } else { "" };
        if self.exponent >= 0 {
            return write!(f, "{sign}{digits}{}", "0".repeat(self.exponent as usize));
        }
        let frac = (-self.exponent) as usize;
        let padded = format!("{digits:0>width$}", width = frac + 1);
        let (int, dec) = padded.split_at(padded.len() - frac);
        write!(f, "{sign}{int}.{dec}")
    }
}

/// Formats integer nanoseconds as exact decimal seconds (`1700000000.005`, `-0.000000001`,
/// `12`): what mimu writes, so a stamp read back is the stamp written.
///
/// # Examples
/// ```
/// use mimu_io::table::time::format_ns_as_s;
/// assert_eq!(format_ns_as_s(1_700_000_000_005_000_000), "1700000000.005");
/// assert_eq!(format_ns_as_s(-1), "-0.000000001");
/// assert_eq!(format_ns_as_s(12_000_000_000), "12");
/// ```
pub fn format_ns_as_s(t_ns: i64) -> String {
    let neg = t_ns < 0;
    let a = t_ns.unsigned_abs();
    let (s, frac) = (a / 1_000_000_000, a % 1_000_000_000);
    let sign = if neg { "-" } else { "" };
    if frac == 0 {
        return format!("{sign}{s}");
    }
    let f = format!("{frac:09}");
    format!("{sign}{s}.{}", f.trim_end_matches('0'))
}

/// Seconds from integer nanoseconds (for output and for arithmetic on differences).
pub fn ns_to_s(t_ns: i64) -> f64 {
    t_ns as f64 * 1e-9
}

/// How a time column's unit was decided, for `mimu info` and error messages.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TimeBasis {
    /// Given on the command line.
    Option,
    /// Stated by the header (`t [ns]`, `t_ns`, a units row).
    Header,
    /// The column name implies it (`field.header.stamp`, `%time`: ROS nanoseconds).
    Name,
    /// From the values of the column, with the reason.
    Values(String),
}

impl std::fmt::Display for TimeBasis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeBasis::Option => f.write_str("as given by --time-unit"),
            TimeBasis::Header => f.write_str("as the header states"),
            TimeBasis::Name => f.write_str("from the column name (ROS stamps are ns)"),
            TimeBasis::Values(why) => write!(f, "from the values: {why}"),
        }
    }
}

/// Whole numbers above this are nanoseconds (1e15 ns is 11.6 days; 1e15 s is 32 million years).
pub const NS_THRESHOLD: f64 = 1e15;
/// A median step of whole numbers at least this large is nanoseconds (0.1 ms; as seconds it
/// would be 28 hours between samples).
pub const NS_STEP_THRESHOLD: f64 = 1e5;

/// Decides the unit of a time column with no stated unit from its values (all that were seen:
/// the reader checks every later value against the decision).
///
/// - values above 1e15 in magnitude: nanoseconds (ROS, EuRoC epoch stamps; the reader then
///   refuses any of them with a fraction);
/// - else any value with a fraction or exponent: seconds;
/// - all whole numbers with a median step of at least 1e5: nanoseconds from some start;
/// - otherwise whole numbers are ambiguous (seconds at 1 Hz? milliseconds?): an error asking
///   for the unit.
pub fn decide_unit(values: &[Decimal]) -> Result<(TimeUnit, String), String> {
    let max = values
        .iter()
        .map(|d| d.to_f64().abs())
        .fold(0.0f64, f64::max);
    if max > NS_THRESHOLD {
        return Ok((
            TimeUnit::Ns,
            format!("values up to {max:.4e} (above 1e15) are nanoseconds"),
        ));
    }
    if let Some(d) = values.iter().find(|d| !d.integral) {
        return Ok((
            TimeUnit::S,
            format!("a value with a fraction ({d}) means seconds"),
        ));
    }
    let mut steps: Vec<f64> = values
        .windows(2)
        .map(|w| (w[1].to_f64() - w[0].to_f64()).abs())
        .collect();
    if !steps.is_empty() {
        let mid = steps.len() / 2;
        let median = *steps.select_nth_unstable_by(mid, f64::total_cmp).1;
        if median >= NS_STEP_THRESHOLD {
            return Ok((
                TimeUnit::Ns,
                format!(
                    "whole numbers with a median step of {median} (at least 1e5) are nanoseconds"
                ),
            ));
        }
    }
    Err(format!(
        "whole-number times up to {max} with no unit could be s, ms or ns: state it in the header \
         (`t [s]`, `t [ms]`, `t_ns`) or give --time-unit"
    ))
}
