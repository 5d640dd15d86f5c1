//! NumPy <-> Rust slices. Arrays arrive as float64 C-contiguous (the Python wrappers call
//! `np.ascontiguousarray`); anything else is refused with the parameter's name.
use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::input_error;

/// Borrow a 1-D float64 array as a slice, naming `name` if it is not contiguous.
pub fn slice1<'a>(arr: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    arr.as_slice()
        .map_err(|_| input_error(format!("{name} must be a C-contiguous float64 array")))
}

/// Borrow a 2-D float64 array as a row-major slice plus its (rows, cols).
pub fn slice2<'a>(
    arr: &'a PyReadonlyArray2<'_, f64>,
    name: &str,
) -> PyResult<(&'a [f64], usize, usize)> {
    let shape = arr.shape();
    let (rows, cols) = (shape[0], shape[1]);
    let data = arr
        .as_slice()
        .map_err(|_| input_error(format!("{name} must be a C-contiguous float64 array")))?;
    Ok((data, rows, cols))
}
