//! Drop-in replacements of allantools' `adev, oadev, mdev, tdev, hdev, ohdev, totdev`: the same
//! signature `(data, rate=1.0, data_type="phase", taus=None)` and the same return value
//! `(taus, devs, errs, ns)`, computed by `mimu_allan`'s kernels.
//!
//! What is reproduced from allantools 2024.6 (`tau_generator`, `remove_small_ns` and the
//! functions themselves):
//! - `taus`: `None` or `[]` = "octave" (m = 2^k, k = 0..floor(log2 N)); "decade" (1, 2, 4 x 10^k,
//!   k = 0..floor(log10 N)); "all" (m = 1..N); "log10" (`logspace(0, log10 N, int(10 log10 N))`);
//!   an array or any sequence of taus in seconds; N is the number of phase points (samples + 1
//!   for frequency data);
//! - m = `numpy.round(tau * rate)` (half to even), kept when 0 < m < N, sorted and deduplicated;
//!   the taus returned are m / rate;
//! - n per deviation is allantools' (for TOTDEV n = N - 2 at every m, up to m = N - 1), points with
//!   n <= 1 are dropped, `errs = dev / sqrt(n)`, `ns` is a float64 array as allantools returns it.
//!
//! Where the drop-in is stricter than allantools: NaN or infinite samples raise `ValueError`
//! (allantools trims NaNs at the ends of frequency data and returns NaN otherwise), and when no
//! tau remains the error is a `ValueError` (allantools prints a warning and raises `UserWarning`).
use mimu_allan::dev::{deviations_at_threads, totdevs_at_any};
use mimu_allan::{AllanError, DataKind, Deviation, Phase};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

use crate::arrays::{out, real_1d, slice};
use crate::errors::Error;

/// The tau request, as allantools reads its `taus` argument.
#[derive(Debug, Clone, PartialEq)]
pub enum TauRequest {
    /// m = 1, 2, 4, ... (allantools' default).
    Octave,
    /// m = 1, 2, 4, 10, 20, 40, ...
    Decade,
    /// m = 1 ..= N.
    All,
    /// About 10 log-spaced points per decade.
    Log10,
    /// Taus in seconds.
    Explicit(Vec<f64>),
}

/// Reads allantools' `taus` argument: None, a keyword, or any sequence (or array) of numbers.
pub fn tau_request(taus: Option<&Bound<'_, PyAny>>) -> PyResult<TauRequest> {
    let Some(t) = taus else {
        return Ok(TauRequest::Octave);
    };
    if t.is_none() {
        return Ok(TauRequest::Octave);
    }
    if t.is_instance_of::<PyString>() {
        let s: String = t.extract()?;
        return match s.as_str() {
            "octave" => Ok(TauRequest::Octave),
            "decade" => Ok(TauRequest::Decade),
            "all" => Ok(TauRequest::All),
            "log10" => Ok(TauRequest::Log10),
            other => Err(Error::value(format!(
                "taus '{other}' is not all, octave, decade, log10 or an array of taus in seconds"
            ))
            .into()),
        };
    }
    if let Ok(l) = t.cast::<PyList>()
        && l.is_empty()
    {
        return Ok(TauRequest::Octave);
    }
    let np = t.py().import("numpy")?;
    let flat = np.call_method1("asarray", (t,))?.call_method0("ravel")?;
    let kind: String = flat.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        return Err(Error::type_error(
            "taus must be None, 'all', 'octave', 'decade', 'log10' or numbers (seconds)",
        )
        .into());
    }
    let arr = real_1d(&flat, "taus")?;
    Ok(TauRequest::Explicit(slice(&arr)?.to_vec()))
}

/// numpy's `linspace(start, stop, num)` (endpoint included), step by step as numpy computes it.
fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    if num == 0 {
        return Vec::new();
    }
    let div = num - 1;
    let delta = stop - start;
    let mut y: Vec<f64> = if div > 0 {
        let step = delta / div as f64;
        if step == 0.0 {
            (0..num).map(|i| i as f64 / div as f64 * delta).collect()
        } else {
            (0..num).map(|i| i as f64 * step).collect()
        }
    } else {
        (0..num).map(|i| i as f64 * delta).collect()
    };
    for v in &mut y {
        *v += start;
    }
    if num > 1 {
        y[num - 1] = stop;
    }
    y
}

/// The taus allantools' `tau_generator` makes for a keyword, before rounding to m.
fn keyword_taus(req: &TauRequest, np: usize, rate: f64) -> Vec<f64> {
    let tau0 = 1.0 / rate;
    let n = np as f64;
    match req {
        TauRequest::All => linspace(1.0, n, np).into_iter().map(|v| tau0 * v).collect(),
        TauRequest::Octave => {
            let maxn = n.log2().floor();
            linspace(0.0, maxn, maxn as usize + 1)
                .into_iter()
                .map(|k| tau0 * 2f64.powf(k))
                .collect()
        }
        TauRequest::Log10 => {
            let maxn = n.log10();
            linspace(0.0, maxn, (10.0 * maxn) as usize)
                .into_iter()
                .map(|k| tau0 * 10f64.powf(k))
                .collect()
        }
        TauRequest::Decade => {
            let maxn = n.log10().floor() as i32;
            let mut t = Vec::new();
            for k in 0..=maxn {
                let p = 10f64.powf(f64::from(k));
                for f in [1.0, 2.0, 4.0] {
                    t.push(f * tau0 * p);
                }
            }
            t
        }
        TauRequest::Explicit(t) => t.clone(),
    }
}

/// allantools' averaging factors for `np` phase points: m = round-half-even(tau * rate), kept
/// when 0 < m < np, sorted, distinct.
pub fn averaging_factors(req: &TauRequest, np: usize, rate: f64) -> Vec<u64> {
    let mut ms: Vec<u64> = keyword_taus(req, np, rate)
        .into_iter()
        .map(|t| (t * rate).round_ties_even())
        .filter(|&m| m > 0.0 && m < np as f64)
        .map(|m| m as u64)
        .collect();
    ms.sort_unstable();
    ms.dedup();
    ms
}

/// The deviation of `x` at each m, with allantools' n, keeping n > 1, the taus spread over up to
/// `threads` threads: `(taus, devs, errs, ns)`.
pub fn compute(
    x: &[f64],
    rate: f64,
    dev: Deviation,
    ms: &[u64],
    threads: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let tau0 = 1.0 / rate;
    let values: Vec<(f64, u64)> = if dev == Deviation::Totdev {
        totdevs_at_any(x, tau0, ms, threads)
    } else {
        deviations_at_threads(x, tau0, dev, ms, threads)
    };
    let mut r = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (&m, (d, n)) in ms.iter().zip(values) {
        if n <= 1 {
            continue;
        }
        r.0.push(m as f64 / rate);
        r.1.push(d);
        r.2.push(d / (n as f64).sqrt());
        r.3.push(n as f64);
    }
    r
}

/// `data_type` as allantools names it ("phase", "freq"), or as the CLI does ("rate", ...).
pub fn data_kind(data_type: &str) -> Result<DataKind, Error> {
    match data_type.trim().to_ascii_lowercase().as_str() {
        "rate" | "freq" | "frequency" => Ok(DataKind::Rate),
        "phase" | "angle" => Ok(DataKind::Phase),
        other => Err(Error::value(format!(
            "data_type '{other}' is not rate, freq or phase"
        ))),
    }
}

/// The index and value of the first NaN or infinite sample, as `mimu_allan` reports it.
pub fn check_finite(x: &[f64]) -> Result<(), Error> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(AllanError::NotFinite {
            index,
            value: x[index],
        }
        .into()),
        None => Ok(()),
    }
}

/// A positive finite rate, else `mimu_allan`'s error.
pub fn check_rate(rate: f64) -> Result<(), Error> {
    if rate.is_finite() && rate > 0.0 {
        Ok(())
    } else {
        Err(AllanError::BadRate { rate_hz: rate }.into())
    }
}

/// The four arrays allantools returns.
type Quad<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// One allantools-style call: reads the arguments, computes without the GIL, returns the arrays.
fn run<'py>(
    data: &Bound<'py, PyAny>,
    rate: f64,
    data_type: &str,
    taus: Option<&Bound<'py, PyAny>>,
    dev: Deviation,
    threads: Option<i64>,
) -> PyResult<Quad<'py>> {
    let py = data.py();
    let kind = data_kind(data_type)?;
    let threads = crate::arrays::threads(threads)?;
    check_rate(rate)?;
    let req = tau_request(taus)?;
    let arr = real_1d(data, "data")?;
    let y = slice(&arr)?;
    if y.is_empty() {
        return Err(Error::from(AllanError::TooShort {
            points: 0,
            needed: 2,
        })
        .into());
    }
    // frequency data are integrated into a new numpy array (numpy's allocator gives large
    // arrays huge pages: a fresh 70 MB buffer costs a fraction of what small pages cost)
    let mut buffer = match kind {
        DataKind::Rate => Some(PyArray1::<f64>::zeros(py, y.len() + 1, false).readwrite()),
        DataKind::Phase => None,
    };
    let out_slice = match buffer.as_mut() {
        Some(b) => Some(b.as_slice_mut().map_err(|e| Error::value(e.to_string()))?),
        None => None,
    };
    let result = py.detach(move || -> Result<_, Error> {
        // phase data are read in place
        let x: &[f64] = match out_slice {
            None => {
                check_finite(y)?;
                y
            }
            Some(out) => {
                Phase::rate_into_phase(y, rate, out)?;
                out
            }
        };
        let ms = averaging_factors(&req, x.len(), rate);
        Ok(compute(x, rate, dev, &ms, threads))
    })?;
    drop(buffer);
    if result.0.is_empty() {
        return Err(Error::value(format!(
            "{}: no tau can be computed ({} phase points at {rate} Hz; every tau needs 0 < m = round(tau * rate) < {} and at least 2 terms)",
            dev.name(),
            y.len() + usize::from(kind == DataKind::Rate),
            y.len() + usize::from(kind == DataKind::Rate),
        ))
        .into());
    }
    Ok((
        out(py, result.0),
        out(py, result.1),
        out(py, result.2),
        out(py, result.3),
    ))
}

macro_rules! allantools_fn {
    ($name:ident, $dev:expr, $doc:literal) => {
        #[doc = $doc]
        #[doc = ""]
        #[doc = "Parameters"]
        #[doc = "----------"]
        #[doc = "data : array_like of float, 1-D"]
        #[doc = "     Phase (e.g. angle in deg, time error in s) or frequency (rate, e.g. deg/s, or"]
        #[doc = "     fractional frequency) samples. A contiguous float64 array is read in place."]
        #[doc = "rate : float"]
        #[doc = "     Sample rate in Hz (tau0 = 1 / rate). Default 1.0."]
        #[doc = "data_type : {'phase', 'freq'}"]
        #[doc = "     What the samples are; frequency data are integrated to phase. Default 'phase'."]
        #[doc = "taus : None, 'octave', 'decade', 'all', 'log10' or array_like of float"]
        #[doc = "     Averaging times in seconds, as allantools takes them (None = 'octave');"]
        #[doc = "     each becomes m = round(tau * rate), kept when 0 < m < N phase points."]
        #[doc = "threads : int, optional"]
        #[doc = "     Threads the taus are spread over (keyword only; None = the MIMU_THREADS"]
        #[doc = "     environment variable, else every core up to 8). The result is the same on"]
        #[doc = "     any number of threads, to the bit."]
        #[doc = ""]
        #[doc = "Returns"]
        #[doc = "-------"]
        #[doc = "(taus, devs, errs, ns) : tuple of float64 ndarrays"]
        #[doc = "     taus used (m / rate, seconds), the deviations (the unit of the frequency data,"]
        #[doc = "     i.e. phase unit per second; TDEV in the phase unit), errs = dev / sqrt(n), and"]
        #[doc = "     ns, the number of terms of each sum. Points with n <= 1 are left out."]
        #[doc = ""]
        #[doc = "Raises"]
        #[doc = "------"]
        #[doc = "ValueError"]
        #[doc = "     NaN or infinite samples, empty data, a bad rate, data_type or taus keyword, or"]
        #[doc = "     no tau that can be computed."]
        #[doc = "TypeError"]
        #[doc = "     data that are not real numbers."]
        #[pyfunction]
        #[pyo3(signature = (data, rate=1.0, data_type="phase", taus=None, *, threads=None))]
        pub fn $name<'py>(
            data: &Bound<'py, PyAny>,
            rate: f64,
            data_type: &str,
            taus: Option<&Bound<'py, PyAny>>,
            threads: Option<i64>,
        ) -> PyResult<Quad<'py>> {
            run(data, rate, data_type, taus, $dev, threads)
        }
    };
}

allantools_fn!(
    adev,
    Deviation::Adev,
    "Allan deviation, non-overlapping (NIST SP 1065 eq 7), as allantools.adev."
);
allantools_fn!(
    oadev,
    Deviation::Oadev,
    "Overlapping Allan deviation (NIST SP 1065 eq 11), as allantools.oadev."
);
allantools_fn!(
    mdev,
    Deviation::Mdev,
    "Modified Allan deviation (NIST SP 1065 eq 14), as allantools.mdev."
);
allantools_fn!(
    tdev,
    Deviation::Tdev,
    "Time deviation, tau / sqrt(3) * MDEV (NIST SP 1065 eq 15), as allantools.tdev; in the phase unit."
);
allantools_fn!(
    hdev,
    Deviation::Hdev,
    "Hadamard deviation, non-overlapping (NIST SP 1065 eq 18), as allantools.hdev."
);
allantools_fn!(
    ohdev,
    Deviation::Ohdev,
    "Overlapping Hadamard deviation (NIST SP 1065 eq 20), as allantools.ohdev."
);
allantools_fn!(
    totdev,
    Deviation::Totdev,
    "Total deviation (NIST SP 1065 eq 25), as allantools.totdev (n = N - 2 at every tau)."
);

/// Adds the seven functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(adev, m)?)?;
    m.add_function(wrap_pyfunction!(oadev, m)?)?;
    m.add_function(wrap_pyfunction!(mdev, m)?)?;
    m.add_function(wrap_pyfunction!(tdev, m)?)?;
    m.add_function(wrap_pyfunction!(hdev, m)?)?;
    m.add_function(wrap_pyfunction!(ohdev, m)?)?;
    m.add_function(wrap_pyfunction!(totdev, m)?)?;
    Ok(())
}
