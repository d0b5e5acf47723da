//! `mimu.Ufir`: the polynomial UFIR filter of `mimu_core` (K states, horizon N, shift p):
//! `filter` over whole arrays, time-aligned (`AlignedPolyUfir`, as `mimu filter`), and `step`
//! sample by sample (`PolyUfirVec`, the streaming filter).
use mimu_core::ufir::{AlignedPolyUfir, PolyConfig, PolyUfirVec};
use numpy::ndarray::{Array1, Array2, Axis};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyFloat;

use crate::errors::Error;

/// The polynomial UFIR filter: least-squares fit of a polynomial of K states (1 constant,
/// 2 ramp, 3 parabola) over the last N samples, evaluated p samples after the newest (p < 0
/// smooths with a lag of |p|, p > 0 predicts).
///
/// Parameters
/// ----------
/// order : int
///     K in 1..3 (default 1, the moving average).
/// horizon : int
///     N > K samples (default 30, the paper's layer 2).
/// shift : int
///     p >= -(N - 1) samples (default 0).
///
/// ``filter(x)`` filters a whole array (1-D, or 2-D with one channel per column) so that row n
/// is the estimate for time n; ``step(x)`` pushes one sample (a float, or one value per channel)
/// into the streaming filter and returns its estimate for time n + p.
#[pyclass(module = "mimu")]
#[derive(Debug)]
pub struct Ufir {
    cfg: PolyConfig,
    streams: Vec<PolyUfirVec<f64>>,
    /// Whether the stream was started with a scalar (so `step` returns scalars).
    scalar: Option<bool>,
}

fn finite(x: &[f64]) -> Result<(), Error> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::value(format!(
            "sample {i} is {}, not a finite number",
            x[i]
        ))),
        None => Ok(()),
    }
}

/// One channel through the time-aligned filter.
fn aligned(cfg: PolyConfig, col: &[f64]) -> Result<Vec<f64>, Error> {
    {
        let mut f = AlignedPolyUfir::<f64>::new(cfg)?;
        let mut out = Vec::with_capacity(col.len());
        for &y in col {
            out.extend(f.push(y));
        }
        out.extend(f.finish());
        Ok(out)
    }
}

#[pymethods]
impl Ufir {
    #[new]
    #[pyo3(signature = (order=1, horizon=30, shift=0))]
    fn new(order: usize, horizon: usize, shift: i32) -> PyResult<Self> {
        let cfg = PolyConfig {
            order,
            horizon,
            shift,
        };
        AlignedPolyUfir::<f64>::new(cfg).map_err(Error::from)?;
        Ok(Ufir {
            cfg,
            streams: Vec::new(),
            scalar: None,
        })
    }

    /// K, the number of states.
    #[getter]
    fn order(&self) -> usize {
        self.cfg.order
    }

    /// N, the horizon in samples.
    #[getter]
    fn horizon(&self) -> usize {
        self.cfg.horizon
    }

    /// p, the shift in samples.
    #[getter]
    fn shift(&self) -> i32 {
        self.cfg.shift
    }

    /// Noise power gain of the full-horizon filter, sum of the squared taps (the output
    /// variance of white input noise of unit variance).
    #[getter]
    fn npg(&self) -> PyResult<f64> {
        Ok(self.cfg.npg::<f64>().map_err(Error::from)?)
    }

    /// Filters a whole array, time-aligned: row n of the result is the estimate for time n
    /// (smoothing looks |p| samples ahead, up to the end of the data; the first rows come
    /// from the samples there are). 1-D, or 2-D with one channel per column; float64 result
    /// of the same shape. Does not touch the streaming state of ``step``.
    fn filter<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let np = py.import("numpy")?;
        let arr = np.call_method1("asarray", (x,))?;
        let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
        if !matches!(kind.as_str(), "i" | "u" | "f") {
            return Err(Error::type_error("x must be real numbers (float or integer)").into());
        }
        let ndim: usize = arr.getattr("ndim")?.extract()?;
        let cfg = self.cfg;
        let kw = pyo3::types::PyDict::new(py);
        kw.set_item("dtype", np.getattr("float64")?)?;
        let arr = np.call_method("ascontiguousarray", (arr,), Some(&kw))?;
        match ndim {
            1 => {
                let a: PyReadonlyArray1<f64> = arr.extract()?;
                let s = a.as_slice().map_err(|e| Error::value(e.to_string()))?;
                let out = py.detach(|| -> Result<_, Error> {
                    finite(s)?;
                    aligned(cfg, s)
                })?;
                Ok(Array1::from(out).into_pyarray(py).into_any())
            }
            2 => {
                let a: PyReadonlyArray2<f64> = arr.extract()?;
                let view = a.as_array();
                let out = py.detach(|| -> Result<_, Error> {
                    let mut out = Array2::<f64>::zeros(view.raw_dim());
                    for (c, col) in view.axis_iter(Axis(1)).enumerate() {
                        let col: Vec<f64> = col.to_vec();
                        finite(&col)?;
                        let f = aligned(cfg, &col)?;
                        for (r, v) in f.into_iter().enumerate() {
                            out[[r, c]] = v;
                        }
                    }
                    Ok(out)
                })?;
                Ok(out.into_pyarray(py).into_any())
            }
            n => Err(Error::value(format!(
                "x must be 1-D or 2-D (samples x channels), it has {n} dimensions"
            ))
            .into()),
        }
    }

    /// Pushes one sample into the streaming filter and returns the estimate for time n + p
    /// from the last N samples (before N samples: from those there are; before K: the sample
    /// itself). A float gives a float; a 1-D array (one value per channel) gives an array. The
    /// first call fixes the number of channels until ``reset()``.
    fn step<'py>(&mut self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let is_scalar = x.is_instance_of::<PyFloat>() || x.extract::<f64>().is_ok();
        let values: Vec<f64> = if is_scalar {
            vec![x.extract()?]
        } else {
            let a = crate::arrays::real_1d(x, "x")?;
            crate::arrays::slice(&a)?.to_vec()
        };
        finite(&values)?;
        match self.scalar {
            None => {
                self.streams = (0..values.len())
                    .map(|_| PolyUfirVec::<f64>::new(self.cfg))
                    .collect::<Result<_, _>>()
                    .map_err(Error::from)?;
                self.scalar = Some(is_scalar);
            }
            Some(s) if s != is_scalar || self.streams.len() != values.len() => {
                return Err(Error::value(format!(
                    "step got {} value(s), the stream has {} channel(s) (reset() starts anew)",
                    values.len(),
                    self.streams.len()
                ))
                .into());
            }
            _ => {}
        }
        let out: Vec<f64> = self
            .streams
            .iter_mut()
            .zip(&values)
            .map(|(f, &y)| f.push(y))
            .collect();
        if is_scalar {
            Ok(PyFloat::new(py, out[0]).into_any())
        } else {
            Ok(Array1::from(out).into_pyarray(py).into_any())
        }
    }

    /// Forgets the streaming state (and its number of channels).
    fn reset(&mut self) {
        self.streams.clear();
        self.scalar = None;
    }

    fn __repr__(&self) -> String {
        format!(
            "Ufir(order={}, horizon={}, shift={})",
            self.cfg.order, self.cfg.horizon, self.cfg.shift
        )
    }
}

/// Adds `Ufir` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Ufir>()?;
    Ok(())
}
