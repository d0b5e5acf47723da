//! `mimu filter`: the K-state polynomial UFIR filter over every column of a CSV, streamed
//! (`mimu::filter_table`: time columns copied through, row n the estimate for time n).
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use mimu::filter_table::filter_csv;
use mimu_core::ufir::PolyConfig;

use super::paths::{Named, check_outputs, some};
use crate::cli::whole;

/// Arguments of `mimu filter`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// K, the number of polynomial states: 1 = constant (the paper's random walk, a moving
    /// average), 2 = ramp, 3 = parabola.
    #[arg(long, short = 'k', default_value_t = 1, value_parser = whole(1..=3usize, ""))]
    pub order: usize,
    /// N, the horizon in samples (N > K).
    #[arg(long, short = 'n', default_value_t = 30, value_parser = whole(2usize.., "samples"))]
    pub horizon: usize,
    /// P, the shift in samples: 0 = filter, P < 0 = smoothing with |P| samples of look-ahead
    /// (-(N-1) <= P), P > 0 = prediction P samples ahead.
    #[arg(
        long,
        short = 'p',
        default_value_t = 0,
        allow_hyphen_values = true,
        value_parser = whole(i32::MIN.., "samples")
    )]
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
    let config = PolyConfig {
        order: args.order,
        horizon: args.horizon,
        shift: args.shift,
    };
    let out: Box<dyn Write> = match &args.output {
        Some(path) => Box::new(BufWriter::new(
            File::create(path).with_context(|| format!("{}: cannot create", path.display()))?,
        )),
        None => Box::new(BufWriter::new(io::stdout().lock())),
    };
    filter_csv(&args.input, config, out)?;
    Ok(ExitCode::SUCCESS)
}
