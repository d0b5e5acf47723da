//! Typed errors of the Allan analysis.
use crate::tau::DroppedTau;

/// What can go wrong in an analysis. Input-file errors carry the file and line.
#[derive(Debug, thiserror::Error)]
pub enum AllanError {
    /// The sample rate is not a positive finite number.
    #[error("sample rate {rate_hz} Hz is not a positive finite number")]
    BadRate {
        /// The rate given.
        rate_hz: f64,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is {value}, not a finite number")]
    NotFinite {
        /// Index of the sample (0-based).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Too few samples for any tau.
    #[error("the log has {points} phase points, at least {needed} are needed")]
    TooShort {
        /// Phase points available.
        points: u64,
        /// Phase points needed.
        needed: u64,
    },
    /// Requested taus that the log cannot support.
    #[error("{} requested tau(s) cannot be computed: {}", dropped.len(), describe(dropped))]
    TausDropped {
        /// Each dropped tau with its reason.
        dropped: Vec<DroppedTau>,
    },
    /// The confidence level is not in (0, 1).
    #[error("confidence {0} is not between 0 and 1")]
    BadConfidence(f64),
    /// An input file could not be read or parsed (`path:line: reason`, or `path: reason` when
    /// the error is not tied to a line).
    #[error("{path}{}: {reason}", line_suffix(*line))]
    Input {
        /// The file.
        path: String,
        /// 1-based line (0 when the error is not tied to a line).
        line: u64,
        /// What is wrong.
        reason: String,
    },
    /// An I/O error on a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

fn describe(d: &[DroppedTau]) -> String {
    d.iter()
        .map(|t| format!("tau {} s ({}): {}", t.tau_s, t.deviation.name(), t.reason))
        .collect::<Vec<_>>()
        .join("; ")
}

/// `":N"` for a 1-based line, nothing for line 0 (no line).
fn line_suffix(line: u64) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}
