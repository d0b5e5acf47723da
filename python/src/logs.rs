//! stub
use pyo3::prelude::*;
/// Adds this module's items.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
