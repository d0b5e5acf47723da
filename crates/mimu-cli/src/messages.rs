//! The commands' messages on standard error (notes, warnings, what was written, the final
//! error), through [`message!`] and [`message_part!`] instead of `eprintln!`, which panics
//! (exit 101) when stderr is a closed pipe: `mimu calibrate LOG -o c.toml 2>&1 | head -1`.
//!
//! A message that cannot be written is dropped, and so is every later one: the command carries
//! on as with `2>/dev/null`, writes its outputs and ends with its own exit status (0 when it
//! succeeded). A closed stdout is an error the commands return, which `main` ends quietly with
//! exit 0. The crate denies `clippy::print_stderr` and `clippy::print_stdout`, so no
//! `eprintln!` or `println!` comes back.
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once a write to stderr failed (a closed pipe, or anything else: there is nowhere left to
/// report it).
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes `text` to stderr in one piece, or drops it when stderr failed before or fails now.
pub fn write(text: &str) {
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    if std::io::stderr().lock().write_all(text.as_bytes()).is_err() {
        CLOSED.store(true, Ordering::Relaxed);
    }
}

/// A line on stderr, formatted like `eprintln!` (see [`write`]: never panics).
macro_rules! message {
    ($($arg:tt)*) => {
        $crate::messages::write(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// Text on stderr without a line end, formatted like `eprint!` (see [`write`]).
macro_rules! message_part {
    ($($arg:tt)*) => {
        $crate::messages::write(&format!($($arg)*))
    };
}

pub(crate) use {message, message_part};
