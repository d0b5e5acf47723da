//! `mimu.fuse` and `mimu.fuse_log`: the fusion pipeline of `mimu fuse`
//! ([`mimu::pipeline::Pipeline`]: bias removal, rotation into the body frame, layer 1 the MMSE
//! fuser (eqs 8-10) or its fault-tolerant form, layer 2 the iterative UFIR filter (eqs 18-21),
//! or the Kalman baseline, or one IMU) run frame by frame over arrays or a log, with the GIL
//! released, after the calibration-against-log check of [`mimu::calib_check`].
use std::path::{Path, PathBuf};

use mimu::calib_check::{self, LogRate};
use mimu::pipeline::{Fused, Method, Pipeline, PipelineConfig};
use mimu_core::ufir::PolyConfig;
use mimu_io::{Calibration, FrameReader};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::calib::{Arrays, calibration_arg, gyro_unit_arg};
use crate::errors::Error;
use crate::logs::{display_paths, paths_of, read_options_kwargs};

/// `(t_s, fused)`: seconds of each row and the fused body rate `[rows, 3]`.
type Output<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The pipeline's configuration from the keyword arguments.
fn config(
    method: &str,
    k: usize,
    n: usize,
    p: i32,
    fault_tolerant: bool,
    log_rate_hz: Option<f64>,
) -> Result<PipelineConfig, Error> {
    Ok(PipelineConfig {
        method: method.parse::<Method>().map_err(Error::value)?,
        filter: PolyConfig {
            order: k,
            horizon: n,
            shift: p,
        },
        kalman: Default::default(),
        fault_tolerant,
        log_rate_hz,
        stamp_error_s: 0.0,
        fault_margins: mimu_core::fault::MEAN_MARGINS,
    })
}

/// Warns (Python `UserWarning`) with the check's note, as the CLI prints `note: ...`.
fn warn(py: Python<'_>, note: Option<String>) -> PyResult<()> {
    if let Some(note) = note {
        py.import("warnings")?.call_method1("warn", (note,))?;
    }
    Ok(())
}

/// Runs the pipeline of `calib` over `reader`; the CLI's error when no row comes out.
fn run(
    reader: &mut dyn FrameReader,
    calib: &Calibration,
    calib_path: &Path,
    config: &PipelineConfig,
) -> Result<Fused, Error> {
    let meta = reader.meta().clone();
    let mut pipeline = Pipeline::new(calib, meta.imu_count, meta.gyro_unit, config)
        .map_err(|e| e.context(calib_path.display()))?;
    let fused = pipeline.run(reader)?;
    if fused.rate.is_empty() {
        return Err(Error::value(
            "no output row: no frame had a valid IMU on every axis",
        ));
    }
    Ok(fused)
}

fn output<'py>(py: Python<'py>, f: Fused) -> PyResult<Output<'py>> {
    let t: Vec<f64> = f.t_ns.iter().map(|&t| t as f64 * 1e-9).collect();
    let rows = f.rate.len();
    let rate = Array2::from_shape_vec((rows, 3), f.rate.into_iter().flatten().collect())
        .map_err(|e| Error::value(format!("fused shape: {e}")))?;
    Ok((PyArray1::from_vec(py, t), rate.into_pyarray(py)))
}

/// Fuses the gyros of an IMU array, as ``mimu fuse`` does, over arrays in memory.
///
/// Each frame: the calibration's bias is subtracted and each IMU rotated into the body frame;
/// layer 1 weights the IMUs by the inverse of their per-sample noise variance
/// R_i = (ARW_i sqrt(rate))^2 (the MMSE fuser, eqs 8-10); layer 2 smooths with the iterative
/// UFIR filter of K states over the last N samples (eqs 18-21), the chain the MCU runs.
///
/// Parameters
/// ----------
/// gyro : array_like of float
///     Samples, shape (frames, imus, 3) or (frames, 3) for one IMU, in ``gyro_unit``.
/// calibration : dict or str or os.PathLike
///     The dict ``calibrate`` returns, or a calibration TOML; its IMUs must be the gyro's.
/// rate_hz : float
///     Sample rate of the arrays, Hz: within 1 % of the calibration's rate_hz, else ValueError.
/// method : str
///     'mmse-ufir' (the paper's two layers, default), 'mmse' (layer 1), 'mean', 'kalman' (the
///     gyro-array Kalman filter tuned from the calibration), or 'imu:I' (one IMU).
/// K, N, p : int
///     The UFIR filter's states (1 = random walk, 2 = ramp, 3), horizon in samples (default 30,
///     the paper's N_opt) and shift (p < 0 smooths, the row then stands for t + p / rate).
/// fault_tolerant : bool
///     Detect faulty IMUs online and leave them out (stuck, saturation, step, burst, ramp, dead).
/// t_s : array_like of float, optional
///     Time of each frame, s, increasing (default k / rate_hz); read as integer nanoseconds.
/// valid : array_like of bool, optional
///     [frames, imus]: False where an IMU has no sample (NaN is allowed there).
/// gyro_unit : {'deg/s', 'rad/s'}
///     Unit of ``gyro`` (default 'deg/s'); a calibration in the other unit is converted, with a
///     warning.
///
/// Returns
/// -------
/// (t_s, fused) : float64 ndarrays
///     The time of each output row (s, the base of ``t_s``) and the fused body rate [rows, 3] in
///     ``gyro_unit``. Rows are fewer than frames while the filter fills (N - 1 frames for
///     'mmse-ufir') and where no IMU is usable.
///
/// Raises
/// ------
/// ValueError
///     Bad arrays (shape, NaN where valid), a rate more than 1 % from the calibration's (naming
///     both rates), a calibration for another number of IMUs, a bad method, K or N.
/// OSError
///     A calibration file that cannot be read.
#[pyfunction]
#[pyo3(signature = (gyro, calibration, *, rate_hz, method="mmse-ufir", K=1, N=30, p=0, fault_tolerant=false, t_s=None, valid=None, gyro_unit="deg/s"))]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub fn fuse<'py>(
    py: Python<'py>,
    gyro: &Bound<'py, PyAny>,
    calibration: &Bound<'py, PyAny>,
    rate_hz: f64,
    method: &str,
    K: usize,
    N: usize,
    p: i32,
    fault_tolerant: bool,
    t_s: Option<&Bound<'py, PyAny>>,
    valid: Option<&Bound<'py, PyAny>>,
    gyro_unit: &str,
) -> PyResult<Output<'py>> {
    let config = config(method, K, N, p, fault_tolerant, Some(rate_hz))?;
    let unit = gyro_unit_arg(gyro_unit)?;
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(Error::value(format!("rate_hz {rate_hz} Hz must be a positive number")).into());
    }
    let (calib, calib_path) = calibration_arg(calibration)?;
    let arrays = Arrays::new(gyro, t_s, valid)?;
    let view = arrays.view()?;
    let note = calib_check::check(
        &calib,
        &calib_path,
        "(the arrays, rate_hz)",
        Some(LogRate::Nominal(rate_hz)),
        unit,
    )
    .map_err(Error::from)?;
    warn(py, note)?;
    let fused = py.detach(|| -> Result<Fused, Error> {
        let mut reader = view.reader(unit, rate_hz)?;
        run(&mut reader, &calib, &calib_path, &config)
    })?;
    output(py, fused)
}

/// Fuses the gyros of a log file, as ``mimu fuse LOG --calib CALIB`` does: the same rows, the
/// same numbers (the time of each row in seconds of the log's clock, as the CLI's ``t`` column).
///
/// Parameters
/// ----------
/// log : str, os.PathLike or list of them
///     The log (any format ``read_log`` reads) or one CSV per IMU.
/// calibration : dict or str or os.PathLike
///     The dict ``calibrate`` returns, or a calibration TOML.
/// method, K, N, p, fault_tolerant
///     As for ``fuse``.
/// gyro_unit, rate_hz, **read_options
///     As for ``read_log``.
///
/// Returns
/// -------
/// (t_s, fused) : float64 ndarrays
///     Seconds of each row (the log's stamps) and the fused body rate [rows, 3] in the log's
///     gyro unit.
///
/// Raises
/// ------
/// FileNotFoundError, PermissionError, OSError
///     The log or the calibration cannot be read.
/// ValueError
///     Unreadable content, a calibration more than 1 % off the log's rate (naming both rates)
///     or for another number of IMUs, a bad option.
#[pyfunction]
#[pyo3(signature = (log, calibration, *, method="mmse-ufir", K=1, N=30, p=0, fault_tolerant=false, gyro_unit=None, rate_hz=None, **read_options))]
#[allow(clippy::too_many_arguments, non_snake_case)]
pub fn fuse_log<'py>(
    py: Python<'py>,
    log: &Bound<'py, PyAny>,
    calibration: &Bound<'py, PyAny>,
    method: &str,
    K: usize,
    N: usize,
    p: i32,
    fault_tolerant: bool,
    gyro_unit: Option<&str>,
    rate_hz: Option<f64>,
    read_options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Output<'py>> {
    let paths: Vec<PathBuf> = paths_of(log)?;
    let options = read_options_kwargs(gyro_unit, rate_hz, read_options, "fuse_log")?;
    let (calib, calib_path) = calibration_arg(calibration)?;
    let name = display_paths(&paths);
    let (fused, note) = py.detach(|| -> Result<_, Error> {
        let mut reader = mimu_io::open_log(&paths, &options)?;
        let meta = reader.meta().clone();
        // as the CLI: the nominal rate, else measured from the first frames of a fresh reader;
        // the pipeline runs at that rate
        let rate = calib_check::log_rate(meta.nominal_rate_hz, || {
            Ok(mimu_io::open_log(&paths, &options)?)
        })?;
        let note = calib_check::check(&calib, &calib_path, &name, rate, meta.gyro_unit)?;
        let config = config(method, K, N, p, fault_tolerant, rate.map(|r| r.hz()))?;
        Ok((run(reader.as_mut(), &calib, &calib_path, &config)?, note))
    })?;
    warn(py, note)?;
    output(py, fused)
}

/// Adds `fuse` and `fuse_log` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fuse, m)?)?;
    m.add_function(wrap_pyfunction!(fuse_log, m)?)?;
    Ok(())
}
