//! `mimu._mimu`, the compiled part of the Python package `mimu`:
//! - [`deviations`]: allantools-compatible `adev, oadev, mdev, tdev, hdev, ohdev, totdev`;
//! - [`allan`]: the full analysis of `mimu allan` (confidence intervals, noise type, noise terms);
//! - [`logs`]: `read_log`, every format `mimu_io::open_log` reads, as numpy arrays;
//! - [`calib`]: `calibrate` (`mimu::calibrate`) over a log or arrays, the calibration as a dict,
//!   `read_calibration` / `write_calibration`;
//! - [`fuse`]: `fuse` and `fuse_log`, the fusion pipeline (`mimu::pipeline`) over arrays or a log;
//! - [`ufir`]: the polynomial UFIR filter, offline (time-aligned) and streaming;
//! - [`sim`]: the seeded array simulator;
//! - [`errors`]: the one mapping of errors to Python exceptions; [`arrays`]: numpy in and out.
//!
//! Every computation runs with the GIL released.
use pyo3::prelude::*;

pub mod allan;
pub mod arrays;
pub mod calib;
pub mod deviations;
pub mod errors;
pub mod fuse;
pub mod logs;
pub mod sim;
pub mod ufir;

/// The extension module.
#[pymodule]
fn _mimu(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    deviations::register(m)?;
    allan::register(m)?;
    logs::register(m)?;
    calib::register(m)?;
    fuse::register(m)?;
    ufir::register(m)?;
    sim::register(m)?;
    Ok(())
}
