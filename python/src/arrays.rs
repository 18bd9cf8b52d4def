//! numpy arrays out of the runtime's matrices (row-major, float64).

use nalgebra::{DMatrix, SMatrix};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// A 1-D array.
pub fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A 2-D array from rows (`cols` fixes the shape of an empty one).
pub fn rows<'py>(py: Python<'py>, rows: &[Vec<f64>], cols: usize) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = rows.concat();
    let shape = (
        rows.len(),
        if rows.is_empty() { cols } else { rows[0].len() },
    );
    let a = numpy::ndarray::Array2::from_shape_vec(shape, flat)
        .expect("rows of equal length (set files are validated)");
    PyArray2::from_owned_array(py, a)
}

/// A 2-D array of a static nalgebra matrix.
pub fn smatrix<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    let r: Vec<Vec<f64>> = (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect();
    rows(py, &r, C)
}

/// A 2-D array of a dynamic nalgebra matrix.
pub fn dmatrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let r: Vec<Vec<f64>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect();
    rows(py, &r, m.ncols())
}

/// Rows of equal length from a Python sequence of sequences, or a message.
pub fn matrix_rows(v: &[Vec<f64>], what: &str) -> Result<(usize, Vec<f64>), String> {
    let n = v.first().map_or(0, Vec::len);
    if let Some(i) = v.iter().position(|r| r.len() != n) {
        return Err(format!(
            "{what}: row {i} has {} entries, row 0 has {n}",
            v[i].len()
        ));
    }
    Ok((n, v.concat()))
}
