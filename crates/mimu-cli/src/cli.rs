//! Command-line arguments. Each subcommand's arguments live beside its command in `commands/`.
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::commands;

/// mimu: fuse arrays of cheap MEMS gyros into one better gyro, and characterise their noise.
///
/// No command overwrites one of its inputs: an output that is an input (by any path, symlink or
/// hard link), or two outputs that are one file, is refused before anything is written.
#[derive(Debug, Parser)]
#[command(name = "mimu", version, about)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands of `mimu`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Allan-family deviations with confidence intervals and the IEEE 952 noise terms of every
    /// channel; table, JSON, root Allan variance plot, Kalibr imu.yaml.
    Allan(commands::allan::Args),
    /// Filter every column of a CSV with the K-state polynomial UFIR filter.
    Filter(commands::filter::Args),
    /// Simulate a gyro array (seeded): a mimu array CSV or binary log, plus the truth.
    Simulate(commands::simulate::Args),
    /// Re-run the paper's experiments on the simulated array: report.md, results.json, figures.
    Reproduce(commands::reproduce::Args),
    /// What is in a log: IMUs, channels, units, rate, duration, gaps, jitter, saturation, mean and std.
    Info(commands::info::Args),
    /// Bias and noise terms (Allan) per IMU and axis from a static log, rotations from Kalibr.
    Calibrate(commands::calibrate::Args),
    /// Bias removal, rotation, MMSE fusion and UFIR smoothing of an array log.
    Fuse(commands::fuse::Args),
    /// Attenuation, lag, tracking error and noise over the UFIR horizon N, and three rules for N.
    Horizon(commands::horizon::Args),
    /// Every fusion method on the same log: ARW, bias instability, std, RMS error, lag, CPU cost.
    Compare(commands::compare::Args),
    /// Any supported log to the mimu array CSV (no rotation).
    Convert(commands::convert::Args),
    /// Each sensor's rate against the fused rate over time, plus a zoom (the paper's Figs 6-7).
    Plot(commands::plot::Args),
    /// Records the board's live stream (serial device, tcp:HOST:PORT or - for stdin) as a log.
    Record(commands::record::Args),
}

/// The command line parsed, with negative numbers taken as values in every subcommand
/// (`--from-s -0.5`, `--min-static-s -1` reach the command, which says what is wrong with them).
pub fn parse() -> Cli {
    let command = Cli::command().mut_subcommands(|s| s.allow_negative_numbers(true));
    let matches = command.get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}
