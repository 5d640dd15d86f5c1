//! `wiperrs._core`: the Python face of wiperrs-core. Only conversion, validation of shapes and
//! GIL release live here; the numerics are in the core crate.
use pyo3::prelude::*;

mod contact;
mod convert;
mod dynamics;
mod errors;
mod sweep;
mod wipe;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    contact::register(m)?;
    sweep::register(m)?;
    dynamics::register(m)?;
    wipe::register(m)?;
    Ok(())
}
