//! The `mimu` command line.
// stderr through `messages::message!`, stdout through writers that return io errors: neither
// panics on a closed pipe as `eprintln!` and `println!` do
#![deny(clippy::print_stderr, clippy::print_stdout)]
use std::process::ExitCode;

mod cli;
mod commands;
mod messages;

use messages::message;

fn main() -> ExitCode {
    let args = cli::parse();
    match commands::run(args) {
        Ok(code) => code,
        Err(err) => {
            if is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            // with stderr closed too, the exit status alone says it failed
            message!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// A closed stdout (`mimu ... | head`) is not an error. The commands write stdout through
/// writers that return io errors (never `println!`, which panics on a closed pipe; stderr goes
/// through [`messages::message!`], which drops what it cannot write); the error
/// arrives here as an `io::Error` in the chain, or inside a `csv::Error` (which has no source).
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    let broken = |io: &std::io::Error| io.kind() == std::io::ErrorKind::BrokenPipe;
    err.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().is_some_and(broken)
            || cause
                .downcast_ref::<csv::Error>()
                .is_some_and(|e| matches!(e.kind(), csv::ErrorKind::Io(io) if broken(io)))
            || cause
                .downcast_ref::<mimu_io::Error>()
                .and_then(mimu_io::Error::os_error)
                .is_some_and(broken)
            || cause
                .downcast_ref::<mimu::Error>()
                .and_then(mimu::Error::os_error)
                .is_some_and(broken)
    })
}
