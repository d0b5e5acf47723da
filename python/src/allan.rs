//! `mimu.allan`: the analysis of `mimu allan` on one channel in memory: every requested
//! deviation with its term count, noise type alpha, edf and confidence bounds, and for rate data
//! with OADEV the IEEE 952 noise terms (weighted fit and the paper's slope lines) with intervals
//! and units, computed by the library's `mimu::allan_report` (what `mimu allan` runs).
//! `AllanResult.to_json()` is its channel object of `mimu allan --json`
//! ([`mimu::allan_report::channel_json`]) plus the run's `data`, `taus` and `confidence`.
use mimu::allan_report::{self, ChannelResult};
use mimu_allan::fit::{NoiseTerms as LibTerms, Term as LibTerm};
use mimu_allan::input::Channel;
use mimu_allan::{DataKind, Deviation, Options, TauGrid};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::json;

use crate::arrays::{real_1d, slice};
use crate::deviations::data_kind;
use crate::errors::Error;

/// One noise term: value with its confidence interval, unit and the tau it was read at, or the
/// reason there is none.
#[pyclass(frozen, module = "mimu", get_all)]
#[derive(Debug, Clone)]
pub struct Term {
    /// The value, or None when the data do not show this term.
    pub value: Option<f64>,
    /// Its unit (e.g. `deg/sqrt(s)` for ARW of deg/s data).
    pub unit: String,
    /// Lower bound of the interval at the analysis' confidence.
    pub ci_low: Option<f64>,
    /// Upper bound.
    pub ci_high: Option<f64>,
    /// The tau (s) the term was read at, where that applies.
    pub tau_s: Option<f64>,
    /// Why there is no value (or a caveat).
    pub reason: Option<String>,
}

#[pymethods]
impl Term {
    fn __repr__(&self) -> String {
        let v = |x: Option<f64>| x.map_or_else(|| "None".to_string(), |x| format!("{x:.6e}"));
        format!(
            "Term(value={}, ci=[{}, {}], unit={:?}{})",
            v(self.value),
            v(self.ci_low),
            v(self.ci_high),
            self.unit,
            self.reason
                .as_ref()
                .map_or_else(String::new, |r| format!(", reason={r:?}"))
        )
    }
}

impl From<&LibTerm> for Term {
    fn from(t: &LibTerm) -> Self {
        Term {
            value: t.value,
            unit: t.unit.clone(),
            ci_low: t.ci_low,
            ci_high: t.ci_high,
            tau_s: t.tau_s,
            reason: t.reason.clone(),
        }
    }
}

/// The five IEEE 952 noise terms of one method.
#[pyclass(frozen, module = "mimu", get_all)]
#[derive(Debug)]
pub struct NoiseTerms {
    /// `weighted_fit` or `slope_lines`.
    pub method: String,
    /// Angle (velocity) random walk N.
    pub arw: Py<Term>,
    /// Bias instability B (the flicker floor, with the 0.664 factor).
    pub bias_instability: Py<Term>,
    /// Rate random walk K.
    pub rrw: Py<Term>,
    /// Quantization noise Q.
    pub quantization: Py<Term>,
    /// Rate ramp R.
    pub rate_ramp: Py<Term>,
}

#[pymethods]
impl NoiseTerms {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "NoiseTerms(method={:?}, arw={}, bias_instability={}, rrw={})",
            self.method,
            self.arw.get().__repr__(),
            self.bias_instability.get().__repr__(),
            self.rrw.bind(py).get().__repr__()
        )
    }
}

fn noise_terms(py: Python<'_>, n: &LibTerms) -> PyResult<NoiseTerms> {
    Ok(NoiseTerms {
        method: n.method.to_string(),
        arw: Py::new(py, Term::from(&n.arw))?,
        bias_instability: Py::new(py, Term::from(&n.bias_instability))?,
        rrw: Py::new(py, Term::from(&n.rrw))?,
        quantization: Py::new(py, Term::from(&n.quantization))?,
        rate_ramp: Py::new(py, Term::from(&n.rate_ramp))?,
    })
}

/// One deviation over its taus, as arrays of equal length.
#[pyclass(frozen, module = "mimu", get_all)]
#[derive(Debug)]
pub struct Curve {
    /// Which deviation (`oadev`, ...).
    pub deviation: String,
    /// Averaging factors (tau = m / rate), int64.
    pub m: Py<PyArray1<i64>>,
    /// tau in seconds.
    pub tau: Py<PyArray1<f64>>,
    /// The deviation: the unit of the rate data (TDEV: the phase unit).
    pub dev: Py<PyArray1<f64>>,
    /// Number of terms of each sum (Stable32's "#"), int64.
    pub n: Py<PyArray1<i64>>,
    /// Identified power-law noise exponent alpha of S_y(f) ~ f^alpha, int64.
    pub alpha: Py<PyArray1<i64>>,
    /// Equivalent degrees of freedom of the bounds.
    pub edf: Py<PyArray1<f64>>,
    /// Lower confidence bound.
    pub ci_low: Py<PyArray1<f64>>,
    /// Upper confidence bound.
    pub ci_high: Py<PyArray1<f64>>,
    /// How alpha was identified at each tau (`lag1_acf`, `b1`, `neighbour`: kept from the octave below, `carried`).
    pub noise_id: Vec<String>,
}

#[pymethods]
impl Curve {
    fn __len__(&self) -> usize {
        self.noise_id.len()
    }

    fn __repr__(&self) -> String {
        format!("Curve({}, {} taus)", self.deviation, self.noise_id.len())
    }
}

/// The result of [`allan`]: the deviations and, for rate data with OADEV, the noise terms.
#[pyclass(frozen, module = "mimu", get_all)]
#[derive(Debug)]
pub struct AllanResult {
    /// Channel name (as given, `value` by default).
    pub name: String,
    /// Unit of the samples.
    pub unit: String,
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Number of input samples.
    pub samples: usize,
    /// Number of phase points (samples + 1 for rate data).
    pub phase_points: u64,
    /// `rate` or `phase`.
    pub data_type: String,
    /// The tau grid as `mimu allan --taus` takes it.
    pub taus: String,
    /// Confidence level of the bounds.
    pub confidence: f64,
    /// Deviation name -> [`Curve`], in the order asked for.
    pub deviations: Py<PyDict>,
    /// Noise terms by the weighted fit (None for phase data or without OADEV).
    pub noise: Option<Py<NoiseTerms>>,
    /// Noise terms by the paper's slope lines (None as for `noise`).
    pub noise_slope_lines: Option<Py<NoiseTerms>>,
    /// Why there are no noise terms, when there are none.
    pub noise_reason: Option<String>,
    /// The discrete (per-sample) white noise sigma and bias-walk step, as `mimu allan --json`
    /// gives them: `{"white_noise_sigma": {"value", "unit", "note"}, "bias_walk_sigma": ...}`.
    pub discrete: Option<Py<PyDict>>,
    json: String,
}

#[pymethods]
impl AllanResult {
    /// The channel object of `mimu allan --json` with `data`, `taus` and `confidence`, as text.
    fn to_json(&self) -> String {
        self.json.clone()
    }

    /// [`Self::to_json`] parsed into dicts and lists.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (&self.json,))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let names: Vec<String> = self
            .deviations
            .bind(py)
            .keys()
            .iter()
            .map(|k| k.to_string())
            .collect();
        format!(
            "AllanResult({} [{}], {} samples at {} Hz, {} data, deviations {})",
            self.name,
            self.unit,
            self.samples,
            self.rate_hz,
            self.data_type,
            names.join(", ")
        )
    }
}

/// `taus` as `mimu allan --taus` reads it, or an array of taus in seconds.
fn tau_grid(taus: &Bound<'_, PyAny>) -> PyResult<TauGrid> {
    if taus.is_instance_of::<PyString>() {
        let s: String = taus.extract()?;
        return TauGrid::parse(&s).ok_or_else(|| {
            Error::value(format!(
                "'{s}' is not octave, decade, all, per-decade:K or a list of positive taus in seconds"
            ))
            .into()
        });
    }
    let arr = real_1d(taus, "taus")?;
    let t = slice(&arr)?.to_vec();
    if t.is_empty() || !t.iter().all(|v| v.is_finite() && *v > 0.0) {
        return Err(Error::value("taus must be positive finite numbers of seconds").into());
    }
    Ok(TauGrid::Explicit(t))
}

/// `devs` as a comma list or a sequence of names, duplicates dropped.
fn deviation_list(devs: &Bound<'_, PyAny>) -> PyResult<Vec<Deviation>> {
    let names: Vec<String> = if devs.is_instance_of::<PyString>() {
        let s: String = devs.extract()?;
        s.split(',').map(str::to_string).collect()
    } else {
        devs.extract().map_err(|_| {
            Error::type_error("devs must be a name or a sequence of names (oadev, adev, ...)")
        })?
    };
    let mut v = Vec::new();
    for name in names {
        let d = Deviation::from_name(&name).ok_or_else(|| {
            Error::value(format!(
                "'{}' is not one of oadev, adev, mdev, hdev, ohdev, tdev, totdev",
                name.trim()
            ))
        })?;
        if !v.contains(&d) {
            v.push(d);
        }
    }
    if v.is_empty() {
        return Err(Error::value("devs names no deviation").into());
    }
    Ok(v)
}

fn curve<'py>(py: Python<'py>, c: &mimu_allan::Curve) -> PyResult<Curve> {
    let col_f = |f: fn(&mimu_allan::Point) -> f64| -> Py<PyArray1<f64>> {
        PyArray1::from_vec(py, c.points.iter().map(f).collect()).unbind()
    };
    let col_i = |f: fn(&mimu_allan::Point) -> i64| -> Py<PyArray1<i64>> {
        PyArray1::from_vec(py, c.points.iter().map(f).collect()).unbind()
    };
    Ok(Curve {
        deviation: c.deviation.name().to_string(),
        m: col_i(|p| p.m as i64),
        tau: col_f(|p| p.tau_s),
        dev: col_f(|p| p.dev),
        n: col_i(|p| p.n as i64),
        alpha: col_i(|p| i64::from(p.alpha)),
        edf: col_f(|p| p.edf),
        ci_low: col_f(|p| p.ci_low),
        ci_high: col_f(|p| p.ci_high),
        noise_id: c
            .points
            .iter()
            .map(|p| {
                serde_json::to_value(p.noise_id)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default()
            })
            .collect(),
    })
}

/// The Allan analysis of `mimu allan` on one channel of samples.
///
/// Parameters
/// ----------
/// data : array_like of float, 1-D
///     Rate samples (angular rate such as deg/s, specific force, fractional frequency) or phase
///     samples (angle, time error).
/// rate : float
///     Sample rate in Hz.
/// data_type : {'freq', 'rate', 'phase'}
///     What the samples are (default 'freq': rate data).
/// devs : str or sequence of str
///     Deviations: oadev, adev, mdev, hdev, ohdev, tdev, totdev (default ('oadev',)).
/// ci : float
///     Confidence level of the bounds and intervals (default 0.683, Stable32's).
/// taus : str or array_like of float
///     'per-decade:K' (default 'per-decade:20'), 'octave', 'decade', 'all', or taus in seconds
///     (each rounded to m = round(tau * rate), half away from zero; a tau the data cannot
///     support is an error).
/// unit : str, optional
///     Unit of the samples, which gives the units of the noise terms (default 'deg/s' for rate
///     data, 'deg' for phase data).
/// name : str
///     Channel name in the result (default 'value').
///
/// Returns
/// -------
/// AllanResult
///     ``deviations[name]`` is a Curve of arrays m, tau, dev, n, alpha, edf, ci_low, ci_high;
///     ``noise`` and ``noise_slope_lines`` the noise terms (ARW, bias instability, RRW,
///     quantization, rate ramp: value, ci_low, ci_high, unit, reason) for rate data with OADEV;
///     ``to_json()`` / ``to_dict()`` the same content as ``mimu allan --json``.
///
/// Raises
/// ------
/// ValueError
///     NaN or infinite samples, too few samples, a bad rate, ci, data_type, deviation name or
///     tau grid, or an explicit tau the data cannot support.
#[pyfunction]
#[pyo3(signature = (data, rate, data_type="freq", devs=None, ci=mimu_allan::DEFAULT_CONFIDENCE, taus=None, unit=None, name="value", threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn allan<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    rate: f64,
    data_type: &str,
    devs: Option<&Bound<'py, PyAny>>,
    ci: f64,
    taus: Option<&Bound<'py, PyAny>>,
    unit: Option<&str>,
    name: &str,
    threads: Option<i64>,
) -> PyResult<AllanResult> {
    let kind = data_kind(data_type)?;
    let threads = crate::arrays::threads(threads)?;
    if !(ci > 0.0 && ci < 1.0) {
        return Err(Error::value(format!("ci {ci} must be between 0 and 1")).into());
    }
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::value(format!("rate {rate} Hz must be a positive number")).into());
    }
    let deviations = match devs {
        Some(d) if !d.is_none() => deviation_list(d)?,
        _ => vec![Deviation::Oadev],
    };
    let grid = match taus {
        Some(t) if !t.is_none() => tau_grid(t)?,
        _ => TauGrid::default(),
    };
    let unit = unit
        .unwrap_or(if kind == DataKind::Rate {
            "deg/s"
        } else {
            "deg"
        })
        .to_string();
    let arr = real_1d(data, "data")?;
    let y = slice(&arr)?;
    let opts = Options {
        deviations,
        taus: grid.clone(),
        confidence: ci,
    };
    let channel_unit = unit.clone();
    let result = py.detach(move || -> Result<ChannelResult, Error> {
        // the one copy: the phase the analysis owns (rate data are integrated in place there)
        let channel = Channel {
            name: name.to_string(),
            unit: Some(channel_unit.clone()),
            assumed_unit: None,
            samples: y.to_vec(),
        };
        // errors name the channel, as the CLI's do ("channel 'value': sample 3 is NaN, ...")
        let mut results = allan_report::analyze_threads(
            vec![(channel, channel_unit, rate)],
            kind,
            &opts,
            threads,
        )?;
        results
            .pop()
            .ok_or_else(|| Error::value("the analysis returned no channel"))
    })?;
    let mut json = allan_report::channel_json(&result, kind);
    json["data"] = json!(allan_report::data_name(kind));
    json["taus"] = json!(grid.name());
    json["confidence"] = json!(ci);
    let text = serde_json::to_string_pretty(&json)
        .map_err(|e| Error::value(format!("cannot write the result as JSON: {e}")))?;
    let curves = PyDict::new(py);
    for c in &result.analysis.curves {
        curves.set_item(c.deviation.name(), Py::new(py, curve(py, c)?)?)?;
    }
    let (noise, slope, discrete) = match (&result.fit, &result.slope) {
        (Some(f), Some(s)) => {
            let d = py
                .import("json")?
                .call_method1("loads", (json["discrete"].to_string(),))?
                .cast_into::<PyDict>()?
                .unbind();
            (
                Some(Py::new(py, noise_terms(py, f)?)?),
                Some(Py::new(py, noise_terms(py, s)?)?),
                Some(d),
            )
        }
        _ => (None, None, None),
    };
    Ok(AllanResult {
        name: name.to_string(),
        unit,
        rate_hz: result.analysis.rate_hz,
        samples: result.samples,
        phase_points: result.analysis.phase_points,
        data_type: allan_report::data_name(kind).to_string(),
        taus: grid.name(),
        confidence: ci,
        deviations: curves.unbind(),
        noise_reason: noise
            .is_none()
            .then(|| json["noise"]["reason"].as_str().map(str::to_string))
            .flatten(),
        noise,
        noise_slope_lines: slope,
        discrete,
        json: text,
    })
}

/// Adds `allan` and its result classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(allan, m)?)?;
    m.add_class::<AllanResult>()?;
    m.add_class::<Curve>()?;
    m.add_class::<NoiseTerms>()?;
    m.add_class::<Term>()?;
    Ok(())
}
