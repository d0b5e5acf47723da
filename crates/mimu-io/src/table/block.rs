//! One block of whole lines parsed into rows: every line goes through the fast path of plain
//! numeric rows ([`FastRows`]) and, when that declines, through the full row rules
//! (split, exact time, numbers), which also give the error. The block keeps its bytes, so that a
//! cell's text, or the exact reason a cell is not a number, can be had later for any row.
use std::ops::Range;

use super::fast::FastRows;
use super::pipeline::Plan;
use super::row::{RowRules, SKIP, check_order, data_range};
use crate::error::Reason;

/// Rows of one block, in file order.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Block {
    /// Each row's stamp \[ns\] (empty without a time column).
    pub t_ns: Vec<i64>,
    /// Each row's 1-based line number.
    pub lines: Vec<u64>,
    /// Per wanted column, each row's value.
    pub values: Vec<Vec<f64>>,
}

impl Block {
    pub(crate) fn new(columns: usize) -> Block {
        Block {
            values: vec![Vec::new(); columns],
            ..Block::default()
        }
    }

    /// Rows in the block.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }
}

/// A parsed block: its rows (a value is NaN where the cell is empty or not a number: its text
/// says which), the bytes they came from, and the first error of a whole row, which ends it.
#[derive(Debug)]
pub(crate) struct Rows {
    pub block: Block,
    pub bytes: Vec<u8>,
    /// Each row's trimmed line in `bytes`, if the plan keeps them (else a line is found again
    /// from its number, [`Rows::line`]).
    pub spans: Vec<Range<usize>>,
    /// The line number of the block's first byte.
    pub first_line: u64,
    /// The first row with a value that is NaN (a cell empty or not a number), if any.
    pub first_nan: Option<usize>,
    /// A row that could not be read (cell count, time, order), after the rows, with its line.
    pub error: Option<(u64, Reason)>,
    /// The file offset after the block.
    pub end_byte: u64,
    /// Rows read by the fast path.
    pub fast_rows: usize,
}

impl Rows {
    /// An empty block's rows, its buffers to be filled by [`parse_rows`].
    pub fn empty() -> Rows {
        Rows {
            block: Block::default(),
            bytes: Vec::new(),
            spans: Vec::new(),
            first_line: 0,
            first_nan: None,
            error: None,
            end_byte: 0,
            fast_rows: 0,
        }
    }

    /// Empties everything but the bytes for a block of `columns` wanted columns starting at
    /// `first_line`, keeping the buffers' memory.
    fn reset(&mut self, columns: usize, first_line: u64, end_byte: u64) {
        self.block.t_ns.clear();
        self.block.lines.clear();
        self.block.values.resize_with(columns, Vec::new);
        self.block.values.iter_mut().for_each(Vec::clear);
        self.spans.clear();
        self.first_line = first_line;
        self.first_nan = None;
        self.error = None;
        self.end_byte = end_byte;
        self.fast_rows = 0;
    }

    /// Row `r`'s trimmed line.
    pub fn line(&self, r: usize) -> &[u8] {
        if let Some(span) = self.spans.get(r) {
            return &self.bytes[span.clone()];
        }
        // the line's start: after the line end before it
        let skip = (self.block.lines[r] - self.first_line) as usize;
        let start = if skip == 0 {
            0
        } else {
            memchr::memchr_iter(b'\n', &self.bytes)
                .nth(skip - 1)
                .map_or(self.bytes.len(), |i| i + 1)
        };
        let end =
            memchr::memchr(b'\n', &self.bytes[start..]).map_or(self.bytes.len(), |i| start + i);
        let raw = &self.bytes[start..end];
        data_range(raw).map_or(&raw[..0], |range| &raw[range])
    }
}

/// Where each of `columns` columns goes among `wanted` ([`SKIP`] if not read; a column wanted
/// twice goes to its last place), and whether every column is wanted at most once (the fast
/// path declines every line otherwise).
pub(crate) fn slots(columns: usize, wanted: &[usize]) -> (Vec<usize>, bool) {
    let mut slots = vec![SKIP; columns];
    let mut once = true;
    for (i, &k) in wanted.iter().enumerate() {
        if let Some(slot) = slots.get_mut(k) {
            once &= *slot == SKIP;
            *slot = i;
        } else {
            once = false;
        }
    }
    (slots, once)
}

/// [`parse_rows`] into new buffers.
#[cfg(test)]
pub(crate) fn parse_bytes(plan: &Plan, bytes: Vec<u8>, first_line: u64, end_byte: u64) -> Rows {
    let mut rows = Rows::empty();
    rows.bytes = bytes;
    parse_rows(plan, rows, first_line, end_byte)
}

/// Parses the data lines of `rows.bytes` (whose first line is `first_line`): every cell count,
/// stamp and value of the wanted columns, stamps increasing within the block. The other
/// buffers of `rows` (a block handed back, [`super::pipeline::Pipeline::recycle`]) are cleared
/// and filled again: their memory is reused rather than allocated and faulted in per block.
pub(crate) fn parse_rows(plan: &Plan, mut rows: Rows, first_line: u64, end_byte: u64) -> Rows {
    let rules = plan.rules.rules();
    let wanted = &plan.wanted;
    let (slots, once) = slots(rules.columns.len(), wanted);
    let fast = (once && plan.fast_path)
        .then(|| FastRows::new(rules, slots))
        .flatten();
    rows.reset(wanted.len(), first_line, end_byte);
    let bytes = std::mem::take(&mut rows.bytes);
    // room for the rows the first line suggests (a tenth more)
    let first_len = memchr::memchr(b'\n', &bytes)
        .map_or(bytes.len(), |i| i + 1)
        .max(1);
    let estimate = bytes.len() / first_len + bytes.len() / first_len / 10 + 1;
    for column in rows.block.values.iter_mut() {
        column.reserve(estimate);
    }
    rows.block.lines.reserve(estimate);
    if plan.keep_spans {
        rows.spans.reserve(estimate);
    }
    if !matches!(rules.time, super::reader::TimeSource::None) {
        rows.block.t_ns.reserve(estimate);
    }
    let mut cells: Vec<Range<usize>> = Vec::with_capacity(rules.columns.len());
    let mut start = 0;
    let mut line_no = first_line;
    let mut previous = None;
    while start < bytes.len() {
        let no = line_no;
        line_no += 1;
        let row = fast
            .as_ref()
            .and_then(|f| f.row(&bytes[start..], &mut rows.block.values));
        let fast_row = row.is_some();
        let (span, t) = match row {
            Some(row) => {
                let span = start..start + row.len;
                start += row.taken;
                rows.fast_rows += 1;
                (span, row.t_ns)
            }
            None => {
                let end = memchr::memchr(b'\n', &bytes[start..]).map_or(bytes.len(), |i| start + i);
                let raw_start = start;
                start = end + 1;
                let Some(range) = data_range(&bytes[raw_start..end]) else {
                    continue;
                };
                let span = raw_start + range.start..raw_start + range.end;
                let line = &bytes[span.clone()];
                match full_row(rules, wanted, line, &mut cells, &mut rows.block.values) {
                    Ok(t) => (span, t),
                    Err(reason) => {
                        rows.error = Some((no, reason));
                        break;
                    }
                }
            }
        };
        if let Some(t) = t {
            if let Err(reason) = check_order(previous, t) {
                // the row's values were pushed: take them back
                for column in rows.block.values.iter_mut() {
                    column.pop();
                }
                rows.error = Some((no, reason));
                break;
            }
            rows.block.t_ns.push(t);
            previous = Some(t);
        }
        if rows.first_nan.is_none()
            && !fast_row
            && rows
                .block
                .values
                .iter()
                .any(|c| c.last().is_some_and(|v| v.is_nan()))
        {
            rows.first_nan = Some(rows.block.lines.len());
        }
        rows.block.lines.push(no);
        if plan.keep_spans {
            rows.spans.push(span);
        }
    }
    rows.bytes = bytes;
    rows
}

/// A row by the full rules: its cell count and stamp (an error ends the block) and its wanted
/// values (NaN for a cell that is empty or not a number, whose reason is had again on demand).
fn full_row(
    rules: RowRules<'_>,
    wanted: &[usize],
    line: &[u8],
    cells: &mut Vec<Range<usize>>,
    values: &mut [Vec<f64>],
) -> Result<Option<i64>, Reason> {
    rules.split(line, cells)?;
    let t = rules.time(line, cells)?;
    for (column, &k) in values.iter_mut().zip(wanted) {
        column.push(
            rules
                .number(line, cells, k)
                .ok()
                .flatten()
                .unwrap_or(f64::NAN),
        );
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::dialect::Separator;
    use crate::table::names::Role;
    use crate::table::reader::{Column, TimeSource};
    use crate::table::row::OwnedRules;
    use crate::table::time::TimeBasis;
    use crate::table::units::TimeUnit;
    use proptest::prelude::*;

    fn plan(columns: usize, separator: Separator, time: TimeSource, wanted: Vec<usize>) -> Plan {
        let columns = (0..columns)
            .map(|k| Column {
                name: format!("c{k}"),
                unit_text: None,
                unit: None,
                role: Role::Other,
            })
            .collect();
        Plan {
            rules: OwnedRules {
                separator,
                plain: false,
                columns,
                time,
                check_integral: false,
            },
            wanted,
            fast_path: true,
            keep_spans: true,
        }
    }

    /// Values as bits, stamps, lines, line texts and the error of a parsed block.
    type Seen = (
        Vec<Vec<u64>>,
        Vec<i64>,
        Vec<u64>,
        Vec<String>,
        Option<(u64, String)>,
    );

    /// The rows of both paths, with the values as bits (NaN marks are compared too).
    fn both(plan: &mut Plan, text: &str) -> [Seen; 2] {
        [true, false].map(|fast| {
            plan.fast_path = fast;
            let rows = parse_bytes(plan, text.as_bytes().to_vec(), 1, 0);
            let lines: Vec<String> = (0..rows.block.len())
                .map(|r| String::from_utf8_lossy(rows.line(r)).into_owned())
                .collect();
            // without spans, each line is found again from its number
            plan.keep_spans = false;
            let bare = parse_bytes(plan, text.as_bytes().to_vec(), 1, 0);
            plan.keep_spans = true;
            assert!(bare.spans.is_empty());
            for (r, line) in lines.iter().enumerate() {
                assert_eq!(String::from_utf8_lossy(bare.line(r)), *line);
            }
            let first_nan =
                (0..rows.block.len()).find(|&r| rows.block.values.iter().any(|c| c[r].is_nan()));
            assert_eq!(rows.first_nan, first_nan);
            (
                rows.block
                    .values
                    .iter()
                    .map(|c| c.iter().map(|v| v.to_bits()).collect())
                    .collect(),
                rows.block.t_ns.clone(),
                rows.block.lines.clone(),
                lines,
                rows.error.map(|(l, r)| (l, r.to_string())),
            )
        })
    }

    /// A cell as a logger might write it, or as a person might mangle it.
    fn cell() -> impl Strategy<Value = String> {
        prop_oneof![
            6 => proptest::num::f64::NORMAL.prop_map(|v| format!("{v}")),
            4 => (proptest::num::f64::NORMAL, 0usize..17).prop_map(|(v, d)| format!("{v:.d$}")),
            2 => (proptest::num::f64::NORMAL, 0usize..17).prop_map(|(v, d)| format!("{v:.d$e}")),
            2 => (0i64..1_000_000_000).prop_map(|v| v.to_string()),
            1 => Just(String::new()),
            1 => Just(" 1.5 ".to_string()),
            1 => Just("\"2,5\"".to_string()),
            1 => Just("nan".to_string()),
            1 => Just("inf".to_string()),
            1 => Just("abc".to_string()),
            1 => Just("1e".to_string()),
            1 => Just("00000000000000000000012.5".to_string()),
            2 => proptest::sample::select(vec![
                "1e400", "-1e400", "1e-400", "-.5", "+.5e-3", "1.e5", "Infinity", "-inf", "NaN",
                "1.5e+", "1d5", "0x1p3", "1_000", "+", "-", ".", "e3", "1.2.3", "--1", "+-1",
                "4.9e-324", "2.2250738585072011e-308", "1.7976931348623157e308",
                "123456789012345678901234567890", "0.000000000000000000000000000001",
            ])
            .prop_map(str::to_string),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn the_fast_path_reads_every_line_as_the_full_rules_do(
            rows in proptest::collection::vec(
                (0u64..3, proptest::collection::vec(cell(), 3), 0u8..8),
                1..40,
            ),
            wanted in proptest::sample::subsequence(vec![1usize, 2, 3], 0..=3),
            sep in prop_oneof![Just(Separator::Comma), Just(Separator::Semicolon), Just(Separator::Tab)],
            crlf in any::<bool>(),
        ) {
            let s = match sep { Separator::Comma => ",", Separator::Semicolon => ";", _ => "\t" };
            let mut text = String::new();
            let mut t = 0u64;
            for (step, cells, kind) in &rows {
                t += step;
                let line = match kind {
                    0 => "# a comment".to_string(),
                    1 => String::new(),
                    2 => format!("{}{s}{}", t as f64 * 0.005, cells.join(s)),
                    3 => format!("{}{s}{}{s}9", t as f64 * 0.005, cells.join(s)),
                    _ => format!("{:.3}{s}{}", t as f64 * 0.005, cells.join(s)),
                };
                text += &line;
                text += if crlf { "\r\n" } else { "\n" };
            }
            let time = TimeSource::Column { index: 0, unit: TimeUnit::S, basis: TimeBasis::Header };
            let mut p = plan(4, sep, time, wanted);
            let [fast, full] = both(&mut p, &text);
            prop_assert_eq!(fast, full);
        }
    }

    #[test]
    fn a_plain_file_of_numbers_takes_the_fast_path_too() {
        let mut p = plan(1, Separator::Comma, TimeSource::None, vec![0]);
        p.rules.plain = true;
        let text = "0.5\n-1.25e-3\n\n# note\n 7 \n1,5\n3";
        let [fast, full] = both(&mut p, text);
        assert_eq!(fast, full);
        assert_eq!(fast.0[0].len(), 5);
    }

    #[test]
    fn lines_as_loggers_write_them_all_take_the_fast_path() {
        let time = TimeSource::Column {
            index: 0,
            unit: TimeUnit::S,
            basis: TimeBasis::Header,
        };
        let p = plan(4, Separator::Comma, time, vec![1, 3]);
        let text = "0.000,0.4953254876,-1,2.5e-3\r\n0.005,1e22,x,-0\n1700000000.010000001,7,,0.25";
        let rows = parse_bytes(&p, text.as_bytes().to_vec(), 1, 0);
        assert_eq!((rows.block.len(), rows.fast_rows), (3, 3));
        assert_eq!(rows.block.t_ns, [0, 5_000_000, 1_700_000_000_010_000_001]);
        assert_eq!(rows.block.values[0], [0.4953254876, 1e22, 7.0]);
        assert_eq!(rows.block.values[1], [2.5e-3, -0.0, 0.25]);
        assert_eq!(rows.line(2), b"1700000000.010000001,7,,0.25");
    }
}
