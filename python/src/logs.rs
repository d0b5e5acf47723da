//! `mimu.read_log`: any log `mimu_io::open_log` reads, as numpy arrays.
use std::path::PathBuf;

use mimu_io::table::units::TimeUnit;
use mimu_io::{Frame, GyroUnit, LogMeta, ReadOptions, ReadStats, open_log};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use crate::errors::Error;

/// A log read into memory: `t_ns[frames]`, `gyro[frames, imus, 3]`, `accel` (or None) and
/// `valid[frames, imus]`, with the names, units and rate.
#[pyclass(frozen, module = "mimu", get_all)]
#[derive(Debug)]
pub struct Log {
    /// Number of frames.
    pub frames: usize,
    /// Time stamps in integer nanoseconds, exactly as the log has them (int64).
    pub t_ns: Py<PyArray1<i64>>,
    /// Angular rate per frame, IMU and axis (x, y, z) in `gyro_unit`, sensor frame (float64).
    pub gyro: Py<PyArray3<f64>>,
    /// Specific force in `accel_unit`, or None when the log has none (float64).
    pub accel: Option<Py<PyArray3<f64>>>,
    /// Whether IMU i has a real sample in frame k (False: beyond the gap bound of the common
    /// grid, the value is not invented).
    pub valid: Py<PyArray2<bool>>,
    /// A name per IMU (file name, topic, `imu0`, ...).
    pub imu_names: Vec<String>,
    /// `deg/s` or `rad/s`.
    pub gyro_unit: String,
    /// `m/s^2` or `g`, None without accelerometer values.
    pub accel_unit: Option<String>,
    /// Mean sample rate of the stamps, Hz: (frames - 1) / (last - first stamp); None with fewer
    /// than two frames.
    pub rate_hz: Option<f64>,
    /// The rate the log states (or the grid was set to), Hz, if any.
    pub nominal_rate_hz: Option<f64>,
    /// The format it was read as (`mimu array CSV`, `ROS 1 bag (sensor_msgs/Imu)`, ...).
    pub format: String,
    /// How the time of a frame was read.
    pub time_note: Option<String>,
    /// What the reader assumed or decided (an assumed unit, ...), and its warnings.
    pub notes: Vec<String>,
    /// Samples interpolated onto a common grid (several streams), 0 otherwise.
    pub resampled: u64,
    /// Grid points where an IMU had no sample within the gap bound.
    pub invalid: u64,
}

#[pymethods]
impl Log {
    /// Number of frames.
    fn __len__(&self) -> usize {
        self.frames
    }

    /// Time in seconds from the first frame (float64), from the integer stamps.
    #[getter]
    fn t_s<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.t_ns.bind(py).readonly();
        let t = t.as_slice().map_err(|e| Error::value(e.to_string()))?;
        let t0 = t.first().copied().unwrap_or(0);
        Ok(PyArray1::from_vec(
            py,
            t.iter().map(|&v| (v - t0) as f64 * 1e-9).collect(),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Log({}, {} frames, {} IMUs {:?}, {}, rate {})",
            self.format,
            self.frames,
            self.imu_names.len(),
            self.imu_names,
            self.gyro_unit,
            self.rate_hz
                .map_or_else(|| "unknown".to_string(), |r| format!("{r} Hz"))
        )
    }
}

/// What the reader delivers, before it becomes numpy arrays.
struct Read {
    meta: LogMeta,
    stats: ReadStats,
    t_ns: Vec<i64>,
    gyro: Vec<f64>,
    accel: Vec<f64>,
    valid: Vec<bool>,
}

fn read_all(paths: &[PathBuf], options: &ReadOptions) -> Result<Read, Error> {
    let mut log = open_log(paths, options)?;
    let meta = log.meta().clone();
    let mut frame = Frame::for_meta(&meta);
    let mut r = Read {
        meta,
        stats: ReadStats::default(),
        t_ns: Vec::new(),
        gyro: Vec::new(),
        accel: Vec::new(),
        valid: Vec::new(),
    };
    while log.next_frame(&mut frame)? {
        r.t_ns.push(frame.t_ns);
        r.gyro.extend(frame.gyro.iter().flatten());
        r.accel.extend(frame.accel.iter().flatten());
        r.valid.extend(&frame.valid);
    }
    r.stats = log.stats();
    Ok(r)
}

/// The reader options of `read_log` (and of `calibrate` and `fuse_log`, which take the same
/// keywords), checked: units parsed, rates and times positive.
pub fn read_options(
    gyro_unit: Option<&str>,
    rate_hz: Option<f64>,
    time_unit: Option<&str>,
    topics: Option<Vec<String>>,
    max_gap_s: Option<f64>,
    sync_tolerance_s: Option<f64>,
) -> Result<ReadOptions, Error> {
    let gyro_unit = gyro_unit
        .map(|u| u.parse::<GyroUnit>().map_err(Error::value))
        .transpose()?;
    let time_unit = time_unit
        .map(|u| {
            u.parse::<TimeUnit>()
                .map_err(|e| Error::value(format!("time_unit: {e}")))
        })
        .transpose()?;
    for (name, v) in [
        ("rate_hz", rate_hz),
        ("max_gap_s", max_gap_s),
        ("sync_tolerance_s", sync_tolerance_s),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(Error::value(format!(
                "{name} {v} must be a positive number"
            )));
        }
    }
    Ok(ReadOptions {
        gyro_unit,
        rate_hz,
        max_gap_s,
        time_unit,
        sync_tolerance_s,
        topics: topics.unwrap_or_default(),
    })
}

/// The keywords of `read_log` beyond `gyro_unit` and `rate_hz`, as `**read_options` of
/// `calibrate` and `fuse_log` pass them: `time_unit`, `topics`, `max_gap_s`, `sync_tolerance_s`.
/// Any other key is a `TypeError`, as for a Python function.
pub fn read_options_kwargs(
    gyro_unit: Option<&str>,
    rate_hz: Option<f64>,
    kwargs: Option<&Bound<'_, PyDict>>,
    function: &str,
) -> PyResult<ReadOptions> {
    let (mut time_unit, mut topics, mut max_gap_s, mut sync_tolerance_s) = (None, None, None, None);
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if v.is_none() {
                continue;
            }
            match key.as_str() {
                "time_unit" => time_unit = Some(v.extract::<String>()?),
                "topics" => topics = Some(v.extract::<Vec<String>>()?),
                "max_gap_s" => max_gap_s = Some(v.extract::<f64>()?),
                "sync_tolerance_s" => sync_tolerance_s = Some(v.extract::<f64>()?),
                other => {
                    return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                        "{function}() got an unexpected keyword argument '{other}' (read options: gyro_unit, rate_hz, time_unit, topics, max_gap_s, sync_tolerance_s)"
                    )));
                }
            }
        }
    }
    Ok(read_options(
        gyro_unit,
        rate_hz,
        time_unit.as_deref(),
        topics,
        max_gap_s,
        sync_tolerance_s,
    )?)
}

/// The name of a log for messages and a calibration's `source`, as the CLI gives it: the path,
/// or the first of several per-IMU files and how many more.
pub fn display_paths(paths: &[PathBuf]) -> String {
    match paths {
        [] => String::new(),
        [one] => one.display().to_string(),
        [first, rest @ ..] => format!("{} (+{} more)", first.display(), rest.len()),
    }
}

/// Whether `obj` names a log (a path, or a list of paths) rather than holding samples.
pub fn is_paths(obj: &Bound<'_, PyAny>) -> bool {
    if obj.is_instance_of::<PyString>() || obj.extract::<PathBuf>().is_ok() {
        return true;
    }
    match obj.cast::<PyList>() {
        Ok(l) => !l.is_empty() && l.iter().all(|p| p.extract::<PathBuf>().is_ok()),
        Err(_) => false,
    }
}

/// One path or a list of paths (str or os.PathLike).
pub fn paths_of(path: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    if path.is_instance_of::<PyString>() {
        return Ok(vec![path.extract()?]);
    }
    if let Ok(p) = path.extract::<PathBuf>() {
        return Ok(vec![p]);
    }
    path.extract::<Vec<PathBuf>>().map_err(|_| {
        Error::type_error("path must be a path (str or os.PathLike) or a list of paths").into()
    })
}

/// Reads a log of an IMU array into numpy arrays.
///
/// Any format ``mimu`` reads: the mimu array CSV, CSV of one IMU from ROS tools or EuRoC, the
/// imucal sample-index CSV (needs rate_hz), ROS 2 MCAP, ROS 2 bag directories (sqlite3 or
/// mcap), ROS 1 bags (plain, bz2, lz4), the mimu firmware's binary log and OpenShoe packets.
/// Several per-IMU CSV files (a list of paths) are one IMU each, put on a common time grid.
///
/// Parameters
/// ----------
/// path : str, os.PathLike or list of them
///     The log (a file, or a ROS 2 bag directory), or one CSV per IMU.
/// gyro_unit : {'deg/s', 'rad/s'}, optional
///     Overrides the gyro unit the file states (or its format's default).
/// rate_hz : float, optional
///     Sample rate: needed by sample-index logs; sets the grid of several per-IMU logs.
/// time_unit : {'s', 'ms', 'us', 'ns'}, optional
///     Unit of a CSV's time column, overriding its header and values.
/// topics : list of str, optional
///     The IMU topics of a ROS log to read, one IMU each, in this order (default: every
///     sensor_msgs/Imu topic).
/// max_gap_s : float, optional
///     Largest gap (s) in one IMU's samples interpolated across on a common grid (default 2.5
///     grid periods).
/// sync_tolerance_s : float, optional
///     Largest spread (s) of the IMUs' stamps in one frame for them to count as sharing stamps.
///
/// Returns
/// -------
/// Log
///     ``t_ns`` (int64, ns), ``gyro`` and ``accel`` (float64, [frames, imus, 3]), ``valid``
///     (bool, [frames, imus]), ``imu_names``, ``gyro_unit``, ``accel_unit``, ``rate_hz``, ...
///
/// Raises
/// ------
/// FileNotFoundError, PermissionError, OSError
///     The file cannot be opened or read (the message names it).
/// ValueError
///     Its content cannot be read (the message names the file, the line or byte, the reason),
///     or a bad option.
#[pyfunction]
#[pyo3(signature = (path, *, gyro_unit=None, rate_hz=None, time_unit=None, topics=None, max_gap_s=None, sync_tolerance_s=None))]
#[allow(clippy::too_many_arguments)]
pub fn read_log(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    gyro_unit: Option<&str>,
    rate_hz: Option<f64>,
    time_unit: Option<&str>,
    topics: Option<Vec<String>>,
    max_gap_s: Option<f64>,
    sync_tolerance_s: Option<f64>,
) -> PyResult<Log> {
    let paths = paths_of(path)?;
    let options = read_options(
        gyro_unit,
        rate_hz,
        time_unit,
        topics,
        max_gap_s,
        sync_tolerance_s,
    )?;
    let r = py.detach(|| read_all(&paths, &options))?;
    let frames = r.t_ns.len();
    let imus = r.meta.imu_count;
    let shape_err = |e: numpy::ndarray::ShapeError| Error::value(format!("log shape: {e}"));
    let gyro = Array3::from_shape_vec((frames, imus, 3), r.gyro).map_err(shape_err)?;
    let accel = if r.meta.has_accel() {
        Some(
            Array3::from_shape_vec((frames, imus, 3), r.accel)
                .map_err(shape_err)?
                .into_pyarray(py)
                .unbind(),
        )
    } else {
        None
    };
    let valid = Array2::from_shape_vec((frames, imus), r.valid).map_err(shape_err)?;
    let rate_hz = match (r.t_ns.first(), r.t_ns.last()) {
        (Some(&a), Some(&b)) if frames > 1 && b > a => {
            Some((frames - 1) as f64 * 1e9 / (b - a) as f64)
        }
        _ => None,
    };
    let mut notes = r.meta.notes.clone();
    notes.extend(r.stats.warnings.iter().cloned());
    if r.stats.more_warnings > 0 {
        notes.push(format!("{} more warnings", r.stats.more_warnings));
    }
    Ok(Log {
        frames,
        t_ns: PyArray1::from_vec(py, r.t_ns).unbind(),
        gyro: gyro.into_pyarray(py).unbind(),
        accel,
        valid: valid.into_pyarray(py).unbind(),
        imu_names: r.meta.imu_names.clone(),
        gyro_unit: r.meta.gyro_unit.to_string(),
        accel_unit: r.meta.accel_unit.map(|u| u.to_string()),
        rate_hz,
        nominal_rate_hz: r.meta.nominal_rate_hz,
        format: r.meta.format.to_string(),
        time_note: r.meta.time_note.clone(),
        notes,
        resampled: r.stats.resampled,
        invalid: r.stats.invalid,
    })
}

/// Adds `read_log` and `Log` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_log, m)?)?;
    m.add_class::<Log>()?;
    Ok(())
}
