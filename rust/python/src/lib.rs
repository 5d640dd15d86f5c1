//! `wiperrs._core`: the Python face of wiperrs-core. Only conversion, validation of shapes and
//! GIL release live here; the numerics are in the core crate.
use pyo3::prelude::*;

mod arrays;
mod contact;
mod convert;
mod dynamics;
mod errors;
mod modes;
mod specs;
mod sweep;
mod wipe;

/// The extension module: every exported item, by domain, in one place.
#[pymodule]
mod _core {
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::contact::{solve_contact_many, ContactSolver};
    #[pymodule_export]
    use super::dynamics::{body_modes, simulate, stability_limit, SimulationOutput};
    #[pymodule_export]
    use super::modes::{
        sliding_sensitivity, sliding_stability, sliding_stability_many, StabilityOutput,
    };
    #[pymodule_export]
    use super::specs::{BodySpec, FrictionSpec, LipSpec};
    #[pymodule_export]
    use super::sweep::run_designs;
    #[pymodule_export]
    use super::wipe::{FinishedStrokes, WipeChunk, WipeReducer, WipeStepper};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
