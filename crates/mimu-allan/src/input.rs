//! Reading a log once into per-channel sample vectors: plain text (one number per line) or a
//! CSV with a header whose column `t` (seconds) gives the rate and whose other columns are
//! channels. A header cell may carry its unit as `gx[deg/s]` or `gx (deg/s)`.
//!
//! The file is streamed in 4 MiB chunks (no copy of the whole text is held), so the memory is the
//! samples themselves. Every bad cell is an error naming the file, line and column.
use std::path::Path;

use crate::AllanError;

/// One column of samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Column name (without the unit), `"value"` for plain text.
    pub name: String,
    /// Unit from the header, if given.
    pub unit: Option<String>,
    /// The samples.
    pub samples: Vec<f64>,
}

impl Channel {
    /// True when the column counts samples (at least three, whole numbers rising by exactly 1,
    /// like a `n_samples` or `index` column): a counter, not a measurement.
    ///
    /// ```
    /// use mimu_allan::input::Channel;
    /// let c = |s: Vec<f64>| Channel { name: "n".into(), unit: None, samples: s };
    /// assert!(c(vec![7.0, 8.0, 9.0, 10.0]).counts_samples());
    /// assert!(!c(vec![7.0, 8.0, 9.5]).counts_samples());
    /// assert!(!c(vec![0.0, 1.0]).counts_samples());
    /// ```
    pub fn counts_samples(&self) -> bool {
        self.samples.len() >= 3
            && self.samples[0].fract() == 0.0
            && self.samples.windows(2).all(|w| w[1] - w[0] == 1.0)
    }
}

/// The channels of a log and its sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Channels in column order.
    pub channels: Vec<Channel>,
    /// Sample rate in Hz (given, or from the `t` column).
    pub rate_hz: f64,
}

/// The items named in `names`, in that order; a name no item has is an error message that
/// lists the names there are (`"no channel 'gz' (there are: gx, gy)"`).
///
/// ```
/// let v = vec![("gx", 1), ("gy", 2), ("gz", 3)];
/// let names = ["gz".to_string(), "gx".to_string()];
/// let p = mimu_allan::input::pick_named(v.clone(), &names, |e| e.0).unwrap();
/// assert_eq!(p, vec![("gz", 3), ("gx", 1)]);
/// let e = mimu_allan::input::pick_named(v, &["ax".to_string()], |e| e.0).unwrap_err();
/// assert_eq!(e, "no channel 'ax' (there are: gx, gy, gz)");
/// ```
pub fn pick_named<T>(
    mut items: Vec<T>,
    names: &[String],
    name_of: impl Fn(&T) -> &str,
) -> Result<Vec<T>, String> {
    let mut picked = Vec::with_capacity(names.len());
    for name in names {
        let Some(k) = items.iter().position(|c| name_of(c) == name) else {
            let have: Vec<&str> = items.iter().map(&name_of).collect();
            return Err(format!(
                "no channel '{name}' (there are: {})",
                have.join(", ")
            ));
        };
        picked.push(items.remove(k));
    }
    Ok(picked)
}

/// Relative disagreement between `--rate` and the `t` column above which the read fails.
pub const RATE_TOLERANCE: f64 = 0.01;

/// True when a given rate departs from the one the time stamps give by more than
/// [`RATE_TOLERANCE`] (relative).
pub fn rate_contradicts(given_hz: f64, from_stamps_hz: f64) -> bool {
    ((given_hz - from_stamps_hz) / from_stamps_hz).abs() > RATE_TOLERANCE
}

/// A `t` step longer than this many mean sample periods is a gap, and the read fails (with
/// `--rate`, each step is held to 0.5 to 1.5 periods as it is read).
pub const MAX_STEP_PERIODS: f64 = 1.5;

fn err(path: &Path, line: u64, reason: impl Into<String>) -> AllanError {
    AllanError::Input {
        path: path.display().to_string(),
        line,
        reason: reason.into(),
    }
}

fn parse_cell(path: &Path, line: u64, col: &str, cell: &str) -> Result<f64, AllanError> {
    let c = cell.trim_ascii();
    let v: f64 = c
        .parse()
        .map_err(|_| err(path, line, format!("column '{col}': '{c}' is not a number")))?;
    if !v.is_finite() {
        return Err(err(
            path,
            line,
            format!("column '{col}': '{c}' is not a finite number"),
        ));
    }
    Ok(v)
}

fn split_unit(h: &str) -> (String, Option<String>) {
    let h = h.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let (Some(a), true) = (h.find(open), h.ends_with(close)) {
            let name = h[..a].trim().to_string();
            let unit = h[a + 1..h.len() - 1].trim().to_string();
            return (name, Some(unit).filter(|u| !u.is_empty()));
        }
    }
    (h.to_string(), None)
}

fn is_time(name: &str) -> bool {
    matches!(
        name.to_ascii_lowercase().as_str(),
        "t" | "time" | "t_s" | "time_s"
    )
}

/// Reads a log. `rate_hz` is required for plain text and is checked against a `t` column.
///
/// # Examples
/// ```
/// let dir = std::env::temp_dir().join(format!("mimu-allan-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let f = dir.join("log.csv");
/// std::fs::write(&f, "t,gx[deg/s],gy\n0,1,2\n0.01,3,4\n0.02,5,6\n").unwrap();
/// let t = mimu_allan::input::read_table(&f, None).unwrap();
/// assert!((t.rate_hz - 100.0).abs() < 1e-9);
/// assert_eq!(t.channels[0].unit.as_deref(), Some("deg/s"));
/// assert_eq!(t.channels[1].samples, vec![2.0, 4.0, 6.0]);
/// let e = mimu_allan::input::read_table(&f, Some(50.0)).unwrap_err().to_string();
/// assert!(e.contains("log.csv:2") && e.contains("contradicts the t column"), "{e}");
/// ```
pub fn read_table(path: &Path, rate_hz: Option<f64>) -> Result<Table, AllanError> {
    read_table_columns(path, rate_hz, None)
}

/// [`read_table`] keeping only the columns named in `columns` (in that order), when given: the
/// other columns' cells are counted but neither parsed nor kept, and a name the header does not
/// have is an error on the header line that lists the columns there are.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("mimu-allan-doc-cols-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let f = dir.join("log.csv");
/// std::fs::write(&f, "t,gx,note,gy\n0,1,x,2\n0.01,3,y,4\n").unwrap();
/// let cols = ["gy".to_string(), "gx".to_string()];
/// let t = mimu_allan::input::read_table_columns(&f, None, Some(&cols)).unwrap();
/// assert_eq!(t.channels[0].samples, vec![2.0, 4.0]);
/// assert_eq!(t.channels[1].name, "gx");
/// let bad = ["gz".to_string()];
/// let e = mimu_allan::input::read_table_columns(&f, None, Some(&bad)).unwrap_err().to_string();
/// assert!(e.contains("log.csv:1") && e.contains("no column 'gz'") && e.contains("t, gx, note, gy"), "{e}");
/// ```
pub fn read_table_columns(
    path: &Path,
    rate_hz: Option<f64>,
    columns: Option<&[String]>,
) -> Result<Table, AllanError> {
    let io = |source| AllanError::Io {
        path: path.display().to_string(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    // the file is read in 4 MiB chunks cut at a line end; each chunk is checked as UTF-8 once
    const CHUNK: usize = 1 << 22;
    let mut chunk: Vec<u8> = Vec::with_capacity(CHUNK + 4096);
    let mut eof = false;
    let mut line_no = 0u64;
    let mut header: Option<Vec<String>> = None;
    let mut units: Vec<Option<String>> = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut time_col: Option<usize> = None;
    let mut keep: Vec<bool> = Vec::new();
    let mut first = true;
    let mut plain = false;
    // t column statistics
    let (mut t_first, mut t_prev, mut t_count) = (0.0f64, 0.0f64, 0u64);
    let mut t_first_line = 0u64;
    // the longest t step and the line it ends on: a gap, checked against the mean rate at the end
    let (mut t_step_max, mut t_step_line) = (0.0f64, 0u64);
    while !eof {
        let have = chunk.len();
        chunk.resize(have + CHUNK, 0);
        let got = std::io::Read::read(&mut file, &mut chunk[have..]).map_err(io)?;
        chunk.truncate(have + got);
        eof = got == 0;
        let end = if eof {
            chunk.len()
        } else {
            match chunk.iter().rposition(|&b| b == b'\n') {
                Some(p) => p + 1,
                None => continue,
            }
        };
        let all = match std::str::from_utf8(&chunk[..end]) {
            Ok(t) => t,
            Err(e) => {
                let before = chunk[..e.valid_up_to()]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count();
                return Err(err(path, line_no + before as u64 + 1, "not UTF-8 text"));
            }
        };
        for raw in all.split_terminator('\n') {
            line_no += 1;
            let text = raw.trim_ascii();
            if text.is_empty() || text.starts_with('#') {
                continue;
            }
            if first {
                first = false;
                let cells: Vec<&str> = text.split(',').collect();
                let numeric = cells.iter().all(|c| c.trim().parse::<f64>().is_ok());
                if !numeric {
                    let mut names = Vec::new();
                    for c in &cells {
                        let (n, u) = split_unit(c);
                        names.push(n);
                        units.push(u);
                    }
                    time_col = names.iter().position(|n| is_time(n));
                    keep = vec![columns.is_none(); names.len()];
                    for want in columns.unwrap_or_default() {
                        match names.iter().position(|n| n == want) {
                            Some(j) => keep[j] = true,
                            None => {
                                return Err(err(
                                    path,
                                    line_no,
                                    format!(
                                        "no column '{want}' (the header has: {})",
                                        names.join(", ")
                                    ),
                                ));
                            }
                        }
                    }
                    cols = names.iter().map(|_| Vec::new()).collect();
                    header = Some(names);
                    continue;
                }
                plain = cells.len() == 1;
                if !plain {
                    return Err(err(
                        path,
                        line_no,
                        "a CSV needs a header row naming its columns",
                    ));
                }
                header = Some(vec!["value".to_string()]);
                units.push(None);
                keep.push(true);
                cols.push(Vec::new());
            }
            let names = header.as_ref().map_or(&[][..], |h| h.as_slice());
            if names.len() == 1 && time_col.is_none() {
                // one column: no splitting (a stray comma makes the cell non-numeric, an error)
                cols[0].push(parse_cell(path, line_no, &names[0], text)?);
                continue;
            }
            let mut n_cells = 0;
            for (j, cell) in text.split(',').enumerate() {
                n_cells += 1;
                if j >= names.len() {
                    return Err(err(
                        path,
                        line_no,
                        format!("{} cells, the header has {}", j + 1, names.len()),
                    ));
                }
                if !keep[j] && Some(j) != time_col {
                    continue;
                }
                let v = parse_cell(path, line_no, &names[j], cell)?;
                if Some(j) == time_col {
                    if t_count == 0 {
                        t_first = v;
                        t_first_line = line_no;
                    } else {
                        if v <= t_prev {
                            return Err(err(
                                path,
                                line_no,
                                format!("t = {v} s does not increase (previous {t_prev} s)"),
                            ));
                        }
                        if let Some(r) = rate_hz {
                            let step = (v - t_prev) * r;
                            if (step - 1.0).abs() > 0.5 {
                                return Err(err(
                                    path,
                                    line_no,
                                    format!(
                                        "t step {} s contradicts --rate {r} Hz (expected {} s)",
                                        v - t_prev,
                                        1.0 / r
                                    ),
                                ));
                            }
                        }
                    }
                    if t_count > 0 && v - t_prev > t_step_max {
                        t_step_max = v - t_prev;
                        t_step_line = line_no;
                    }
                    t_prev = v;
                    t_count += 1;
                } else {
                    cols[j].push(v);
                }
            }
            if n_cells != names.len() {
                return Err(err(
                    path,
                    line_no,
                    format!("{n_cells} cells, the header has {}", names.len()),
                ));
            }
        }
        chunk.drain(..end);
    }
    let names = header.ok_or_else(|| err(path, 0, "no data"))?;
    let from_t = if t_count >= 2 {
        Some((t_count - 1) as f64 / (t_prev - t_first))
    } else {
        None
    };
    let rate = match (rate_hz, from_t) {
        (Some(r), Some(t)) => {
            if rate_contradicts(r, t) {
                return Err(err(
                    path,
                    t_first_line,
                    format!(
                        "--rate {r} Hz contradicts the t column ({t:.6} Hz over {t_count} rows)"
                    ),
                ));
            }
            r
        }
        (Some(r), None) => r,
        (None, Some(t)) => {
            if t_step_max * t > MAX_STEP_PERIODS {
                return Err(err(
                    path,
                    t_step_line,
                    format!(
                        "a t step of {t_step_max} s is {:.1} sample periods at the mean rate {t:.6} Hz: a gap (Allan deviations need a continuous log)",
                        t_step_max * t
                    ),
                ));
            }
            t
        }
        (None, None) => {
            return Err(err(
                path,
                0,
                if plain {
                    "plain text needs --rate HZ"
                } else {
                    "no t column: give --rate HZ"
                },
            ));
        }
    };
    if !(rate.is_finite() && rate > 0.0) {
        return Err(AllanError::BadRate { rate_hz: rate });
    }
    let channels: Vec<Channel> = names
        .into_iter()
        .zip(units)
        .zip(cols)
        .enumerate()
        .filter(|(j, _)| Some(*j) != time_col && keep[*j])
        .map(|(_, ((name, unit), samples))| Channel {
            name,
            unit,
            samples,
        })
        .collect();
    if channels.is_empty() {
        return Err(err(path, 0, "no channel columns besides t"));
    }
    let channels = match columns {
        Some(names) => pick_named(channels, names, |c| &c.name).map_err(|e| err(path, 0, e))?,
        None => channels,
    };
    Ok(Table {
        channels,
        rate_hz: rate,
    })
}
