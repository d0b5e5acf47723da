//! `check-stream LOG`: checks a log recorded from the board's stream (`mimu record`) against
//! the host's chain on the same raw frames, bit for bit (`mimu_selftest::verify`). Exits 0 only
//! if every compared frame matches and every output record had its frame.
use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: check-stream LOG");
        return ExitCode::from(2);
    };
    let log = match mimu_log::read_file(&path) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let c = match mimu_selftest::verify::check_log(&log) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {path}: the board chain: {e}");
            return ExitCode::from(2);
        }
    };
    println!(
        "{path}: {} frames; fused rates bit-exact with the host chain {}/{}, filtered {}/{}; {} unpaired records",
        c.frames,
        c.fused_compared - c.mismatches.min(c.fused_compared),
        c.fused_compared,
        c.filtered_compared - c.mismatches.min(c.filtered_compared),
        c.filtered_compared,
        c.unpaired
    );
    if let Some(s) = c.first_mismatch {
        eprintln!("first mismatch at sequence {s}");
    }
    if c.mismatches == 0 && c.unpaired == 0 && c.frames > 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
