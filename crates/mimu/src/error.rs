//! The library's typed error: the sub-crates' errors as they are, and the pipeline's own
//! reasons as sentences that name what is wrong and what to do.

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading or writing a file (mimu-io: names the file, line or offset, reason).
    #[error(transparent)]
    Io(#[from] mimu_io::Error),
    /// The Allan analysis refused its input.
    #[error(transparent)]
    Allan(#[from] mimu_allan::AllanError),
    /// The simulator refused its configuration.
    #[error(transparent)]
    Sim(#[from] mimu_sim::SimError),
    /// Writing an output that is already open (stdout, or a file created before).
    #[error("writing the output: {0}")]
    Write(#[source] std::io::Error),
    /// The input or the options do not allow the procedure; the message says why.
    #[error("{0}")]
    Invalid(String),
}

impl Error {
    /// An [`Error::Invalid`] with `message`.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid(message.into())
    }

    /// The OS error underneath, if any (a closed pipe is `BrokenPipe`).
    pub fn os_error(&self) -> Option<&std::io::Error> {
        match self {
            Error::Io(e) => e.os_error(),
            Error::Write(e) => Some(e),
            _ => None,
        }
    }

    /// The error with `context` in front of its message (an I/O error keeps its own file).
    pub fn context(self, context: impl std::fmt::Display) -> Self {
        Error::Invalid(format!("{context}: {self}"))
    }

    /// The error with the input `file` it concerns in front of its message (`log.csv: the log
    /// has 1 frames; need at least 2`), unless it names its file itself: a mimu-io error (file,
    /// line or offset) stays as it is rather than `log.csv: log.csv:line 12: ...`, and so does
    /// a failed write of an output (no input's fault; a closed pipe stays recognisable).
    pub fn in_file(self, file: impl std::fmt::Display) -> Self {
        match self {
            Error::Io(_) | Error::Write(_) => self,
            e => e.context(file),
        }
    }
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Returns early with an [`Error::Invalid`] built like `format!`.
macro_rules! fail {
    ($($arg:tt)*) => {
        return Err($crate::Error::Invalid(format!($($arg)*)))
    };
}
pub(crate) use fail;
