//! Python values in (any sequence of numbers: lists, tuples, NumPy arrays), NumPy arrays out.

use control::Pair;
use control::grasp::BlockPair;
use nalgebra::{DMatrix, SMatrix, SVector};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::errors::input;

/// A vector of exactly `n` finite numbers, or an `InputError` naming `what`.
pub fn vector(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = obj.extract().map_err(|e| {
        input(format!(
            "{what}: expected {n} numbers, got {} ({e})",
            type_name(obj)
        ))
    })?;
    if v.len() != n {
        return Err(input(format!(
            "{what}: expected {n} numbers, got {}",
            v.len()
        )));
    }
    if let Some((k, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(input(format!("{what}[{k}] = {x} is not finite")));
    }
    Ok(v)
}

/// A fixed-size vector (see [`vector`]).
pub fn svector<const N: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SVector<f64, N>> {
    Ok(SVector::from_column_slice(&vector(obj, N, what)?))
}

/// An `R × C` matrix given as nested sequences (rows), finite.
pub fn smatrix<const R: usize, const C: usize>(
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<SMatrix<f64, R, C>> {
    let rows: Vec<Bound<'_, PyAny>> = obj.extract().map_err(|_| {
        input(format!(
            "{what}: expected a {R}×{C} matrix, got {}",
            type_name(obj)
        ))
    })?;
    if rows.len() != R {
        return Err(input(format!(
            "{what}: expected a {R}×{C} matrix, got {} rows",
            rows.len()
        )));
    }
    let mut m = SMatrix::<f64, R, C>::zeros();
    for (i, r) in rows.iter().enumerate() {
        let v = vector(r, C, &format!("{what} row {i}"))?;
        for (k, x) in v.into_iter().enumerate() {
            m[(i, k)] = x;
        }
    }
    Ok(m)
}

/// A stacked pair `[x_1; x_2]` of two `M`-vectors, given flat (`2M` numbers) or as two rows; the
/// answer comes back in the same layout. (The two-arm kinetostatics' own [`Pair`]: these bind
/// the laws of the thesis' two-arm cell.)
pub struct PairIn<const M: usize> {
    pub pair: Pair<M>,
    pub rows: bool,
}

pub fn pair<const M: usize>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PairIn<M>> {
    if let Ok(flat) = obj.extract::<Vec<f64>>() {
        let v = vector(obj, 2 * M, what).map_err(|_| {
            input(format!(
                "{what}: expected {} numbers [arm 1; arm 2] or two rows of {M}, got {}",
                2 * M,
                flat.len()
            ))
        })?;
        return Ok(PairIn {
            pair: [
                SVector::from_column_slice(&v[..M]),
                SVector::from_column_slice(&v[M..]),
            ],
            rows: false,
        });
    }
    let m = smatrix::<2, M>(obj, what)?;
    Ok(PairIn {
        pair: [m.row(0).transpose(), m.row(1).transpose()],
        rows: true,
    })
}

/// A pair back to Python in the layout it came in.
pub fn pair_out<'py, const M: usize>(
    py: Python<'py>,
    p: &Pair<M>,
    rows: bool,
) -> Bound<'py, PyAny> {
    if rows {
        array2(py, 2, M, |i, k| p[i][k]).into_any()
    } else {
        let v: Vec<f64> = p[0].iter().chain(p[1].iter()).copied().collect();
        PyArray1::from_vec(py, v).into_any()
    }
}

pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

pub fn array2<'py>(
    py: Python<'py>,
    r: usize,
    c: usize,
    f: impl Fn(usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((r, c), |(i, k)| f(i, k)).into_pyarray(py)
}

pub fn smatrix_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    array2(py, R, C, |i, k| m[(i, k)])
}

pub fn dmatrix_out<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    array2(py, m.nrows(), m.ncols(), |i, k| m[(i, k)])
}

/// Two `R × C` blocks as one `(2, R, C)` array.
pub fn blocks_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    b: &BlockPair<R, C>,
) -> Bound<'py, PyArray3<f64>> {
    Array3::from_shape_fn((2, R, C), |(a, i, k)| b[a][(i, k)]).into_pyarray(py)
}

/// A flat buffer of `rows × cols` values as a `(rows, cols)` array.
pub fn table<'py>(py: Python<'py>, data: Vec<f64>, cols: usize) -> Bound<'py, PyArray2<f64>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    Array2::from_shape_vec((rows, cols), data)
        .expect("rows × cols values")
        .into_pyarray(py)
}

pub fn vec_out<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from_vec(v).into_pyarray(py)
}

pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}
