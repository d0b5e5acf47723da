//! `mimu filter`: the K-state polynomial UFIR filter over every column of a CSV.
//!
//! Every column but `t` is filtered on its own with [`AlignedPolyUfir`] (uniform sampling, unit
//! step); `t` is copied through unchanged. The output has the input's header and row count, and
//! row n holds the estimate for time n (see [`mimu_core::ufir::aligned`] for start-up and shift).
//! The input is streamed: memory holds N + |P| rows whatever the file length.
use std::collections::VecDeque;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_core::ufir::{AlignedPolyUfir, PolyConfig};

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
    /// Input CSV with a header line; a column named `t` is passed through.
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
    let file = File::open(&args.input)
        .with_context(|| format!("{}: cannot open", args.input.display()))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(io::BufReader::with_capacity(1 << 16, file));
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(BufWriter::new(
            File::create(path).with_context(|| format!("{}: cannot create", path.display()))?,
        )),
        None => Box::new(BufWriter::new(io::stdout().lock())),
    };
    let mut writer = csv::WriterBuilder::new().from_writer(out);
    filter_csv(&args.input, &mut reader, &mut writer, &proto)?;
    writer.flush().context("writing the output")?;
    Ok(ExitCode::SUCCESS)
}

/// Streams the CSV through one filter per channel column.
fn filter_csv<R: io::Read, W: Write>(
    path: &Path,
    reader: &mut csv::Reader<R>,
    writer: &mut csv::Writer<W>,
    proto: &AlignedPolyUfir<f64>,
) -> anyhow::Result<()> {
    let name = path.display();
    let mut records = reader.records();
    let header = match records.next() {
        Some(rec) => rec.with_context(|| format!("{name}: line 1: unreadable header"))?,
        None => bail!("{name}: empty file, expected a header line"),
    };
    let columns: Vec<String> = header.iter().map(str::to_owned).collect();
    if let Some(bad) = columns.iter().find(|c| c.parse::<f64>().is_ok()) {
        bail!(
            "{name}: line 1: no header (found the number {bad:?}; the first line must name the columns)"
        );
    }
    if let Some((i, _)) = columns.iter().enumerate().find(|(_, c)| c.is_empty()) {
        bail!("{name}: line 1, column {}: empty column name", i + 1);
    }
    let time_col = columns.iter().position(|c| c == "t");
    let mut filters: Vec<AlignedPolyUfir<f64>> =
        vec![proto.clone(); columns.len() - usize::from(time_col.is_some())];
    writer.write_record(&header)?;

    // `t` cells of the rows not yet written (smoothing holds |P| rows back)
    let mut pending_t: VecDeque<String> = VecDeque::new();
    let mut row_out = vec![String::new(); columns.len()];
    let mut values = vec![0.0f64; filters.len()];
    let mut outs = vec![0.0f64; filters.len()];
    let mut rows = 0usize;
    for rec in records {
        let rec = rec.with_context(|| format!("{name}: unreadable CSV"))?;
        let line = rec.position().map_or(rows + 2, |p| p.line() as usize);
        if rec.len() != columns.len() {
            bail!(
                "{name}: line {line}: {} cells, the header has {} columns",
                rec.len(),
                columns.len()
            );
        }
        let mut ch = 0;
        for (i, cell) in rec.iter().enumerate() {
            if Some(i) == time_col {
                pending_t.push_back(cell.to_owned());
                continue;
            }
            values[ch] = parse_cell(cell).map_err(|why| {
                anyhow::anyhow!(
                    "{name}: line {line}, column {} ({}): {why}",
                    i + 1,
                    columns[i]
                )
            })?;
            ch += 1;
        }
        // every filter has the same configuration, so all are ready on the same rows
        let mut ready = true;
        for ((f, &y), o) in filters.iter_mut().zip(&values).zip(outs.iter_mut()) {
            match f.push(y) {
                Some(v) => *o = v,
                None => ready = false,
            }
        }
        if ready {
            write_row(writer, &mut row_out, time_col, &mut pending_t, &outs)?;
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
        write_row(writer, &mut row_out, time_col, &mut pending_t, &outs)?;
    }
    Ok(())
}

/// A finite number, or why the cell is not one.
fn parse_cell(cell: &str) -> Result<f64, String> {
    if cell.is_empty() {
        return Err("empty cell".into());
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("{v} is not a finite number")),
        Err(_) => Err(format!("{cell:?} is not a number")),
    }
}

fn write_row<W: Write>(
    writer: &mut csv::Writer<W>,
    row: &mut [String],
    time_col: Option<usize>,
    pending_t: &mut VecDeque<String>,
    outs: &[f64],
) -> anyhow::Result<()> {
    let mut ch = 0;
    for (i, cell) in row.iter_mut().enumerate() {
        if Some(i) == time_col {
            *cell = pending_t.pop_front().unwrap_or_default();
        } else {
            *cell = format!("{}", outs[ch]);
            ch += 1;
        }
    }
    writer.write_record(&*row)?;
    Ok(())
}
