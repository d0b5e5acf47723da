//! The one place where errors become Python exceptions.
//!
//! Every error of the binding is an [`Error`]; `From<Error> for PyErr` picks the exception:
//! `ValueError` for bad data or arguments (and file content that cannot be read), `TypeError`
//! for an argument of the wrong type, `FileNotFoundError` / `PermissionError` / `OSError` for
//! what the operating system refused. The message is the library's own, the one the CLI prints
//! (`mimu::Error` is taken apart into the sub-crates' errors it wraps, so a file the library
//! could not open is an `OSError` whichever procedure opened it).
use mimu_allan::AllanError;
use pyo3::PyErr;
use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyTypeError,
    PyValueError,
};

/// An error of the binding, with the library error it came from.
#[derive(Debug)]
pub enum Error {
    /// A procedure of the `mimu` library (calibration, the pipeline, the Allan report) failed;
    /// its sub-crates' errors are mapped as they are.
    Lib(mimu::Error),
    /// An Allan analysis refused the data or the arguments.
    Allan(AllanError),
    /// A log could not be read.
    Io(mimu_io::Error),
    /// The simulator refused its configuration or failed to read a file.
    Sim(mimu_sim::SimError),
    /// A UFIR configuration was refused.
    Ufir(mimu_core::ufir::UfirError),
    /// A bad argument value (`ValueError`).
    Value(String),
    /// An argument of the wrong type (`TypeError`).
    Type(String),
}

/// Result with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A `ValueError` with this message.
    pub fn value(message: impl Into<String>) -> Self {
        Error::Value(message.into())
    }

    /// A `TypeError` with this message.
    pub fn type_error(message: impl Into<String>) -> Self {
        Error::Type(message.into())
    }
}

impl From<AllanError> for Error {
    fn from(e: AllanError) -> Self {
        Error::Allan(e)
    }
}

impl From<mimu::Error> for Error {
    fn from(e: mimu::Error) -> Self {
        match e {
            mimu::Error::Io(e) => Error::Io(e),
            mimu::Error::Allan(e) => Error::Allan(e),
            mimu::Error::Sim(e) => Error::Sim(e),
            e @ (mimu::Error::Invalid(_) | mimu::Error::Write(_)) => Error::Lib(e),
        }
    }
}

impl From<mimu_io::Error> for Error {
    fn from(e: mimu_io::Error) -> Self {
        Error::Io(e)
    }
}

impl From<mimu_sim::SimError> for Error {
    fn from(e: mimu_sim::SimError) -> Self {
        Error::Sim(e)
    }
}

impl From<mimu_core::ufir::UfirError> for Error {
    fn from(e: mimu_core::ufir::UfirError) -> Self {
        Error::Ufir(e)
    }
}

/// The OS error as the matching `OSError` subclass, with `message` (which names the file).
fn os_error(e: &std::io::Error, message: String) -> PyErr {
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        std::io::ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match e {
            Error::Allan(AllanError::Io { path, source }) => {
                let message = format!("{path}: {source}");
                os_error(&source, message)
            }
            Error::Allan(e) => PyValueError::new_err(e.to_string()),
            Error::Io(e) => match e.os_error() {
                Some(os) => os_error(os, e.to_string()),
                None => PyValueError::new_err(e.to_string()),
            },
            Error::Sim(mimu_sim::SimError::Io { path, source }) => {
                let message = format!("{}: {source}", path.display());
                os_error(&source, message)
            }
            Error::Sim(e) => PyValueError::new_err(e.to_string()),
            Error::Ufir(e) => PyValueError::new_err(format!("invalid filter: {e}")),
            Error::Lib(e) => PyValueError::new_err(e.to_string()),
            Error::Value(m) => PyValueError::new_err(m),
            Error::Type(m) => PyTypeError::new_err(m),
        }
    }
}
