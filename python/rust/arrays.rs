//! numpy arrays from skyguide's point lists and grids.

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

/// An (n, 2) array of points.
pub fn points<'py>(py: Python<'py>, p: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    Array2::from(p.to_vec()).into_pyarray(py)
}

/// An (n, 3) array of points.
pub fn points3<'py>(py: Python<'py>, p: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    Array2::from(p.to_vec()).into_pyarray(py)
}

/// A 1-D array.
pub fn vector<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from(v).into_pyarray(py)
}

/// A row-major `nx × ny` grid (index i = y·nx + x) as an array indexed `[y, x]`.
pub fn grid<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    nx: usize,
    ny: usize,
    values: &[T],
) -> PyResult<Bound<'py, PyArray2<T>>> {
    Array2::from_shape_vec((ny, nx), values.to_vec())
        .map(|a| a.into_pyarray(py))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}
