//! `mimu record`: the board's live stream (serial, TCP or stdin) written as a mimu log.
//!
//! The board streams the mimu log format 1.1 (`docs/log-format.md`): a header, repeated every
//! second, and per frame a frame record and a fused-output record. [`record`] cuts the bytes
//! with [`mimu_log::StreamDecoder`] (which resynchronises on the next intact record after a
//! mid-stream start or damaged bytes) and writes the header once, then every intact record in
//! the order received; records that arrive before the first header are kept and written after
//! it. Only whole records are ever written, so stopping at any moment (the frame or time limit,
//! the end of the stream, or the caller's stop flag, set by Ctrl-C in the CLI) leaves a log
//! that every command reads without a damaged tail.
use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_log::{StreamDecoder, StreamItem};

/// How long a serial or TCP read waits before the loop looks at the stop flag and the limits.
pub const READ_TIMEOUT: Duration = Duration::from_millis(100);
/// Records kept while no header has arrived (4 s of a 4-sensor board with raw frames).
const MAX_EARLY_RECORDS: usize = 1600;

/// Where the stream comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A serial device (`/dev/ttyUSB0`, a pseudo-terminal) at `baud` bits per second.
    Serial {
        /// Device path.
        path: String,
        /// Bits per second.
        baud: u32,
    },
    /// A TCP server, `HOST:PORT`.
    Tcp(String),
    /// Standard input.
    Stdin,
}

impl Source {
    /// `-` is stdin, `tcp:HOST:PORT` a TCP address, anything else a serial device.
    pub fn parse(spec: &str, baud: u32) -> Self {
        if spec == "-" {
            Source::Stdin
        } else if let Some(addr) = spec.strip_prefix("tcp:") {
            Source::Tcp(addr.to_string())
        } else {
            Source::Serial {
                path: spec.to_string(),
                baud,
            }
        }
    }

    /// The name used in messages.
    pub fn name(&self) -> String {
        match self {
            Source::Serial { path, .. } => path.clone(),
            Source::Tcp(a) => format!("tcp:{a}"),
            Source::Stdin => "stdin".into(),
        }
    }

    /// Opens the source; serial and TCP reads time out after [`READ_TIMEOUT`].
    pub fn open(&self) -> Result<Box<dyn Read + Send>, RecordError> {
        let fail = |reason: String| RecordError::Open {
            source_name: self.name(),
            reason,
        };
        match self {
            Source::Serial { path, baud } => serialport::new(path, *baud)
                .timeout(READ_TIMEOUT)
                .open()
                .map(|p| Box::new(p) as Box<dyn Read + Send>)
                .map_err(|e| fail(e.to_string())),
            Source::Tcp(addr) => {
                let s = std::net::TcpStream::connect(addr).map_err(|e| fail(e.to_string()))?;
                s.set_read_timeout(Some(READ_TIMEOUT))
                    .map_err(|e| fail(e.to_string()))?;
                Ok(Box::new(s))
            }
            Source::Stdin => Ok(Box::new(std::io::stdin())),
        }
    }
}

/// Why recording failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The source could not be opened.
    #[error("{source_name}: cannot open: {reason}")]
    Open {
        /// The source.
        source_name: String,
        /// The system's reason.
        reason: String,
    },
    /// Reading the source failed.
    #[error("{source_name}: reading: {err}")]
    Read {
        /// The source.
        source_name: String,
        /// The error.
        #[source]
        err: std::io::Error,
    },
    /// Writing the log failed.
    #[error("{path}: writing: {err}")]
    Write {
        /// The log.
        path: String,
        /// The error.
        #[source]
        err: std::io::Error,
    },
    /// The stream stopped before any header arrived, so no log could be started.
    #[error(
        "{source_name}: no mimu log header received (the board sends one every second); {records} records received and not written"
    )]
    NoHeader {
        /// The source.
        source_name: String,
        /// Records received without a header.
        records: usize,
    },
}

/// When to stop (besides the end of the stream and the stop flag).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Limits {
    /// Stop after this many frames.
    pub frames: Option<u64>,
    /// Stop after this many seconds.
    pub duration_s: Option<f64>,
}

/// What was recorded so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RecordStats {
    /// Frames: fused-output records written (frame records when the stream has none).
    pub frames: u64,
    /// Frame records (raw frames) written.
    pub raw_frames: u64,
    /// Fused-output records written.
    pub outputs: u64,
    /// Records that failed their CRC where a record was due.
    pub crc_errors: u64,
    /// Bytes skipped (before the first record, and while resynchronising).
    pub skipped_bytes: u64,
    /// Seconds since the recording started.
    pub elapsed_s: f64,
    /// Sensors not in the fusion in the latest output record (bit i = sensor i).
    pub sensors_missing: u32,
    /// The stream's sensor count (0 before a header).
    pub sensor_count: u8,
}

impl RecordStats {
    /// Frames per second since the start.
    pub fn rate_hz(&self) -> f64 {
        if self.elapsed_s > 0.0 {
            self.frames as f64 / self.elapsed_s
        } else {
            0.0
        }
    }

    /// The live status line.
    pub fn live_line(&self) -> String {
        let missing: Vec<String> = (0..32)
            .filter(|i| self.sensors_missing >> i & 1 != 0)
            .map(|i| i.to_string())
            .collect();
        format!(
            "{} frames, {:.1} Hz, {} CRC errors, sensors missing: {}",
            self.frames,
            self.rate_hz(),
            self.crc_errors,
            if missing.is_empty() {
                "none".into()
            } else {
                missing.join(" ")
            }
        )
    }

    /// The closing summary: `recorded N frames, K CRC errors`.
    pub fn summary(&self) -> String {
        format!(
            "recorded {} frames, {} CRC errors",
            self.frames, self.crc_errors
        )
    }
}

/// The writing side of [`record`]: the header once, then whole records.
struct LogOut<W> {
    out: W,
    path: String,
    header: Option<Vec<u8>>,
    sensor_count: usize,
    early: Vec<(bool, Vec<u8>, u32)>,
    stats: RecordStats,
}

impl<W: Write> LogOut<W> {
    fn write(&mut self, bytes: &[u8]) -> Result<(), RecordError> {
        self.out.write_all(bytes).map_err(|err| RecordError::Write {
            path: self.path.clone(),
            err,
        })
    }

    /// Takes one record (output: `true`, with the sensors used) and counts it.
    fn record(&mut self, output: bool, bytes: Vec<u8>, used: u32) -> Result<(), RecordError> {
        if self.header.is_none() {
            if self.early.len() < MAX_EARLY_RECORDS {
                self.early.push((output, bytes, used));
            }
            return Ok(());
        }
        if bytes[3] as usize != self.sensor_count {
            return Ok(());
        }
        self.write(&bytes)?;
        if output {
            self.stats.outputs += 1;
            let all = if self.sensor_count >= 32 {
                u32::MAX
            } else {
                (1u32 << self.sensor_count) - 1
            };
            self.stats.sensors_missing = all & !used;
        } else {
            self.stats.raw_frames += 1;
        }
        self.stats.frames = if self.stats.outputs > 0 {
            self.stats.outputs
        } else {
            self.stats.raw_frames
        };
        Ok(())
    }

    fn header(&mut self, bytes: Vec<u8>, sensor_count: u8) -> Result<(), RecordError> {
        if self.header.is_some() {
            // The board restarted with other settings: one log holds one header.
            return Ok(());
        }
        self.write(&bytes)?;
        self.header = Some(bytes);
        self.sensor_count = sensor_count as usize;
        self.stats.sensor_count = sensor_count;
        for (output, bytes, used) in std::mem::take(&mut self.early) {
            self.record(output, bytes, used)?;
        }
        Ok(())
    }
}

/// Records `input` (named `source_name` in messages) into `out` (named `out_path`) until a
/// limit, the end of the stream, or `stop`; calls `progress` after every read. Returns the
/// statistics of what was written.
pub fn record<R: Read, W: Write>(
    mut input: R,
    source_name: &str,
    out: W,
    out_path: &str,
    limits: &Limits,
    stop: &AtomicBool,
    mut progress: impl FnMut(&RecordStats),
) -> Result<RecordStats, RecordError> {
    let start = Instant::now();
    let mut dec = StreamDecoder::new();
    let mut log = LogOut {
        out,
        path: out_path.to_string(),
        header: None,
        sensor_count: 0,
        early: Vec::new(),
        stats: RecordStats::default(),
    };
    let mut buf = vec![0u8; 4096];
    let done = |s: &RecordStats| {
        limits.frames.is_some_and(|n| s.frames >= n)
            || limits.duration_s.is_some_and(|d| s.elapsed_s >= d)
    };
    'read: while !stop.load(Ordering::Relaxed) && !done(&log.stats) {
        match input.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => dec.push(&buf[..n]),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) => {}
            Err(err) => {
                return Err(RecordError::Read {
                    source_name: source_name.to_string(),
                    err,
                });
            }
        }
        log.stats.elapsed_s = start.elapsed().as_secs_f64();
        while let Some(item) = dec.next_item() {
            match item {
                StreamItem::Header { header, bytes } => log.header(bytes, header.sensor_count)?,
                StreamItem::Frame { bytes, .. } => log.record(false, bytes, 0)?,
                StreamItem::Output { record, bytes } => {
                    log.record(true, bytes, record.sensors_used)?
                }
            }
            log.stats.crc_errors = dec.crc_errors();
            log.stats.skipped_bytes = dec.skipped_bytes();
            if done(&log.stats) {
                break 'read;
            }
        }
        log.stats.crc_errors = dec.crc_errors();
        log.stats.skipped_bytes = dec.skipped_bytes();
        progress(&log.stats);
    }
    if log.header.is_none() {
        return Err(RecordError::NoHeader {
            source_name: source_name.to_string(),
            records: log.early.len(),
        });
    }
    log.out.flush().map_err(|err| RecordError::Write {
        path: out_path.to_string(),
        err,
    })?;
    log.stats.elapsed_s = start.elapsed().as_secs_f64();
    Ok(log.stats)
}
