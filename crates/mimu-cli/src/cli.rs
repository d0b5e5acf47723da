//! Command-line arguments. Each subcommand's arguments live beside its command in `commands/`.
use std::ops::{Bound, RangeBounds};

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

/// A whole-number type an option can hold: its limits, and its value widened to `i128`.
pub trait Whole: Copy + Send + Sync + 'static + TryFrom<i128> {
    /// The type's smallest value.
    const MIN: i128;
    /// The type's largest value.
    const MAX: i128;
    /// The value as an `i128` (exact for every implementing type).
    fn wide(self) -> i128;
}

macro_rules! whole_types {
    ($($t:ty),*) => {$(
        impl Whole for $t {
            const MIN: i128 = <$t>::MIN as i128;
            const MAX: i128 = <$t>::MAX as i128;
            fn wide(self) -> i128 {
                self as i128
            }
        }
    )*};
}
whole_types!(i32, u32, u64, usize);

/// The value parser of every whole-number option: a whole number in `range` (inclusive; an
/// open end is the type's limit), counting `unit` (`""` for a plain count or index). Anything
/// else (`-1` for a count, `2.5`, `x`, a number past the range) is refused with the range,
/// which clap puts after the option and the value:
/// `invalid value '-1' for '--order <ORDER>': must be a whole number from 1 to 3`. The range is
/// what the option's consumer accepts for the option on its own; what depends on other options
/// (N > K, p >= -(N-1), an odd N, an IMU index below the log's count) is checked where the
/// options meet, as before.
pub fn whole<T: Whole>(
    range: impl RangeBounds<T>,
    unit: &'static str,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static {
    let lo = match range.start_bound() {
        Bound::Included(v) => v.wide(),
        Bound::Excluded(v) => v.wide() + 1,
        Bound::Unbounded => T::MIN,
    };
    let hi = match range.end_bound() {
        Bound::Included(v) => v.wide(),
        Bound::Excluded(v) => v.wide() - 1,
        Bound::Unbounded => T::MAX,
    };
    let of = if unit.is_empty() {
        String::new()
    } else {
        format!(" of {unit}")
    };
    let closed = format!("must be a whole number{of} from {lo} to {hi}");
    // "0 or more" reads better than "from 0 to 18446744073709551615" (but not for a number past
    // the type's limit, nor for a signed type open at both ends)
    let open = (hi == T::MAX && (lo != T::MIN || T::MIN == 0))
        .then(|| format!("must be a whole number{of}, {lo} or more"));
    move |s: &str| match s.trim().parse::<i128>() {
        Ok(v) if (lo..=hi).contains(&v) => T::try_from(v).map_err(|_| closed.clone()),
        Ok(v) if v > hi => Err(closed.clone()),
        _ => Err(open.clone().unwrap_or_else(|| closed.clone())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_numbers_name_their_range() {
        let order = whole::<usize>(1..=3, "");
        assert_eq!(order("2"), Ok(2));
        assert_eq!(order(" 3 "), Ok(3));
        for bad in ["-1", "0", "4", "2.5", "x", ""] {
            assert_eq!(
                order(bad),
                Err("must be a whole number from 1 to 3".into()),
                "{bad}"
            );
        }
        let count = whole::<u64>(0.., "frames");
        assert_eq!(count("0"), Ok(0));
        assert_eq!(
            count("-1"),
            Err("must be a whole number of frames, 0 or more".into())
        );
        assert_eq!(
            count("18446744073709551616"),
            Err("must be a whole number of frames from 0 to 18446744073709551615".into())
        );
        let shift = whole::<i32>(.., "samples");
        assert_eq!(shift("-5"), Ok(-5));
        assert_eq!(
            shift("abc"),
            Err("must be a whole number of samples from -2147483648 to 2147483647".into())
        );
    }

    /// Every option of every command, given a malformed whole number, says more than Rust's
    /// bare `invalid digit found in string` (parsed in process: nothing runs).
    #[test]
    fn no_option_answers_with_a_bare_integer_parse_error() {
        let cli = Cli::command().mut_subcommands(|s| s.allow_negative_numbers(true));
        for sub in cli.get_subcommands() {
            for arg in sub.get_arguments() {
                let Some(long) = arg.get_long() else { continue };
                if !arg.get_action().takes_values() {
                    continue;
                }
                for value in ["-1", "1.5", "x"] {
                    let flag = format!("--{long}");
                    let r = Cli::command()
                        .mut_subcommands(|s| s.allow_negative_numbers(true))
                        .try_get_matches_from(["mimu", sub.get_name(), &flag, value]);
                    if let Err(e) = r {
                        let text = e.to_string();
                        assert!(
                            !text.contains("invalid digit") && !text.contains("number too"),
                            "mimu {} {flag} {value}: {text}",
                            sub.get_name()
                        );
                    }
                }
            }
        }
    }
}
