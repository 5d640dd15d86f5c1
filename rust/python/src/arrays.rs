//! NumPy arrays the binding allocates, allocated fallibly.
//!
//! rust-numpy's `PyArray::new` and `from_slice` hand NumPy's result to
//! `Bound::from_owned_ptr`, which panics ("PyObject pointer is null") when NumPy could not
//! allocate: a `PanicException`, a `BaseException` that `except Exception` misses. Here the
//! array comes from `numpy.empty`, whose `MemoryError` becomes an `InputError` naming the
//! array and its size.
use numpy::{Element, PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::input_error;

fn empty_any<'py, T: Element>(
    py: Python<'py>,
    what: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let dims = PyTuple::new(py, shape)?;
    let numpy = py.import("numpy")?;
    numpy
        .getattr("empty")?
        .call1((dims, T::get_dtype(py)))
        .map_err(|err| {
            if !err.is_instance_of::<PyMemoryError>(py) {
                return err;
            }
            let count = shape.iter().map(|&n| n as f64).product::<f64>();
            let bytes = count * std::mem::size_of::<T>() as f64;
            input_error(format!(
                "{what} ({shape:?} values, {bytes:.4e} bytes) could not be allocated: this \
                 process is out of memory (its limits: RLIMIT_AS, the cgroup's memory limit); \
                 ask for less output (fewer nodes, samples or cases)"
            ))
        })
}

/// An uninitialised 1-D array of `len` values (`what` names it in the error).
pub fn empty1<'py, T: Element>(
    py: Python<'py>,
    what: &str,
    len: usize,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    Ok(empty_any::<T>(py, what, &[len])?.cast_into::<PyArray1<T>>()?)
}

/// An uninitialised 2-D array of `rows x cols` values.
pub fn empty2<'py, T: Element>(
    py: Python<'py>,
    what: &str,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    Ok(empty_any::<T>(py, what, &[rows, cols])?.cast_into::<PyArray2<T>>()?)
}

/// A 1-D copy of `data`.
pub fn copy1<'py, T: Element + Copy>(
    py: Python<'py>,
    what: &str,
    data: &[T],
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let out = empty1::<T>(py, what, data.len())?;
    out.readwrite()
        .as_slice_mut()
        .map_err(|_| input_error(format!("{what}: a fresh array is not contiguous")))?
        .copy_from_slice(data);
    Ok(out)
}

/// A 2-D copy of row-major `data` with `cols` columns.
pub fn copy2<'py, T: Element + Copy>(
    py: Python<'py>,
    what: &str,
    data: &[T],
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let rows = data.len().checked_div(cols).unwrap_or(0);
    let out = empty2::<T>(py, what, rows, cols)?;
    out.readwrite()
        .as_slice_mut()
        .map_err(|_| input_error(format!("{what}: a fresh array is not contiguous")))?
        .copy_from_slice(data);
    Ok(out)
}
