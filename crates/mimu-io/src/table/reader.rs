//! [`TableReader`]: the one streaming reader of tabular text logs. Every command's CSV input goes
//! through it: the IMU frame and sample readers, `mimu allan`, `mimu filter` and the truth of
//! `mimu compare`.
use std::collections::VecDeque;
use std::ops::Range;
use std::path::Path;

use super::block::Rows;
use super::dialect::{Separator, cell_text, split, strip_bom};
use super::names::{Role, TimeKind, role_of};
use super::pipeline::{Pipeline, Plan};
use super::row::{OwnedRules, RowRules, check_order};
use super::time::{Decimal, TimeBasis, decide_unit};
use super::units::{TimeUnit, Unit, parse_unit, split_name_unit};
use crate::error::{Error, Reason, Result};
use crate::text::{LineReader, comment_setting};

/// Data rows looked at to decide a time column's unit when nothing states it (every later row
/// is checked against the decision).
pub const TIME_PROBE_ROWS: usize = 4096;

/// Options of [`TableReader::open`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TableOptions {
    /// The unit of the time column, overriding what the header states or the values suggest.
    pub time_unit: Option<TimeUnit>,
    /// Leave time columns as text: no unit decided, no stamps, no order check (for a reader
    /// that only copies them through, as `mimu filter` does).
    pub time_as_text: bool,
    /// Threads that parse blocks of rows ahead of the caller (0: every core, at most 8; one:
    /// on the caller's thread).
    pub threads: usize,
}

/// One column of a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The name as written, without its unit.
    pub name: String,
    /// The unit text the header (or a units row) gives, if any.
    pub unit_text: Option<String>,
    /// That unit, if mimu knows it.
    pub unit: Option<Unit>,
    /// What the column holds.
    pub role: Role,
}

/// How the time of a row is read.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeSource {
    /// One column in a unit.
    Column {
        /// 0-based column.
        index: usize,
        /// Its unit.
        unit: TimeUnit,
        /// How the unit was decided.
        basis: TimeBasis,
    },
    /// A ROS stamp split in two integer columns, seconds and nanoseconds.
    SecNanosec {
        /// 0-based column of the seconds.
        sec: usize,
        /// 0-based column of the nanoseconds.
        nanosec: usize,
    },
    /// No time column.
    None,
}

impl TimeSource {
    /// A sentence for `mimu info`: which column, which unit, and why.
    pub fn describe(&self, columns: &[Column]) -> String {
        match self {
            TimeSource::Column { index, unit, basis } => {
                format!("column `{}` in {unit} ({basis})", columns[*index].name)
            }
            TimeSource::SecNanosec { sec, nanosec } => format!(
                "columns `{}` [s] + `{}` [ns] (a split ROS stamp)",
                columns[*sec].name, columns[*nanosec].name
            ),
            TimeSource::None => "no time column".to_string(),
        }
    }
}

/// A streaming reader of a CSV-like text table: the header (names, units, roles), the dialect,
/// the time column read exactly as integer nanoseconds, and rows one at a time with typed
/// errors naming the file, line and column. Past the header, rows come from blocks of about
/// 1 MiB of whole lines parsed ahead on [`TableOptions::threads`] worker threads (`pipeline.rs`,
/// `block.rs`): memory is those blocks, two per thread, whatever the length of the file (plus,
/// while a time unit is decided from the values, the first [`TIME_PROBE_ROWS`] lines). A value
/// is the same to the bit, and an error names the same line and reason, on any number of
/// threads.
///
/// Rules:
/// - separators: comma, semicolon (with `,` decimals allowed), tab or blanks; a UTF-8 BOM, CRLF
///   line ends and quoted cells are accepted;
/// - lines starting with `#` are comments (`# key=value` before the header are settings, see
///   [`TableReader::settings`]), except a `#`-prefixed header such as EuRoC's `#timestamp [ns],...`;
/// - a row of units may follow the header (every cell a unit or empty);
/// - a file of numbers without a header is one column named `value` (plain text);
/// - time must strictly increase; every row has the header's number of cells.
///
/// # Examples
/// ```
/// use mimu_io::table::{TableReader, TableOptions};
/// let path = std::env::temp_dir().join(format!("mimu-table-doc-{}.csv", std::process::id()));
/// std::fs::write(&path, "\u{feff}t;gx [deg/s];gy\r\n0;1,5;2\r\n0.01;3;4\r\n").unwrap();
/// let mut t = TableReader::open(&path, &TableOptions::default()).unwrap();
/// assert_eq!(t.columns()[1].name, "gx");
/// assert!(t.next_row().unwrap());
/// assert_eq!(t.t_ns().unwrap(), Some(0));
/// assert_eq!(t.number(1).unwrap(), Some(1.5));
/// assert!(t.next_row().unwrap());
/// assert_eq!(t.t_ns().unwrap(), Some(10_000_000));
/// assert!(!t.next_row().unwrap());
/// std::fs::remove_file(path).unwrap();
/// ```
pub struct TableReader {
    lines: LineReader,
    /// what the header decided: the separator, columns, time source and the per-row rules
    header: OwnedRules,
    settings: Vec<(String, String)>,
    /// lines read ahead (while deciding the time unit), replayed first
    ahead: VecDeque<(u64, Vec<u8>)>,
    /// the current row when it is a replayed one (`block_row` is `None`)
    line: Vec<u8>,
    /// the blocks of rows parsed ahead, once the replayed rows are done
    pipeline: Option<Pipeline>,
    /// the block the current row is in, and the index of the next row in it
    block: Option<Rows>,
    next_in_block: usize,
    /// the current row's index in `block`, when it is from a block
    block_row: Option<usize>,
    /// per column, its place among the columns the blocks read as numbers
    slot_of: Vec<usize>,
    /// the columns the caller reads as numbers (all if `None`), set before the first block
    read_only: Option<Vec<usize>>,
    threads: usize,
    line_no: u64,
    cells: Vec<Range<usize>>,
    last_t_ns: Option<i64>,
    header_line: u64,
    rows: u64,
}

impl TableReader {
    /// Opens `path` and reads its header (and, if needed, the rows that decide the time unit).
    pub fn open(path: &Path, options: &TableOptions) -> Result<Self> {
        let mut lines = LineReader::open(path)?;
        let mut settings = Vec::new();
        let mut any = false;
        let header: Vec<u8>;
        let header_line;
        loop {
            if !lines.advance()? {
                return Err(lines.error(if any { Reason::NoData } else { Reason::Empty }));
            }
            any = true;
            let raw = lines.current();
            let line = if lines.line_no() == 1 {
                strip_bom(raw)
            } else {
                raw
            };
            let trimmed = line.trim_ascii();
            if trimmed.is_empty() {
                continue;
            }
            if trimmed[0] == b'#' {
                if let Some((k, v)) = comment_setting(trimmed) {
                    settings.push((k.to_string(), v.to_string()));
                    continue;
                }
                // a `#`-prefixed header (EuRoC) names a time or channel column
                let text = String::from_utf8_lossy(&trimmed[1..]).into_owned();
                let sep = Separator::detect(&text);
                let mut cells = Vec::new();
                split(text.as_bytes(), sep, &mut cells);
                let names_a_column = cells.len() > 1
                    && cells.iter().any(|r| {
                        let (n, _) = split_name_unit(&cell_text(text.as_bytes(), r.clone()));
                        !matches!(role_of(&n), Role::Other)
                    });
                if !names_a_column {
                    continue;
                }
            }
            header = trimmed.to_vec();
            header_line = lines.line_no();
            break;
        }
        let text = String::from_utf8(header.clone()).map_err(|_| {
            Error::content(
                path,
                crate::Location::Line(header_line),
                Reason::BadHeader("not UTF-8 text".into()),
            )
        })?;
        let separator = Separator::detect(&text);
        let mut cells = Vec::new();
        split(&header, separator, &mut cells);
        let plain = cells
            .iter()
            .all(|r| Decimal::parse(&String::from_utf8_lossy(&header[r.clone()]), false).is_some());
        let mut reader = TableReader {
            lines,
            header: OwnedRules {
                separator,
                plain,
                columns: Vec::new(),
                time: TimeSource::None,
                check_integral: false,
            },
            settings,
            ahead: VecDeque::new(),
            line: Vec::new(),
            pipeline: None,
            block: None,
            next_in_block: 0,
            block_row: None,
            slot_of: Vec::new(),
            read_only: None,
            threads: options.threads,
            line_no: 0,
            cells: Vec::new(),
            last_t_ns: None,
            header_line,
            rows: 0,
        };
        if plain {
            if cells.len() != 1 {
                return Err(reader.error_at(
                    header_line,
                    Reason::BadHeader(
                        "a CSV needs a header row naming its columns (the first row is numbers)"
                            .into(),
                    ),
                ));
            }
            reader.header.columns.push(Column {
                name: "value".into(),
                unit_text: None,
                unit: None,
                role: Role::Other,
            });
            reader.ahead.push_back((header_line, header));
            return Ok(reader);
        }
        for r in &cells {
            let (name, unit_text) = split_name_unit(&cell_text(&header, r.clone()));
            if name.is_empty() {
                return Err(reader.error_at(
                    header_line,
                    Reason::BadHeader(format!(
                        "column {} has no name",
                        reader.header.columns.len() + 1
                    )),
                ));
            }
            let role = role_of(&name);
            let unit = unit_text.as_deref().and_then(parse_unit);
            reader.header.columns.push(Column {
                name,
                unit_text,
                unit,
                role,
            });
        }
        reader.read_units_row()?;
        if !options.time_as_text {
            reader.choose_time(header_line, options)?;
        }
        Ok(reader)
    }

    /// A row after the header whose every cell is a unit (or empty) gives the units.
    fn read_units_row(&mut self) -> Result<()> {
        loop {
            if !self.lines.advance()? {
                return Ok(());
            }
            let line = self.lines.current().trim_ascii().to_vec();
            if line.is_empty() || line[0] == b'#' {
                continue;
            }
            let no = self.lines.line_no();
            split(&line, self.header.separator, &mut self.cells);
            let texts: Vec<String> = self
                .cells
                .iter()
                .map(|r| cell_text(&line, r.clone()))
                .collect();
            let is_units = texts.len() == self.header.columns.len()
                && texts.iter().any(|t| !t.is_empty())
                && texts.iter().all(|t| {
                    let t = t.trim_matches(['[', ']', '(', ')']);
                    t.is_empty() || parse_unit(t).is_some()
                });
            if !is_units {
                self.ahead.push_back((no, line));
                return Ok(());
            }
            for (c, t) in self.header.columns.iter_mut().zip(texts) {
                let t = t.trim_matches(['[', ']', '(', ')']).to_string();
                if t.is_empty() {
                    continue;
                }
                let unit = parse_unit(&t);
                if let Some(h) = c.unit
                    && Some(h) != unit
                {
                    return Err(self.lines.error(Reason::BadHeader(format!(
                        "column `{}` is in {h} by its header but {t} by the units row",
                        c.name
                    ))));
                }
                c.unit = unit;
                c.unit_text = Some(t);
            }
            return Ok(());
        }
    }

    fn choose_time(&mut self, header_line: u64, options: &TableOptions) -> Result<()> {
        let find = |kind: TimeKind| {
            self.header
                .columns
                .iter()
                .position(|c| c.role == Role::Time(kind))
        };
        if let (Some(sec), Some(nanosec)) = (find(TimeKind::Sec), find(TimeKind::Nanosec)) {
            self.header.time = TimeSource::SecNanosec { sec, nanosec };
            return Ok(());
        }
        let best = self
            .header
            .columns
            .iter()
            .enumerate()
            .filter_map(|(k, c)| match c.role {
                Role::Time(TimeKind::Stamp { rank }) => Some((rank, k)),
                _ => None,
            })
            .min();
        let Some((rank, index)) = best else {
            return Ok(());
        };
        let col = &self.header.columns[index];
        let stated = match (col.unit, &col.unit_text) {
            (Some(Unit::Time(u)), _) => Some(u),
            (None, None) => None,
            (_, Some(t)) => {
                return Err(self.error_at(
                    header_line,
                    Reason::BadHeader(format!(
                        "time column `{}` has the unit `{t}`, not a time unit (s, ms, us, ns)",
                        col.name
                    )),
                ));
            }
            (Some(u), None) => {
                return Err(self.error_at(
                    header_line,
                    Reason::BadHeader(format!("time column `{}` in {u}", col.name)),
                ));
            }
        };
        // ROS stamps written by rostopic echo -p (`field.header.stamp`, `%time`) are ns
        let ros_ns = rank == 0 || rank == 3;
        let (unit, basis) = match (options.time_unit, stated) {
            (Some(u), _) => (u, TimeBasis::Option),
            (None, Some(u)) => (u, TimeBasis::Header),
            (None, None) if ros_ns => (TimeUnit::Ns, TimeBasis::Name),
            (None, None) => {
                let (u, why) = self.probe_time_unit(index)?;
                self.header.check_integral = u == TimeUnit::Ns;
                (u, TimeBasis::Values(why))
            }
        };
        if unit == TimeUnit::Ns {
            self.header.check_integral = true;
        }
        self.header.time = TimeSource::Column { index, unit, basis };
        Ok(())
    }

    /// Reads up to [`TIME_PROBE_ROWS`] data rows ahead and decides the unit of column `index`.
    fn probe_time_unit(&mut self, index: usize) -> Result<(TimeUnit, String)> {
        let mut values = Vec::new();
        let mut k = 0;
        while values.len() < TIME_PROBE_ROWS {
            let (no, line) = if k < self.ahead.len() {
                let (no, line) = &self.ahead[k];
                (*no, line.clone())
            } else {
                if !self.lines.advance()? {
                    break;
                }
                let line = self.lines.current().trim_ascii().to_vec();
                let no = self.lines.line_no();
                if line.is_empty() || line[0] == b'#' {
                    continue;
                }
                self.ahead.push_back((no, line.clone()));
                (no, line)
            };
            k += 1;
            split(&line, self.header.separator, &mut self.cells);
            if self.cells.len() != self.header.columns.len() {
                return Err(self.error_at(
                    no,
                    Reason::ColumnCount {
                        expected: self.header.columns.len(),
                        found: self.cells.len(),
                    },
                ));
            }
            let r = self.cells[index].clone();
            let text = String::from_utf8_lossy(&line[r]).into_owned();
            let d =
                Decimal::parse(&text, self.header.separator.decimal_comma()).ok_or_else(|| {
                    self.error_at(
                        no,
                        Reason::NotANumber {
                            column: index + 1,
                            name: self.header.columns[index].name.clone(),
                            cell: text.clone(),
                        },
                    )
                })?;
            values.push(d);
        }
        if values.is_empty() {
            return Err(self.error_at(self.lines.line_no(), Reason::NoData));
        }
        decide_unit(&values).map_err(|why| {
            self.error_at(
                self.ahead.front().map_or(0, |a| a.0),
                Reason::Invalid(format!(
                    "time column `{}`: {why}",
                    self.header.columns[index].name
                )),
            )
        })
    }

    fn error_at(&self, line: u64, reason: Reason) -> Error {
        Error::content(self.lines.path(), crate::Location::Line(line), reason)
    }

    /// An error at the current row.
    pub fn error(&self, reason: Reason) -> Error {
        self.error_at(self.line_no, reason)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        self.lines.path()
    }

    /// The columns, in file order.
    pub fn columns(&self) -> &[Column] {
        &self.header.columns
    }

    /// `# key=value` settings found before the header (`gyro_unit`, `rate_hz`, ...).
    pub fn settings(&self) -> &[(String, String)] {
        &self.settings
    }

    /// The value of setting `key`, if the file has it.
    pub fn setting(&self, key: &str) -> Option<&str> {
        self.settings
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// How the time of a row is read.
    pub fn time_source(&self) -> &TimeSource {
        &self.header.time
    }

    /// The separator found.
    pub fn separator(&self) -> Separator {
        self.header.separator
    }

    /// True for a headerless file of numbers, one per line.
    pub fn is_plain(&self) -> bool {
        self.header.plain
    }

    /// The 1-based line of the header (of the first row for plain text).
    pub fn header_line(&self) -> u64 {
        self.header_line
    }

    /// The 1-based line of the current row.
    pub fn line_no(&self) -> u64 {
        self.line_no
    }

    /// Data rows read so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Bytes consumed so far (up to the end of the block of the current row).
    pub fn bytes_read(&self) -> u64 {
        match &self.block {
            Some(rows) => rows.end_byte,
            None => self.lines.bytes_read(),
        }
    }

    /// Size of the file.
    pub fn bytes_total(&self) -> u64 {
        self.lines.bytes_total()
    }

    /// Whether rows read ahead (while deciding the time unit) are still to be replayed.
    pub(crate) fn has_rows_ahead(&self) -> bool {
        !self.ahead.is_empty()
    }

    /// The last stamp read [ns].
    pub(crate) fn last_stamp(&self) -> Option<i64> {
        self.last_t_ns
    }

    /// An error at `line`.
    pub(crate) fn error_on(&self, line: u64, reason: Reason) -> Error {
        self.error_at(line, reason)
    }

    /// The line reader, for block reads.
    pub(crate) fn lines_mut(&mut self) -> &mut LineReader {
        &mut self.lines
    }

    /// Counts a block read past the streaming reader: its rows, last line and last stamp.
    pub(crate) fn finish_block(&mut self, block: &super::bulk::Block) {
        self.rows += block.len() as u64;
        if let Some(&line) = block.lines.last() {
            self.line_no = line;
        }
        if let Some(&t) = block.t_ns.last() {
            self.last_t_ns = Some(t);
        }
    }

    /// The per-row rules the header decided.
    pub(crate) fn rules(&self) -> RowRules<'_> {
        self.header.rules()
    }

    /// Says which columns the caller will read as numbers ([`TableReader::number`],
    /// [`TableReader::required`]), so that the blocks parse only those (any other column still
    /// reads, more slowly). Takes effect if called before the first row past the header.
    pub fn read_only(&mut self, columns: &[usize]) {
        self.read_only = Some(columns.to_vec());
    }

    /// The header's rules, owned (for worker threads).
    pub(crate) fn owned_rules(&self) -> OwnedRules {
        self.header.clone()
    }

    /// Whether the streaming reader has parsed blocks of its own (then rows are read through it).
    pub(crate) fn streams_blocks(&self) -> bool {
        self.pipeline.is_some()
    }

    /// Moves to the next data row (`false` at the end). Checks the number of cells and that the
    /// time increases.
    pub fn next_row(&mut self) -> Result<bool> {
        let Some((no, line)) = self.ahead.pop_front() else {
            return self.next_block_row();
        };
        self.line = line;
        self.block_row = None;
        self.line_no = no;
        let mut cells = std::mem::take(&mut self.cells);
        let parsed = (|| {
            let rules = self.rules();
            rules.split(&self.line, &mut cells)?;
            let t = rules.time(&self.line, &cells)?;
            if let Some(t) = t {
                check_order(self.last_t_ns, t)?;
            }
            Ok(t)
        })();
        self.cells = cells;
        self.rows += 1;
        match parsed {
            Ok(Some(t)) => self.last_t_ns = Some(t),
            Ok(None) => {}
            Err(reason) => return Err(self.error(reason)),
        }
        Ok(true)
    }

    /// The next row from the blocks parsed ahead.
    fn next_block_row(&mut self) -> Result<bool> {
        loop {
            if let Some(rows) = &mut self.block {
                let r = self.next_in_block;
                if r < rows.block.len() {
                    self.next_in_block += 1;
                    self.block_row = Some(r);
                    self.line_no = rows.block.lines[r];
                    if let Some(&t) = rows.block.t_ns.get(r) {
                        self.last_t_ns = Some(t);
                    }
                    self.rows += 1;
                    return Ok(true);
                }
                if let Some((line, reason)) = rows.error.take() {
                    self.block_row = None;
                    self.line_no = line;
                    return Err(self.error(reason));
                }
            }
            if self.pipeline.is_none() {
                let wanted = self
                    .read_only
                    .clone()
                    .unwrap_or_else(|| (0..self.header.columns.len()).collect());
                self.slot_of = super::block::slots(self.header.columns.len(), &wanted).0;
                let remaining = self
                    .lines
                    .bytes_total()
                    .saturating_sub(self.lines.bytes_read());
                let plan = Plan {
                    rules: self.owned_rules(),
                    wanted,
                    fast_path: true,
                    keep_spans: true,
                };
                self.pipeline = Some(Pipeline::new(plan, self.threads, remaining));
            }
            let (Some(pipeline), lines) = (self.pipeline.as_mut(), &mut self.lines) else {
                return Ok(false);
            };
            let Some(rows) = pipeline.next(lines)? else {
                self.block = None;
                self.block_row = None;
                return Ok(false);
            };
            if let Some(&t) = rows.block.t_ns.first()
                && let Err(reason) = check_order(self.last_t_ns, t)
            {
                self.block_row = None;
                self.line_no = rows.block.lines[0];
                return Err(self.error(reason));
            }
            if let (Some(old), Some(pipeline)) = (self.block.replace(rows), self.pipeline.as_mut())
            {
                pipeline.recycle(old);
            }
            self.next_in_block = 0;
        }
    }

    /// The time of the current row in nanoseconds (`None` without a time column).
    pub fn t_ns(&self) -> Result<Option<i64>> {
        Ok(match &self.header.time {
            TimeSource::None => None,
            _ => self.last_t_ns,
        })
    }

    fn current_line(&self) -> &[u8] {
        match (self.block_row, &self.block) {
            (Some(r), Some(rows)) => rows.line(r),
            _ => &self.line,
        }
    }

    /// The cells of the current row (those of a replayed row are kept; a block's are split anew).
    fn current_cells(&self) -> std::borrow::Cow<'_, [Range<usize>]> {
        if self.block_row.is_none() {
            return std::borrow::Cow::Borrowed(&self.cells);
        }
        let mut cells = Vec::new();
        // a row of a block has the header's cell count: the split cannot fail
        let _ = self.rules().split(self.current_line(), &mut cells);
        std::borrow::Cow::Owned(cells)
    }

    /// The text of cell `k` of the current row (empty if it is not UTF-8).
    pub fn text(&self, k: usize) -> &str {
        let line = self.current_line();
        self.current_cells()
            .get(k)
            .and_then(|r| std::str::from_utf8(&line[r.clone()]).ok())
            .unwrap_or("")
    }

    /// The value of cell `k` of the current row parsed with its block, if it was and is a number.
    fn parsed(&self, k: usize) -> Option<f64> {
        let (r, rows) = (self.block_row?, self.block.as_ref()?);
        let v = *rows.block.values.get(*self.slot_of.get(k)?)?.get(r)?;
        (!v.is_nan()).then_some(v)
    }

    /// Cell `k` of the current row as a finite number; `None` when the cell is empty.
    pub fn number(&self, k: usize) -> Result<Option<f64>> {
        if let Some(v) = self.parsed(k) {
            return Ok(Some(v));
        }
        self.rules()
            .number(self.current_line(), &self.current_cells(), k)
            .map_err(|r| self.error(r))
    }

    /// Cell `k` as a finite number; an empty cell is an error too.
    pub fn required(&self, k: usize) -> Result<f64> {
        if let Some(v) = self.parsed(k) {
            return Ok(v);
        }
        self.rules()
            .required(self.current_line(), &self.current_cells(), k)
            .map_err(|r| self.error(r))
    }
}
