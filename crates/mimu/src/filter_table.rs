//! The K-state polynomial UFIR filter over every column of a table (`mimu filter`).
//!
//! Every column but the time is filtered on its own with [`AlignedPolyUfir`] (uniform sampling,
//! unit step); time columns are copied through as written. The output has the input's settings
//! (`# key=value`), header (names and units) and row count, and row n holds the estimate for
//! time n (see [`mimu_core::ufir::aligned`] for start-up and shift). The input is streamed:
//! memory holds N + |P| rows whatever the file length.
//!
//! # Examples
//! ```
//! use mimu::filter_table::filter_csv;
//! use mimu_core::ufir::PolyConfig;
//! let dir = std::env::temp_dir().join(format!("mimu-filter-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let input = dir.join("in.csv");
//! std::fs::write(&input, "t,gx [deg/s]\n0.000,1\n0.005,3\n0.010,5\n0.015,7\n").unwrap();
//! let mut out = Vec::new();
//! filter_csv(&input, PolyConfig { order: 1, horizon: 2, shift: 0 }, &mut out).unwrap();
//! // K = 1, N = 2: the mean of the last two samples (the first: the sample itself)
//! assert_eq!(String::from_utf8(out).unwrap(), "t,gx [deg/s]\n0.000,1\n0.005,2\n0.010,4\n0.015,6\n");
//! ```
use std::collections::VecDeque;
use std::io::Write;
use std::path::Path;

use mimu_core::ufir::{AlignedPolyUfir, PolyConfig};
use mimu_io::table::names::Role;
use mimu_io::table::{Column, TableOptions, TableReader};

use crate::error::{Error, Result, fail};

fn csv_error(e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::Write(io),
        other => Error::invalid(format!("writing the output: {other:?}")),
    }
}

/// Filters every channel column of the CSV at `input` with the UFIR filter `config` and writes
/// the table to `out`.
pub fn filter_csv(input: &Path, config: PolyConfig, out: impl Write) -> Result<()> {
    let proto = AlignedPolyUfir::<f64>::new(config)
        .map_err(|e| Error::invalid(format!("invalid filter: {e}")))?;
    // the time columns are copied through as written
    let mut table = TableReader::open(
        input,
        &TableOptions {
            time_unit: None,
            time_as_text: true,
            ..TableOptions::default()
        },
    )?;
    // flexible: the `# key=value` lines before the header are one cell
    let mut writer = csv::WriterBuilder::new().flexible(true).from_writer(out);
    filter_rows(&mut table, &mut writer, &proto)?;
    writer.flush().map_err(Error::Write)
}

/// Streams the table through one filter per channel column.
fn filter_rows<W: Write>(
    table: &mut TableReader,
    writer: &mut csv::Writer<W>,
    proto: &AlignedPolyUfir<f64>,
) -> Result<()> {
    let name = table.path().display().to_string();
    if table.is_plain() {
        fail!("{name}: line 1: no header (found a number; the first line must name the columns)");
    }
    let columns: Vec<Column> = table.columns().to_vec();
    // the time column(s) are passed through; every other column is filtered
    let is_time: Vec<bool> = columns
        .iter()
        .map(|c| matches!(c.role, Role::Time(_)))
        .collect();
    let n_filtered = is_time.iter().filter(|t| !**t).count();
    let mut filters: Vec<AlignedPolyUfir<f64>> = vec![proto.clone(); n_filtered];
    // the settings (`# gyro_unit=...`) travel with the data
    let settings: Vec<(String, String)> = table.settings().to_vec();
    for (k, v) in &settings {
        writer
            .write_record([format!("# {k}={v}")])
            .map_err(csv_error)?;
    }
    let header: Vec<String> = columns
        .iter()
        .map(|c| match &c.unit_text {
            Some(u) => format!("{} [{u}]", c.name),
            None => c.name.clone(),
        })
        .collect();
    writer.write_record(&header).map_err(csv_error)?;

    // time cells of the rows not yet written (smoothing holds |P| rows back)
    let mut pending_t: VecDeque<Vec<String>> = VecDeque::new();
    let mut row_out = vec![String::new(); columns.len()];
    let mut values = vec![0.0f64; n_filtered];
    let mut outs = vec![0.0f64; n_filtered];
    let mut rows = 0usize;
    while table.next_row()? {
        let mut ch = 0;
        let mut times = Vec::new();
        for (i, &t) in is_time.iter().enumerate() {
            if t {
                times.push(table.text(i).replace(',', "."));
                continue;
            }
            values[ch] = table.number(i)?.ok_or_else(|| {
                Error::invalid(format!(
                    "{name}:line {}: column {} (`{}`): empty cell",
                    table.line_no(),
                    i + 1,
                    columns[i].name
                ))
            })?;
            ch += 1;
        }
        pending_t.push_back(times);
        // every filter has the same configuration, so all are ready on the same rows
        let mut ready = true;
        for ((f, &y), o) in filters.iter_mut().zip(&values).zip(outs.iter_mut()) {
            match f.push(y) {
                Some(v) => *o = v,
                None => ready = false,
            }
        }
        if ready {
            write_row(writer, &mut row_out, &is_time, &mut pending_t, &outs)?;
        }
        rows += 1;
    }
    if rows == 0 {
        fail!("{name}: a header but no data rows");
    }
    let tails: Vec<Vec<f64>> = filters.iter_mut().map(|f| f.finish().collect()).collect();
    let tail_len = tails.first().map_or(0, Vec::len);
    for r in 0..tail_len {
        for (o, t) in outs.iter_mut().zip(&tails) {
            *o = t[r];
        }
        write_row(writer, &mut row_out, &is_time, &mut pending_t, &outs)?;
    }
    Ok(())
}

fn write_row<W: Write>(
    writer: &mut csv::Writer<W>,
    row: &mut [String],
    is_time: &[bool],
    pending_t: &mut VecDeque<Vec<String>>,
    outs: &[f64],
) -> Result<()> {
    let times = pending_t.pop_front().unwrap_or_default();
    let (mut ch, mut tk) = (0, 0);
    for (i, cell) in row.iter_mut().enumerate() {
        if is_time[i] {
            *cell = times.get(tk).cloned().unwrap_or_default();
            tk += 1;
        } else {
            *cell = format!("{}", outs[ch]);
            ch += 1;
        }
    }
    writer.write_record(&*row).map_err(csv_error)?;
    Ok(())
}
