//! The fast path of whole rows, for the plain lines loggers write: cells that are short
//! decimals joined by the separator, without blanks or quotes, each line ended by `\n`, `\r\n`
//! or the end of the block. What the header decided (separator, time column, which columns are
//! read and where their values go) is settled once per block ([`FastRows::new`]), so a row costs
//! its cells' scans (`number.rs`) and the pushes of its values.
//!
//! A line that is anything else is declined, and the full rules ([`RowRules::split`],
//! [`RowRules::time`], [`RowRules::number`]) read it and give its error. Where both read a line,
//! they give the same stamp and values to the bit (tested line by line on generated and mangled
//! text in `block.rs`): a value cell is read by `fast-float2`'s partial parse (Eisel-Lemire,
//! correctly rounded, as [`super::number::parse_f64`] rounds), which takes the cell's length
//! with its value (8.64 M logged decimals: 111 ms in a tight loop, 127 ms by the exact decimal
//! scan, on the benchmark machine); the stamp is scanned as an exact decimal (`number.rs`),
//! whose digits give integer nanoseconds without rounding.
use super::dialect::Separator;
use super::number::{Scanned, scan};
use super::reader::TimeSource;
use super::row::{RowRules, SKIP};
use super::time::Decimal;
use super::units::TimeUnit;

/// The fast path's settings for a block.
#[derive(Debug, Clone)]
pub(crate) struct FastRows {
    /// The byte between cells (`\n` for a plain file of one number per line: never met).
    sep: u8,
    /// The time column (`usize::MAX` without one) and its unit.
    time_column: usize,
    time_unit: TimeUnit,
    /// The time unit was decided from values: a stamp must be a whole number.
    check_integral: bool,
    /// Per column, where its value goes ([`SKIP`]: not read).
    slots: Vec<usize>,
    /// Some cell is neither read nor the stamp: its text is only skipped, so the line's ends
    /// are checked for what the full rules trim (a scanned cell neither starts nor ends so).
    skips: bool,
}

/// One row read by the fast path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FastRow {
    /// The stamp \[ns\] (`None` without a time column).
    pub t_ns: Option<i64>,
    /// The line's length without its line end.
    pub len: usize,
    /// The bytes taken, with the line end.
    pub taken: usize,
}

impl FastRows {
    /// The fast path for `rules` with `slots` ([`super::block::slots`]); `None` where it never
    /// applies (cells split by runs of blanks, a stamp in two columns).
    pub fn new(rules: RowRules<'_>, slots: Vec<usize>) -> Option<FastRows> {
        let sep = match (rules.plain, rules.separator) {
            (true, _) => b'\n',
            (false, Separator::Comma) => b',',
            (false, Separator::Semicolon) => b';',
            (false, Separator::Tab) => b'\t',
            (false, Separator::Whitespace) => return None,
        };
        let (time_column, time_unit) = match rules.time {
            TimeSource::None => (usize::MAX, TimeUnit::S),
            TimeSource::Column { index, unit, .. } => (*index, *unit),
            TimeSource::SecNanosec { .. } => return None,
        };
        let skips = slots
            .iter()
            .enumerate()
            .any(|(k, &slot)| slot == SKIP && k != time_column);
        Some(FastRows {
            sep,
            time_column,
            time_unit,
            check_integral: rules.check_integral,
            slots,
            skips,
        })
    }

    /// Reads the line at the start of `bytes`, pushing each read value onto its column of
    /// `values` (all of one length); `None`, with `values` as they were, when the line is not
    /// one for the fast path.
    #[inline]
    pub fn row(&self, bytes: &[u8], values: &mut [Vec<f64>]) -> Option<FastRow> {
        let rows = values.first().map_or(0, Vec::len);
        let got = self.read(bytes, values);
        if got.is_none() {
            values.iter_mut().for_each(|c| c.truncate(rows));
        }
        got
    }

    #[inline]
    fn read(&self, bytes: &[u8], values: &mut [Vec<f64>]) -> Option<FastRow> {
        let mut t_ns = None;
        let mut at = 0;
        for (k, &slot) in self.slots.iter().enumerate() {
            if k > 0 {
                if bytes.get(at) != Some(&self.sep) {
                    return None;
                }
                at += 1;
            }
            let rest = &bytes[at..];
            if k == self.time_column {
                let s = scan(rest)?;
                if self.check_integral && !s.integral {
                    return None;
                }
                t_ns = Some(stamp_ns(&s, self.time_unit)?);
                if slot != SKIP {
                    values[slot].push(s.exact_f64()?);
                }
                at += s.len;
            } else if slot != SKIP {
                let (v, len) = value(rest)?;
                values[slot].push(v);
                at += len;
            } else {
                // a cell that is not read: up to the next separator, with no quote in it
                let len = rest
                    .iter()
                    .position(|&b| b == self.sep || matches!(b, b'"' | b'\n' | b'\r'))
                    .unwrap_or(rest.len());
                if rest.get(len) == Some(&b'"') {
                    return None;
                }
                at += len;
            }
        }
        // what the full rules trim or skip: blanks around the line, a comment, an empty line
        if at == 0 {
            return None;
        }
        if self.skips {
            let line = &bytes[..at];
            if line
                .first()
                .is_none_or(|&b| b == b'#' || b.is_ascii_whitespace())
                || line.last().is_some_and(u8::is_ascii_whitespace)
            {
                return None;
            }
        }
        let taken = match bytes.get(at..) {
            Some([]) => at,
            Some([b'\n', ..]) => at + 1,
            Some([b'\r', b'\n', ..]) => at + 2,
            _ => return None,
        };
        Some(FastRow {
            t_ns,
            len: at,
            taken,
        })
    }
}

/// The number at the start of `bytes` and its length, by `fast-float2` (Eisel-Lemire: correctly
/// rounded, as the full rules' [`super::number::parse_f64`]); `None` for no number or one that is
/// not finite (`inf`, `nan`, an overflow: the full rules read those and mark them).
#[inline]
fn value(bytes: &[u8]) -> Option<(f64, usize)> {
    match fast_float2::parse_partial::<f64, _>(bytes) {
        Ok((v, len)) if v.is_finite() => Some((v, len)),
        _ => None,
    }
}

/// A scanned time cell in `unit` as integer nanoseconds, exactly as [`Decimal::to_ns`] gives
/// it: in `i64` when the power of ten is whole and small, else through `Decimal`.
#[inline]
fn stamp_ns(s: &Scanned, unit: TimeUnit) -> Option<i64> {
    let p = s.exponent - s.fraction_digits as i32 + unit.ns_exponent();
    if (0..=18).contains(&p) && s.mantissa <= i64::MAX as u64 {
        let m = s.mantissa as i64;
        let v = m.checked_mul(10i64.pow(p as u32))?;
        return Some(if s.negative { -v } else { v });
    }
    let mantissa = i128::from(s.mantissa);
    Decimal {
        mantissa: if s.negative { -mantissa } else { mantissa },
        exponent: s.exponent.checked_sub(s.fraction_digits as i32)?,
        integral: s.integral,
    }
    .to_ns(unit)
}
