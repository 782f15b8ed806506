//! Conversions at the Python boundary: bridge failures as [`EnvError`]s and float64 numpy
//! arrays read out (the leaf every bridge module uses).

use gadrl_core::EnvError;
use pyo3::buffer::PyBuffer;
use pyo3::prelude::*;

/// A bridge failure as a backend error.
pub(crate) fn backend(e: impl std::fmt::Display) -> EnvError {
    EnvError::Backend(e.to_string())
}

/// The values of a float64 numpy array (C-contiguous or not), checking dtype and length.
pub(crate) fn read_f64s(
    obj: &Bound<'_, PyAny>,
    expect: usize,
    what: &str,
) -> Result<Vec<f64>, EnvError> {
    let buf = PyBuffer::<f64>::get(obj)
        .map_err(|e| backend(format!("{what}: not a float64 array ({e})")))?;
    if buf.item_count() != expect {
        return Err(backend(format!(
            "{what}: {} values, expected {expect}",
            buf.item_count()
        )));
    }
    let mut values = vec![0.0f64; expect];
    buf.copy_to_slice(obj.py(), &mut values).map_err(backend)?;
    Ok(values)
}

/// Copies a float64 numpy array (C-contiguous or not) into a reused buffer of f32s, checking
/// dtype and length.
pub(crate) fn read_array(
    obj: &Bound<'_, PyAny>,
    expect: usize,
    what: &str,
    out: &mut Vec<f32>,
) -> Result<(), EnvError> {
    let values = read_f64s(obj, expect, what)?;
    out.clear();
    out.extend(values.iter().map(|&v| v as f32));
    Ok(())
}
