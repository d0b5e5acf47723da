//! `mimu filter`: the K-state polynomial UFIR filter over every column of a CSV.
//!
//! Every column but `t` is filtered on its own with [`AlignedPolyUfir`] (uniform sampling, unit
//! step); `t` is copied through unchanged. The output has the input's header and row count, and
//! row n holds the estimate for time n (see [`mimu_core::ufir::aligned`] for start-up and shift).
//! The input is streamed: memory holds N + |P| rows whatever the file length.
use std::collections::VecDeque;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_core::ufir::{AlignedPolyUfir, PolyConfig};
use mimu_io::table::names::Role;
use mimu_io::table::{Column, TableOptions, TableReader};

use super::paths::{Named, check_outputs, some};

/// Arguments of `mimu filter`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// K, the number of polynomial states: 1 = constant (the paper's random walk, a moving
    /// average), 2 = ramp, 3 = parabola.
    #[arg(long, short = 'k', default_value_t = 1)]
    pub order: usize,
    /// N, the horizon in samples (N > K).
    #[arg(long, short = 'n', default_value_t = 30)]
    pub horizon: usize,
    /// P, the shift in samples: 0 = filter, P < 0 = smoothing with |P| samples of look-ahead
    /// (-(N-1) <= P), P > 0 = prediction P samples ahead.
    #[arg(long, short = 'p', default_value_t = 0, allow_hyphen_values = true)]
    pub shift: i32,
    /// Input CSV with a header line (any CSV mimu reads: mimu's array CSV with its `#` lines,
    /// semicolons, tabs, units in the header); time columns are passed through.
    pub input: PathBuf,
    /// Output CSV (standard output when absent).
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
}

/// Runs `mimu filter`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    check_outputs(
        &[Named::new("IN", &args.input)],
        &[some("-o", &args.output)]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>(),
    )?;
    let cfg = PolyConfig {
        order: args.order,
        horizon: args.horizon,
        shift: args.shift,
    };
    let proto =
        AlignedPolyUfir::<f64>::new(cfg).map_err(|e| anyhow::anyhow!("invalid filter: {e}"))?;
    // the time columns are copied through as written
    let mut table = TableReader::open(
        &args.input,
        &TableOptions {
            time_unit: None,
            time_as_text: true,
        },
    )?;
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(BufWriter::new(
            File::create(path).with_context(|| format!("{}: cannot create", path.display()))?,
        )),
        None => Box::new(BufWriter::new(io::stdout().lock())),
    };
    // flexible: the `# key=value` lines before the header are one cell
    let mut writer = csv::WriterBuilder::new().flexible(true).from_writer(out);
    filter_table(&mut table, &mut writer, &proto)?;
    writer.flush().context("writing the output")?;
    Ok(ExitCode::SUCCESS)
}

/// Streams the table through one filter per channel column.
fn filter_table<W: Write>(
    table: &mut TableReader,
    writer: &mut csv::Writer<W>,
    proto: &AlignedPolyUfir<f64>,
) -> anyhow::Result<()> {
    let name = table.path().display().to_string();
    if table.is_plain() {
        bail!("{name}: line 1: no header (found a number; the first line must name the columns)");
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
        writer.write_record([format!("# {k}={v}")])?;
    }
    let header: Vec<String> = columns
        .iter()
        .map(|c| match &c.unit_text {
            Some(u) => format!("{} [{u}]", c.name),
            None => c.name.clone(),
        })
        .collect();
    writer.write_record(&header)?;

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
                anyhow::anyhow!(
                    "{name}:line {}: column {} (`{}`): empty cell",
                    table.line_no(),
                    i + 1,
                    columns[i].name
                )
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
        bail!("{name}: a header but no data rows");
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
) -> anyhow::Result<()> {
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
    writer.write_record(&*row)?;
    Ok(())
}
