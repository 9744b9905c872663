//! Arrays between Python and the SDK: NumPy arrays (any float dtype, any shape, read in C
//! order) or sequences of numbers in; NumPy `float64` arrays out.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

/// The numbers of `obj`, in C order.
pub(crate) fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        return Ok(a.as_array().iter().copied().collect());
    }
    // Another dtype: NumPy converts it (float32, integers); anything else is read as a sequence.
    if let Ok(np) = obj.py().import("numpy")
        && obj.is_instance(&np.getattr("ndarray")?)?
    {
        let a = np.call_method1("ascontiguousarray", (obj, "float64"))?;
        let a = a
            .extract::<PyReadonlyArrayDyn<'_, f64>>()
            .map_err(|_| PyTypeError::new_err(format!("{what}: cannot read the array as float64")))?;
        return Ok(a.as_array().iter().copied().collect());
    }
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(PyTypeError::new_err(format!("{what}: expected numbers, got a string")));
    }
    obj.extract::<Vec<f64>>()
        .map_err(|_| PyTypeError::new_err(format!("{what}: expected a NumPy array or a sequence of numbers")))
}

/// A NumPy `float64` array holding `v`.
pub(crate) fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    v.to_vec().into_pyarray(py)
}
