//! Typed errors: every error names the file, the place in it (line or byte offset) and the reason.
use std::fmt;
use std::path::Path;

/// Where in a file an error was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The whole file (or no better place is known).
    File,
    /// A 1-based line of a text file.
    Line(u64),
    /// A 0-based byte offset of a binary file.
    Byte(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::File => Ok(()),
            Location::Line(line) => write!(f, ":line {line}"),
            Location::Byte(offset) => write!(f, ":byte {offset}"),
        }
    }
}

/// Why a file could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Reason {
    /// A cell that is not a number.
    #[error("column {column} (`{name}`): `{cell}` is not a number")]
    NotANumber {
        /// 1-based column.
        column: usize,
        /// Column name from the header.
        name: String,
        /// The offending cell (shortened).
        cell: String,
    },
    /// A NaN or infinite value.
    #[error("column {column} (`{name}`): {cell} is not a finite number")]
    NotFinite {
        /// 1-based column.
        column: usize,
        /// Column name from the header.
        name: String,
        /// The offending cell.
        cell: String,
    },
    /// A row whose number of cells differs from the header's.
    #[error("{found} columns, the header has {expected}")]
    ColumnCount {
        /// Columns in the header.
        expected: usize,
        /// Columns in this row.
        found: usize,
    },
    /// A time stamp not after the previous one.
    #[error("time {t_s} s is not after the previous time {previous_s} s (time must increase)")]
    NonMonotonicTime {
        /// Previous time stamp \[s\].
        previous_s: f64,
        /// This time stamp \[s\].
        t_s: f64,
    },
    /// A file with nothing in it.
    #[error("the file is empty")]
    Empty,
    /// A header without data rows.
    #[error("the header has no data rows after it")]
    NoData,
    /// A header that names no known format or is inconsistent.
    #[error("bad header: {0}")]
    BadHeader(String),
    /// A file whose format is not recognised.
    #[error("unknown format: {0}")]
    UnknownFormat(String),
    /// Calibration and log disagree on the number of IMUs.
    #[error("the log has {log} IMUs but the calibration has {calibration}")]
    ImuCountMismatch {
        /// IMUs in the log.
        log: usize,
        /// IMUs in the calibration.
        calibration: usize,
    },
    /// A value outside what the format allows.
    #[error("{0}")]
    Invalid(String),
    /// A malformed binary record.
    #[error("bad record: {0}")]
    BadRecord(String),
    /// An SQLite database (a ROS 2 `.db3` file) that cannot be read.
    #[error("SQLite: {0}")]
    Database(String),
    /// A ROS log without an IMU topic.
    #[error("no sensor_msgs/Imu topic; the topics are: {topics}")]
    NoImuTopic {
        /// The topics there are, with their message types.
        topics: String,
    },
    /// A topic asked for that the log does not have.
    #[error("no topic `{topic}`; the topics are: {topics}")]
    NoSuchTopic {
        /// The topic asked for.
        topic: String,
        /// The topics there are, with their message types.
        topics: String,
    },
    /// A topic asked for whose messages are not IMU messages.
    #[error("topic `{topic}` is a {message_type}, not a sensor_msgs/Imu; the topics are: {topics}")]
    NotAnImuTopic {
        /// The topic asked for.
        topic: String,
        /// Its message type.
        message_type: String,
        /// The topics there are, with their message types.
        topics: String,
    },
    /// A message of a topic stamped not after the one before it.
    #[error(
        "{topic} message {message}: stamp {} s is not after the previous stamp {} s (stamps must increase within a topic)",
        crate::topics::ns_as_seconds(*t_ns),
        crate::topics::ns_as_seconds(*previous_ns)
    )]
    TopicTimeNotIncreasing {
        /// The topic.
        topic: String,
        /// 1-based index of the message within the topic.
        message: u64,
        /// The stamp of the message before \[ns\].
        previous_ns: i64,
        /// The stamp of this message \[ns\].
        t_ns: i64,
    },
}

/// An error reading or writing a mimu file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system failed to read or write the file.
    ///
    /// The OS error is part of the message and deliberately not also the error's `source()`:
    /// a chain printer (anyhow's `{:#}`) would print it twice.
    #[error("{file}: {os_error}")]
    Io {
        /// The file.
        file: String,
        /// The OS error.
        os_error: std::io::Error,
    },
    /// The content of the file is wrong.
    #[error("{file}{location}: {reason}")]
    Content {
        /// The file.
        file: String,
        /// Where in the file.
        location: Location,
        /// Why.
        reason: Reason,
    },
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &Path, os_error: std::io::Error) -> Self {
        Error::Io {
            file: path.display().to_string(),
            os_error,
        }
    }

    /// The operating system's error, if this is one.
    pub fn os_error(&self) -> Option<&std::io::Error> {
        match self {
            Error::Io { os_error, .. } => Some(os_error),
            Error::Content { .. } => None,
        }
    }

    /// A content error on `path` at `location`.
    pub fn content(path: &Path, location: Location, reason: Reason) -> Self {
        Error::Content {
            file: path.display().to_string(),
            location,
            reason,
        }
    }

    /// The reason of a content error, if it is one.
    pub fn reason(&self) -> Option<&Reason> {
        match self {
            Error::Content { reason, .. } => Some(reason),
            Error::Io { .. } => None,
        }
    }

    /// The location of a content error, if it is one.
    pub fn location(&self) -> Option<Location> {
        match self {
            Error::Content { location, .. } => Some(*location),
            Error::Io { .. } => None,
        }
    }
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
