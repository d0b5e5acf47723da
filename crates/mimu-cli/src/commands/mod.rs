//! One module per subcommand; each is a thin layer over the library crates.
use std::process::ExitCode;

use crate::cli::{Cli, Command};

pub mod allan;
pub mod calib_check;
pub mod calibrate;
pub mod compare;
pub mod convert;
pub mod filter;
pub mod fuse;
pub mod fuse_fault;
pub mod horizon;
pub mod info;
pub mod log_input;
pub mod methods;
pub use mimu::paths;
pub mod plot;
pub mod record;
pub mod reproduce;
pub mod simulate;

/// Dispatches a parsed command line to its command.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Allan(args) => allan::run(args),
        Command::Filter(args) => filter::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Info(args) => info::run(args),
        Command::Calibrate(args) => calibrate::run(args),
        Command::Fuse(args) => fuse::run(args),
        Command::Horizon(args) => horizon::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Convert(args) => convert::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Record(args) => record::run(args),
    }
}
