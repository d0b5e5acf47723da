//! `mimu.calibrate`, `mimu.read_calibration`, `mimu.write_calibration`: the calibration of
//! `mimu calibrate` ([`mimu::calibrate::calibrate`]: bias as the static mean, ARW from the
//! overlapping Allan deviation at tau = 1 s (eq 25), RRW from its +1/2 slope line (eq 26),
//! rotations from a Kalibr chain) over a log file or arrays in memory, as a dict with the
//! content of the calibration TOML.
//!
//! The dict is `mimu_io::Calibration` through serde (`serde_json`), so every field of the file,
//! present and future, comes through as the file has it; a dict goes back through the same
//! deserialisation and the file's checks ([`calibration_arg`]).
use std::path::{Path, PathBuf};

use mimu::calibrate::{
    CalibrateOptions, KalibrOptions, Section, Selection, calibrate as lib_calibrate,
};
use mimu::static_detect::StaticOptions;
use mimu_io::kalibr::KalibrChain;
use mimu_io::kalibr_match::Matching;
use mimu_io::memory::MemoryLog;
use mimu_io::{Calibration, FrameReader, GyroUnit, Location};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

use crate::errors::Error;
use crate::logs::{display_paths, is_paths, paths_of, read_options_kwargs};

/// What messages call a calibration given as a dict.
pub const DICT_NAME: &str = "calibration (dict)";

/// A Python object of dicts, lists, tuples, numpy arrays, numbers, strings and None as JSON.
fn to_json_value(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(v) = obj.extract::<i64>() {
            return Ok(Value::from(v));
        }
        return Ok(Value::from(obj.extract::<u64>()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        let v: f64 = obj.extract()?;
        return serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| {
                Error::value(format!("{DICT_NAME}: {at} is {v}, not a finite number")).into()
            });
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| Error::type_error(format!("{DICT_NAME}: {at}: keys must be str")))?;
            let inner = format!("{at}.{key}");
            map.insert(key, to_json_value(&v, inner.trim_start_matches('.'))?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, v) in obj.try_iter()?.enumerate() {
            items.push(to_json_value(&v?, &format!("{at}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    // numpy arrays and numpy scalars
    if obj.hasattr("tolist")? {
        return to_json_value(&obj.call_method0("tolist")?, at);
    }
    Err(Error::type_error(format!(
        "{DICT_NAME}: {at} is a {}, not a number, string, list or dict",
        obj.get_type().name()?
    ))
    .into())
}

/// A calibration dict (as [`calibrate`] returns it) checked as the file is: the same fields,
/// the same checks (positive rate and ARW, indices 0..n, proper rotations), IMUs in index order.
pub fn calibration_from_dict(d: &Bound<'_, PyAny>) -> PyResult<Calibration> {
    let value = to_json_value(d, "")?;
    let mut calib: Calibration =
        serde_json::from_value(value).map_err(|e| Error::value(format!("{DICT_NAME}: {e}")))?;
    calib.check().map_err(|reason| {
        Error::from(mimu_io::Error::content(
            Path::new(DICT_NAME),
            Location::File,
            reason,
        ))
    })?;
    // as Calibration::parse orders them
    calib.imu.sort_by_key(|c| c.index);
    Ok(calib)
}

/// The calibration as a dict: its serde form, the content of the TOML file.
pub fn calibration_to_dict<'py>(py: Python<'py>, c: &Calibration) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(c)
        .map_err(|e| Error::value(format!("cannot convert the calibration: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The `calibration` argument: a dict as [`calibrate`] returns it, or the path of a calibration
/// TOML; with the name messages give it (the path, or [`DICT_NAME`]).
pub fn calibration_arg(obj: &Bound<'_, PyAny>) -> PyResult<(Calibration, PathBuf)> {
    if obj.cast::<PyDict>().is_ok() {
        return Ok((calibration_from_dict(obj)?, PathBuf::from(DICT_NAME)));
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        Error::type_error("calibration must be a dict (as mimu.calibrate returns) or the path of a calibration TOML")
    })?;
    let calib = obj
        .py()
        .detach(|| Calibration::read(&path))
        .map_err(Error::from)?;
    Ok((calib, path))
}

/// Gyro samples as a contiguous float64 `[frames, imus, 3]` (or `[frames, 3]`, one IMU):
/// `(array, imus)`; other shapes and non-numbers are refused, naming `what`.
pub fn gyro_array<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<(PyReadonlyArray1<'py, f64>, usize, usize)> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        return Err(Error::type_error(format!(
            "{what} must be real numbers (float or integer), not dtype {}",
            arr.getattr("dtype")?.str()?
        ))
        .into());
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let (frames, imus) = match shape.as_slice() {
        [n, 3] => (*n, 1),
        [n, i, 3] if *i > 0 => (*n, *i),
        _ => {
            return Err(Error::value(format!(
                "{what} must have the shape (frames, imus, 3) or (frames, 3), not {shape:?}"
            ))
            .into());
        }
    };
    let kw = PyDict::new(py);
    kw.set_item("dtype", np.getattr("float64")?)?;
    let flat = np
        .call_method("ascontiguousarray", (arr,), Some(&kw))?
        .call_method0("ravel")?;
    let view: PyReadonlyArray1<'py, f64> = flat.extract()?;
    Ok((view, frames, imus))
}

/// `valid` as a contiguous bool `[frames, imus]` (or `[frames]` for one IMU), checked against
/// the gyro's shape.
pub fn valid_array<'py>(
    obj: &Bound<'py, PyAny>,
    frames: usize,
    imus: usize,
) -> PyResult<PyReadonlyArray1<'py, bool>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", np.getattr("bool_")?)?;
    let arr = np.call_method("ascontiguousarray", (obj,), Some(&kw))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let ok = shape == [frames, imus] || (imus == 1 && shape == [frames]);
    if !ok {
        return Err(Error::value(format!(
            "valid must have the shape ({frames}, {imus}) of the gyro's frames and IMUs, not {shape:?}"
        ))
        .into());
    }
    arr.call_method0("ravel")?.extract()
}

/// `t_s` (seconds, increasing) as integer nanoseconds, one per frame.
pub fn stamps_ns(obj: &Bound<'_, PyAny>, frames: usize) -> PyResult<Vec<i64>> {
    let arr = crate::arrays::real_1d(obj, "t_s")?;
    let t = crate::arrays::slice(&arr)?;
    if t.len() != frames {
        return Err(Error::value(format!("t_s has {} times for {frames} frames", t.len())).into());
    }
    if let Some(k) = t.iter().position(|v| !v.is_finite()) {
        return Err(Error::value(format!("t_s[{k}] is {}, not a finite number", t[k])).into());
    }
    Ok(t.iter().map(|&s| (s * 1e9).round() as i64).collect())
}

/// The arrays of an IMU array from Python, converted once: the gyro samples (read in place
/// when they are a contiguous float64 array), the stamps (integer ns) and validity if given.
pub struct Arrays<'py> {
    gyro: PyReadonlyArray1<'py, f64>,
    /// Number of frames.
    pub frames: usize,
    /// Number of IMUs.
    pub imus: usize,
    t_ns: Option<Vec<i64>>,
    valid: Option<PyReadonlyArray1<'py, bool>>,
}

/// The slices of [`Arrays`], to be read without the GIL.
pub struct ArraysView<'a> {
    gyro: &'a [f64],
    imus: usize,
    t_ns: Option<&'a [i64]>,
    valid: Option<&'a [bool]>,
}

impl<'py> Arrays<'py> {
    /// `gyro` [frames, imus, 3] or [frames, 3], `t_s` (s) and `valid` [frames, imus], checked
    /// against each other.
    pub fn new(
        gyro: &Bound<'py, PyAny>,
        t_s: Option<&Bound<'py, PyAny>>,
        valid: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        let (gyro, frames, imus) = gyro_array(gyro, "gyro")?;
        Ok(Arrays {
            gyro,
            frames,
            imus,
            t_ns: t_s.map(|t| stamps_ns(t, frames)).transpose()?,
            valid: valid.map(|v| valid_array(v, frames, imus)).transpose()?,
        })
    }

    /// The slices.
    pub fn view(&self) -> PyResult<ArraysView<'_>> {
        let contiguous = |e: numpy::AsSliceError| Error::value(e.to_string());
        Ok(ArraysView {
            gyro: self.gyro.as_slice().map_err(contiguous)?,
            imus: self.imus,
            t_ns: self.t_ns.as_deref(),
            valid: self
                .valid
                .as_ref()
                .map(|v| v.as_slice().map_err(contiguous))
                .transpose()?,
        })
    }
}

impl<'a> ArraysView<'a> {
    /// The frames as a [`MemoryLog`] at `rate_hz` in `unit`, after the finiteness check.
    pub fn reader(&self, unit: GyroUnit, rate_hz: f64) -> Result<MemoryLog<'a>, Error> {
        check_finite(self.gyro, self.imus, self.valid)?;
        Ok(MemoryLog::new(
            self.gyro, self.imus, unit, rate_hz, self.t_ns, self.valid,
        )?)
    }
}

/// The first sample that is NaN or infinite in a frame where its IMU is valid, as an error
/// naming frame, IMU and axis.
pub fn check_finite(gyro: &[f64], imus: usize, valid: Option<&[bool]>) -> Result<(), Error> {
    for (j, v) in gyro.iter().enumerate() {
        if !v.is_finite() && valid.is_none_or(|ok| ok[j / 3]) {
            let (k, i, a) = (j / (3 * imus), (j / 3) % imus, j % 3);
            return Err(Error::value(format!(
                "gyro[{k}, {i}, {a}] (frame {k}, IMU {i}, axis {a}) is {v}, not a finite number (mark missing samples with valid=False)"
            )));
        }
    }
    Ok(())
}

/// A unit argument.
pub fn gyro_unit_arg(unit: &str) -> Result<GyroUnit, Error> {
    unit.parse::<GyroUnit>().map_err(Error::value)
}

/// Static sections `{name: (start, end)}` or `{name: {"start": i, "end": j}}` (sample indices,
/// `[start, end)`, imucal's section lists), in the dict's order.
fn sections_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Section>> {
    let d = obj.cast::<PyDict>().map_err(|_| {
        Error::type_error("sections must be a dict {name: (start, end)} of sample indices")
    })?;
    let mut out = Vec::new();
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        let (start, end): (u64, u64) = match v.cast::<PyDict>() {
            Ok(s) => {
                let get = |key: &str| -> PyResult<u64> {
                    s.get_item(key)?
                        .ok_or_else(|| {
                            Error::value(format!("section '{name}' needs an integer '{key}'"))
                        })?
                        .extract()
                        .map_err(|_| {
                            Error::value(format!("section '{name}' needs an integer '{key}'"))
                                .into()
                        })
                };
                (get("start")?, get("end")?)
            }
            Err(_) => v.extract().map_err(|_| {
                Error::value(format!(
                    "section '{name}' must be (start, end) sample indices"
                ))
            })?,
        };
        if end <= start {
            return Err(Error::value(format!("section '{name}' is empty ({start}..{end})")).into());
        }
        out.push(Section { name, start, end });
    }
    Ok(out)
}

/// Calibrates an IMU array from its static part, as ``mimu calibrate`` does.
///
/// Which samples: by default only the stretches at rest that the moving-variance test of
/// ``mimu::static_detect`` finds (each window's variance at most 3 times the expected white
/// noise of every gyroscope channel, and accelerometer channel where the log has them; stretches
/// of at least ``min_static_s``); the ``source`` of the result says which were used, and a log
/// with no such stretch is a ValueError ("no stretch at rest ..."). ``static_from_s`` /
/// ``static_until_s`` or ``sections`` choose the static part instead, and ``whole_log=True``
/// takes the whole log as it is.
///
/// Per IMU and axis: the bias (the mean of the static samples), the angle random walk ARW (the
/// overlapping Allan deviation at tau = 1 s, eq 25; for less than about 12 s of static data the
/// sample std / sqrt(rate), and ``arw_method`` says so), the rate random walk RRW (the +1/2
/// slope line of the Allan deviation read at tau = 3 s, eq 26, from about 36 s of static data),
/// the static std and sample count; rotations sensor -> body from a Kalibr chain.
///
/// Parameters
/// ----------
/// log : str, os.PathLike, list of them, or array_like of float
///     A log file (any format ``read_log`` reads), one CSV per IMU (a list), or the gyro
///     samples themselves: shape (frames, imus, 3) or (frames, 3) for one IMU.
/// rate_hz : float, optional
///     Sample rate, Hz: needed for arrays (frame k at k / rate_hz unless ``t_s`` is given); for
///     a log, what ``read_log`` does with it (sample-index logs, the grid of per-IMU logs).
/// gyro_unit : {'deg/s', 'rad/s'}, optional
///     Unit of the arrays (default 'deg/s'), or the override of a log's.
/// static_from_s, static_until_s : float, optional
///     Use only the frames from / before these times, s after the first frame.
/// sections : dict, optional
///     Static sections by sample index, ``{name: (start, end)}``, each a segment of its own.
/// whole_log : bool
///     Without a window or sections: use the whole log as it is, without looking for the
///     stretches at rest (``mimu calibrate --whole-log``).
/// min_static_s : float
///     The shortest stretch at rest that is used, s (default 2; ``--min-static-s``); only
///     where the stretches are found.
/// kalibr : str or os.PathLike, optional
///     A Kalibr imu chain (yaml) whose T_i_b give the rotations; its IMUs are matched to the
///     log's by topic or file name, by ``kalibr_imus`` (the chain name of each IMU in order) or
///     by ``kalibr_map`` ({log IMU: chain IMU}; a log IMU by name, file stem or imuI).
/// kalibr_noise : bool
///     Take ARW and RRW from the chain's gyroscope_noise_density / random_walk instead.
/// allow_motion : bool
///     Use the given static part (static_from_s/static_until_s, sections, whole_log) even where
///     it moves; without it, a given part that moves is refused (ValueError).
/// t_s, valid, imu_names : optional, arrays only
///     Times (s, increasing), validity [frames, imus] (False: no sample; NaN allowed there)
///     and IMU names (for Kalibr matching) of the arrays.
/// **read_options
///     ``time_unit``, ``topics``, ``max_gap_s``, ``sync_tolerance_s`` of ``read_log``.
///
/// Returns
/// -------
/// dict
///     The calibration file's content: ``rate_hz``, ``gyro_unit``, ``arw_method``, ``source``,
///     ``imu``: a list of ``{index, bias, arw, rrw, std, samples, name, rotation}`` (bias and std
///     in gyro_unit, arw in gyro_unit*sqrt(s), rrw in gyro_unit/sqrt(s)).
///     ``write_calibration(d, path)`` writes it as ``mimu calibrate -o`` does.
///
/// Raises
/// ------
/// FileNotFoundError, PermissionError, OSError
///     A log or chain that cannot be opened or read.
/// ValueError
///     Unreadable content, bad arrays (shape, NaN), no stretch at rest (a log in motion
///     throughout), too few static samples, constant data, a Kalibr chain that does not match,
///     or a bad option.
#[pyfunction]
#[pyo3(signature = (log, *, rate_hz=None, gyro_unit=None, static_from_s=None, static_until_s=None, sections=None, whole_log=false, min_static_s=2.0, kalibr=None, kalibr_imus=None, kalibr_map=None, kalibr_noise=false, allow_motion=false, t_s=None, valid=None, imu_names=None, **read_options))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    log: &Bound<'py, PyAny>,
    rate_hz: Option<f64>,
    gyro_unit: Option<&str>,
    static_from_s: Option<f64>,
    static_until_s: Option<f64>,
    sections: Option<&Bound<'py, PyAny>>,
    whole_log: bool,
    min_static_s: f64,
    kalibr: Option<PathBuf>,
    kalibr_imus: Option<Vec<String>>,
    kalibr_map: Option<std::collections::BTreeMap<String, String>>,
    kalibr_noise: bool,
    allow_motion: bool,
    t_s: Option<&Bound<'py, PyAny>>,
    valid: Option<&Bound<'py, PyAny>>,
    imu_names: Option<Vec<String>>,
    read_options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let selection = match (sections, static_from_s, static_until_s) {
        (Some(s), None, None) => Selection::Sections(sections_arg(s)?),
        (Some(_), _, _) => {
            return Err(
                Error::value("give sections or static_from_s / static_until_s, not both").into(),
            );
        }
        (None, None, None) if whole_log => Selection::All,
        (None, None, None) => {
            if !(min_static_s.is_finite() && min_static_s > 0.0) {
                return Err(Error::value(format!(
                    "min_static_s {min_static_s} must be a positive number of seconds"
                ))
                .into());
            }
            Selection::Detect(StaticOptions {
                min_segment_s: min_static_s,
                ..StaticOptions::default()
            })
        }
        (None, from_s, to_s) => Selection::Window { from_s, to_s },
    };
    if whole_log && sections.is_some() {
        return Err(Error::value("give sections or whole_log, not both").into());
    }
    for (name, v) in [
        ("static_from_s", static_from_s),
        ("static_until_s", static_until_s),
    ] {
        if let Some(v) = v
            && !v.is_finite()
        {
            return Err(Error::value(format!("{name} {v} must be a number of seconds")).into());
        }
    }
    if kalibr.is_none() && (kalibr_imus.is_some() || kalibr_map.is_some() || kalibr_noise) {
        return Err(Error::value("kalibr_imus, kalibr_map and kalibr_noise need kalibr").into());
    }
    if kalibr_imus.is_some() && kalibr_map.is_some() {
        return Err(Error::value("give kalibr_imus or kalibr_map, not both").into());
    }
    let chain = match &kalibr {
        Some(path) => Some((
            py.detach(|| KalibrChain::read(path)).map_err(Error::from)?,
            path.display().to_string(),
        )),
        None => None,
    };
    let map: Vec<(String, String)> = kalibr_map.unwrap_or_default().into_iter().collect();
    let names = kalibr_imus.unwrap_or_default();
    let kalibr = chain.as_ref().map(|(chain, name)| KalibrOptions {
        chain,
        chain_name: name.clone(),
        matching: if !names.is_empty() {
            Matching::Names(&names)
        } else if !map.is_empty() {
            Matching::Map(&map)
        } else {
            Matching::Auto
        },
        noise_from_chain: kalibr_noise,
    });
    let calibrated = if is_paths(log) {
        if t_s.is_some() || valid.is_some() || imu_names.is_some() {
            return Err(
                Error::value("t_s, valid and imu_names are for arrays, not a log file").into(),
            );
        }
        let paths = paths_of(log)?;
        let options = read_options_kwargs(gyro_unit, rate_hz, read_options, "calibrate")?;
        let options_c = CalibrateOptions {
            selection,
            kalibr,
            source: display_paths(&paths),
            allow_motion,
        };
        py.detach(|| -> Result<_, Error> {
            let mut reader = mimu_io::open_log(&paths, &options)?;
            Ok(lib_calibrate(reader.as_mut(), &options_c, &mut |_| {})?)
        })?
    } else {
        if read_options.is_some_and(|d| !d.is_empty()) {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "read options (time_unit, topics, max_gap_s, sync_tolerance_s) are for log files, not arrays",
            ));
        }
        let rate_hz = rate_hz.ok_or_else(|| Error::value("arrays need rate_hz (Hz)"))?;
        let unit = gyro_unit_arg(gyro_unit.unwrap_or("deg/s"))?;
        let arrays = Arrays::new(log, t_s, valid)?;
        let view = arrays.view()?;
        let options_c = CalibrateOptions {
            selection,
            kalibr,
            source: format!(
                "arrays ({} frames of {} IMUs at {rate_hz} Hz)",
                arrays.frames, arrays.imus
            ),
            allow_motion,
        };
        py.detach(|| -> Result<_, Error> {
            let mut reader = view.reader(unit, rate_hz)?;
            if let Some(names) = imu_names {
                reader = reader.with_names(names)?;
            }
            let r: &mut dyn FrameReader = &mut reader;
            Ok(lib_calibrate(r, &options_c, &mut |_| {})?)
        })?
    };
    calibration_to_dict(py, &calibrated.calibration)
}

/// Reads a calibration TOML (as ``mimu calibrate`` writes it, or written by hand) into the dict
/// ``calibrate`` returns, after the file's checks.
///
/// Raises
/// ------
/// FileNotFoundError, PermissionError, OSError
///     The file cannot be read.
/// ValueError
///     Its content is not a valid calibration (the message names the line).
#[pyfunction]
pub fn read_calibration<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let c = py
        .detach(|| Calibration::read(&path))
        .map_err(Error::from)?;
    calibration_to_dict(py, &c)
}

/// Writes a calibration dict (as ``calibrate`` returns it) to a TOML file, the file
/// ``mimu calibrate -o`` writes (with the comment stating the units), after the same checks as
/// reading one.
///
/// Raises
/// ------
/// ValueError
///     A dict that is not a valid calibration (a missing field, a non-positive ARW, a
///     rotation that is not one, ...; fields the file does not have are ignored).
/// OSError
///     The file cannot be written.
#[pyfunction]
pub fn write_calibration(
    py: Python<'_>,
    calibration: &Bound<'_, PyAny>,
    path: PathBuf,
) -> PyResult<()> {
    let c = calibration_from_dict(calibration)?;
    py.detach(|| c.write(&path)).map_err(Error::from)?;
    Ok(())
}

/// Adds `calibrate`, `read_calibration` and `write_calibration` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(read_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(write_calibration, m)?)?;
    Ok(())
}
