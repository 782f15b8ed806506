//! Numbers across the boundary: float32 bytes in, float64 `bytearray`s out.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyByteArray;

/// Reads the native-endian float32 values of `bytes` (an array's `tobytes()`), `what` naming
/// them in the error.
pub(crate) fn f32s(bytes: &[u8], what: &str) -> PyResult<Vec<f32>> {
    if bytes.len() % 4 != 0 {
        return Err(PyValueError::new_err(format!(
            "{what}: {} bytes is not a whole number of float32 values",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| f32::from_ne_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

/// A `bytearray` of `values` widened to float64 (exactly: every float32 is a float64).
pub(crate) fn f64_array<'py>(py: Python<'py>, values: &[f32]) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |buf| {
        for (chunk, &v) in buf.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&f64::from(v).to_ne_bytes());
        }
        Ok(())
    })
}

/// A `bytearray` of float64 `values`.
pub(crate) fn f64_array_of<'py>(
    py: Python<'py>,
    values: impl ExactSizeIterator<Item = f64>,
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |buf| {
        for (chunk, v) in buf.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })
}

/// A `bytearray` of one byte per flag (NumPy reads it as `bool`).
pub(crate) fn flags<'py>(
    py: Python<'py>,
    values: impl ExactSizeIterator<Item = bool>,
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len(), |buf| {
        for (b, v) in buf.iter_mut().zip(values) {
            *b = u8::from(v);
        }
        Ok(())
    })
}
