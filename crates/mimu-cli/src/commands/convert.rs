//! `mimu convert`: any supported log to the mimu array CSV, without rotation or bias removal.
//! IMUs without a sample within the gap bound get empty cells (not invented).
use std::path::PathBuf;
use std::process::ExitCode;

use mimu_io::{CsvWriter, Frame};

use super::log_input::{LogArgs, progress, report_stats};
use super::paths::{Named, check_outputs};
use crate::messages::message;

/// Arguments of `mimu convert`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub log: LogArgs,
    /// Output mimu array CSV; `-` for stdout.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
}

/// Runs `mimu convert`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    check_outputs(&args.log.named(), &[Named::new("-o", &args.output)])?;
    let mut reader = args.log.open()?;
    let meta = reader.meta().clone();
    let mut out = CsvWriter::create(&args.output)?;
    out.array_header(&meta)?;
    let bar = progress(reader.as_ref(), "convert");
    let mut frame = Frame::for_meta(&meta);
    let mut frames = 0u64;
    while reader.next_frame(&mut frame)? {
        out.array_row(&frame)?;
        frames += 1;
        if frames.is_multiple_of(65_536) {
            bar.set_position(reader.bytes_read());
        }
    }
    out.finish()?;
    bar.finish_and_clear();
    report_stats(&reader.stats());
    message!(
        "converted {frames} frames of {} IMUs ({}, gyro in {}) to {}",
        meta.imu_count,
        meta.format,
        meta.gyro_unit,
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
