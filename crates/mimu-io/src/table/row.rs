//! How one data row of a table is read, once the header has decided the dialect, the columns
//! and the time source: the rules are kept apart from the reader's state so that the streaming
//! reader ([`super::TableReader::next_row`]) and the parallel block parser ([`super::bulk`])
//! share them. Errors are returned as a [`Reason`]; the caller adds the file and the line.
use std::ops::Range;

use super::dialect::{Separator, split};
use super::number::parse_f64;
use super::reader::{Column, TimeSource};
use super::time::{Decimal, ns_to_s};
use super::units::TimeUnit;
use crate::error::Reason;

/// The slot of a column that the fast path ([`super::fast::FastRows`]) does not read.
pub(crate) const SKIP: usize = usize::MAX;

/// What the header decided, owned, for the worker threads of [`super::pipeline`].
#[derive(Debug, Clone)]
pub(crate) struct OwnedRules {
    pub separator: Separator,
    pub plain: bool,
    pub columns: Vec<Column>,
    pub time: TimeSource,
    pub check_integral: bool,
}

impl OwnedRules {
    /// The rules, borrowed.
    pub fn rules(&self) -> RowRules<'_> {
        RowRules {
            separator: self.separator,
            plain: self.plain,
            columns: &self.columns,
            time: &self.time,
            check_integral: self.check_integral,
        }
    }
}

/// What the header decided, borrowed from the reader.
#[derive(Clone, Copy)]
pub(crate) struct RowRules<'a> {
    pub separator: Separator,
    /// One number per line, no header.
    pub plain: bool,
    pub columns: &'a [Column],
    pub time: &'a TimeSource,
    /// The time unit was decided from values: every row's stamp must be a whole number.
    pub check_integral: bool,
}

/// The trimmed range of a raw line (without its line end), `None` for a blank or `#` line.
pub(crate) fn data_range(line: &[u8]) -> Option<Range<usize>> {
    let (mut a, mut b) = (0, line.len());
    while a < b && line[a].is_ascii_whitespace() {
        a += 1;
    }
    while b > a && line[b - 1].is_ascii_whitespace() {
        b -= 1;
    }
    (a < b && line[a] != b'#').then_some(a..b)
}

/// Text of a cell for messages, cut to 40 characters.
pub(crate) fn shorten(s: &str) -> String {
    if s.chars().count() > 40 {
        let cut: String = s.chars().take(40).collect();
        format!("{cut}...")
    } else {
        s.to_string()
    }
}

impl RowRules<'_> {
    /// Splits a trimmed data line into `cells`; the count must match the header's.
    pub fn split(&self, line: &[u8], cells: &mut Vec<Range<usize>>) -> Result<(), Reason> {
        if self.plain {
            cells.clear();
            cells.push(0..line.len());
            return Ok(());
        }
        split(line, self.separator, cells);
        if cells.len() != self.columns.len() {
            return Err(Reason::ColumnCount {
                expected: self.columns.len(),
                found: cells.len(),
            });
        }
        Ok(())
    }

    fn text<'l>(line: &'l [u8], cells: &[Range<usize>], k: usize) -> &'l str {
        cells
            .get(k)
            .and_then(|r| std::str::from_utf8(&line[r.clone()]).ok())
            .unwrap_or("")
    }

    fn decimal(&self, line: &[u8], cells: &[Range<usize>], k: usize) -> Result<Decimal, Reason> {
        let text = Self::text(line, cells, k);
        Decimal::parse(text, self.separator.decimal_comma()).ok_or_else(|| Reason::NotANumber {
            column: k + 1,
            name: self.columns[k].name.clone(),
            cell: shorten(text),
        })
    }

    /// The row's time stamp in nanoseconds, exactly (`None` without a time column).
    pub fn time(&self, line: &[u8], cells: &[Range<usize>]) -> Result<Option<i64>, Reason> {
        let overflow = |k: usize| {
            Reason::Invalid(format!(
                "column {} (`{}`): `{}` is beyond the range of time stamps",
                k + 1,
                self.columns[k].name,
                Self::text(line, cells, k)
            ))
        };
        match self.time {
            TimeSource::None => Ok(None),
            TimeSource::Column { index, unit, basis } => {
                let d = self.decimal(line, cells, *index)?;
                if self.check_integral && !d.integral {
                    return Err(Reason::Invalid(format!(
                        "column {} (`{}`): `{}` has a fraction, but the column is whole nanoseconds ({basis})",
                        index + 1,
                        self.columns[*index].name,
                        Self::text(line, cells, *index)
                    )));
                }
                d.to_ns(*unit).map(Some).ok_or_else(|| overflow(*index))
            }
            TimeSource::SecNanosec { sec, nanosec } => {
                let s = self.decimal(line, cells, *sec)?;
                let n = self.decimal(line, cells, *nanosec)?;
                if !s.integral || !n.integral {
                    return Err(Reason::Invalid(format!(
                        "a split stamp (`{}`, `{}`) needs whole numbers",
                        self.columns[*sec].name, self.columns[*nanosec].name
                    )));
                }
                let s = s.to_ns(TimeUnit::S).ok_or_else(|| overflow(*sec))?;
                let n = n.to_ns(TimeUnit::Ns).ok_or_else(|| overflow(*nanosec))?;
                Ok(Some(s.checked_add(n).ok_or_else(|| overflow(*sec))?))
            }
        }
    }

    /// Cell `k` as a finite number; `None` when the cell is empty.
    pub fn number(
        &self,
        line: &[u8],
        cells: &[Range<usize>],
        k: usize,
    ) -> Result<Option<f64>, Reason> {
        let cell = cells.get(k).map_or(&b""[..], |r| &line[r.clone()]);
        if cell.is_empty() {
            return Ok(None);
        }
        let parsed = if self.separator.decimal_comma() && cell.contains(&b',') {
            let dotted: Vec<u8> = cell
                .iter()
                .map(|&b| if b == b',' { b'.' } else { b })
                .collect();
            parse_f64(&dotted)
        } else {
            parse_f64(cell)
        };
        match parsed {
            Some(v) if v.is_finite() => Ok(Some(v)),
            Some(_) => Err(Reason::NotFinite {
                column: k + 1,
                name: self.columns[k].name.clone(),
                cell: String::from_utf8_lossy(cell).into_owned(),
            }),
            None => Err(Reason::NotANumber {
                column: k + 1,
                name: self.columns[k].name.clone(),
                cell: shorten(&String::from_utf8_lossy(cell)),
            }),
        }
    }

    /// Cell `k` as a finite number; an empty cell is an error too.
    pub fn required(&self, line: &[u8], cells: &[Range<usize>], k: usize) -> Result<f64, Reason> {
        self.number(line, cells, k)?
            .ok_or_else(|| Reason::NotANumber {
                column: k + 1,
                name: self.columns[k].name.clone(),
                cell: String::new(),
            })
    }
}

/// The order check of consecutive stamps: each must be later than the one before.
pub(crate) fn check_order(previous_ns: Option<i64>, t_ns: i64) -> Result<(), Reason> {
    match previous_ns {
        Some(prev) if t_ns <= prev => Err(Reason::NonMonotonicTime {
            previous_s: ns_to_s(prev),
            t_s: ns_to_s(t_ns),
        }),
        _ => Ok(()),
    }
}
