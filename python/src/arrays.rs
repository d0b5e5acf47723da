//! Arrays in and out: any array-like of real numbers becomes a read-only `f64` view, without a
//! copy when it already is a contiguous `float64` array; results go out as numpy arrays.
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::errors::Error;

/// `data` as a read-only, contiguous 1-D `float64` array: the caller's own buffer when it is one
/// (no copy), else numpy's conversion of it (`numpy.ascontiguousarray(data, dtype=float64)`).
/// Integers and floats are taken; anything else (strings, objects, complex, bool), other
/// dimensions than one and empty arrays are refused, naming `what`.
pub fn real_1d<'py>(data: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let py = data.py();
    if data.is_instance_of::<PyString>() {
        return Err(
            Error::type_error(format!("{what} must be an array of numbers, not a string")).into(),
        );
    }
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (data,))?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        let name: String = dtype.str()?.extract()?;
        return Err(Error::type_error(format!(
            "{what} must be real numbers (float or integer), not dtype {name}"
        ))
        .into());
    }
    if ndim != 1 {
        let shape: String = arr.getattr("shape")?.str()?.extract()?;
        return Err(Error::value(format!(
            "{what} must be one-dimensional, its shape is {shape}"
        ))
        .into());
    }
    let kw = pyo3::types::PyDict::new(py);
    kw.set_item("dtype", np.getattr("float64")?)?;
    let arr = np.call_method("ascontiguousarray", (arr,), Some(&kw))?;
    let view: PyReadonlyArray1<'py, f64> = arr.extract()?;
    Ok(view)
}

/// The slice of a contiguous read-only array (always contiguous when made by [`real_1d`]).
pub fn slice<'a>(a: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    a.as_slice()
        .map_err(|e| Error::value(format!("array is not contiguous: {e}")).into())
}

/// A new numpy array owning `v`.
pub fn out<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

/// The `threads` argument of the computing functions: `None` = [`mimu_allan::threads::default_threads`]
/// (`MIMU_THREADS`, else every core up to 8), else a positive number.
pub fn threads(threads: Option<i64>) -> PyResult<usize> {
    match threads {
        None => Ok(mimu_allan::threads::default_threads()),
        Some(t) if t > 0 => Ok(usize::try_from(t).unwrap_or(usize::MAX)),
        Some(t) => Err(Error::value(format!(
            "threads {t} must be a positive number of threads, or None for all cores"
        ))
        .into()),
    }
}
