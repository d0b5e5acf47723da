//! `mimu record`: the board's live stream into a log (logic in `mimu::record`). Ctrl-C stops
//! the recording and keeps every complete record.
use std::io::{BufWriter, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use mimu::record::{Limits, Source, record};

use crate::cli::whole;
use crate::messages::message_part;

/// Arguments of `mimu record`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Serial device (`/dev/ttyUSB0`), `tcp:HOST:PORT`, or `-` for stdin.
    pub source: String,
    /// The log to write (mimu log format).
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Serial speed, bits per second (the board's UART0 runs at 921600).
    #[arg(long, default_value_t = 921_600, value_parser = whole(0u32.., "bits per second"))]
    pub baud: u32,
    /// Stop after this many frames.
    #[arg(long, conflicts_with = "duration", value_parser = whole(0u64.., "frames"))]
    pub frames: Option<u64>,
    /// Stop after this many seconds.
    #[arg(long)]
    pub duration: Option<f64>,
}

/// Runs `mimu record`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(d) = args.duration
        && !(d > 0.0 && d.is_finite())
    {
        anyhow::bail!("--duration must be a positive number of seconds, not {d}");
    }
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .context("installing the Ctrl-C handler")?;
    let source = Source::parse(&args.source, args.baud);
    let input = source.open()?;
    let path = args.output.display().to_string();
    let file =
        std::fs::File::create(&args.output).with_context(|| format!("{path}: cannot create"))?;
    let limits = Limits {
        frames: args.frames,
        duration_s: args.duration,
    };
    let live = std::io::stderr().is_terminal();
    let mut last = Instant::now();
    let stats = record(
        input,
        &source.name(),
        BufWriter::new(file),
        &path,
        &limits,
        &stop,
        |s| {
            if live && last.elapsed() >= Duration::from_millis(250) {
                last = Instant::now();
                message_part!("\r\x1b[2K{}", s.live_line());
            }
        },
    )?;
    if live {
        message_part!("\r\x1b[2K");
    }
    let mut out = std::io::stdout();
    writeln!(out, "{}", stats.summary())?;
    Ok(ExitCode::SUCCESS)
}
