//! The lip and the friction law as one structured value each, built once on the Python side
//! (`Lip._spec()`, `law._spec()`) and passed to every entry point that needs them: simulate,
//! the RK4 stability limit, the wipe stepper, the sweep and the stability analysis.
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use wiperrs_core::{Body, BodyParams, FrictionLaw, LipParams};

use crate::convert::slice1;
use crate::errors::{run_detached, to_pyerr};

/// The lip's per-length properties (kg/m, N/m^2, N s/m^2, N, N s), as one value.
#[pyclass(frozen, module = "wiperrs._core", get_all)]
pub struct LipSpec {
    mass: f64,
    stiffness: f64,
    damping: f64,
    coupling_stiffness: f64,
    coupling_damping: f64,
}

#[pymethods]
impl LipSpec {
    #[new]
    #[pyo3(signature = (*, mass, stiffness, damping, coupling_stiffness, coupling_damping))]
    fn new(
        mass: f64,
        stiffness: f64,
        damping: f64,
        coupling_stiffness: f64,
        coupling_damping: f64,
    ) -> Self {
        LipSpec {
            mass,
            stiffness,
            damping,
            coupling_stiffness,
            coupling_damping,
        }
    }
}

impl LipSpec {
    /// The core's value.
    pub fn core(&self) -> LipParams {
        LipParams {
            mass: self.mass,
            stiffness: self.stiffness,
            damping: self.damping,
            coupling_stiffness: self.coupling_stiffness,
            coupling_damping: self.coupling_damping,
        }
    }
}

/// The body's properties (kg/m, N m^2, N s/m^2, N/m, N s/m, kg) and the highest body mode
/// frequency the integrators keep (Hz), as one value; where the arm holds it (the support)
/// is given with each call, as it depends on the blade and the attachment.
#[pyclass(frozen, module = "wiperrs._core", get_all)]
pub struct BodySpec {
    mass: f64,
    bending_stiffness: f64,
    damping: f64,
    support_stiffness: f64,
    support_damping: f64,
    arm_mass: f64,
    mode_cutoff: f64,
}

#[pymethods]
impl BodySpec {
    #[new]
    #[pyo3(signature = (*, mass, bending_stiffness, damping, support_stiffness, support_damping,
        arm_mass, mode_cutoff))]
    fn new(
        mass: f64,
        bending_stiffness: f64,
        damping: f64,
        support_stiffness: f64,
        support_damping: f64,
        arm_mass: f64,
        mode_cutoff: f64,
    ) -> PyResult<Self> {
        let spec = BodySpec {
            mass,
            bending_stiffness,
            damping,
            support_stiffness,
            support_damping,
            arm_mass,
            mode_cutoff,
        };
        spec.params().validate().map_err(to_pyerr)?;
        Ok(spec)
    }
}

impl BodySpec {
    fn params(&self) -> BodyParams {
        BodyParams {
            mass: self.mass,
            bending_stiffness: self.bending_stiffness,
            damping: self.damping,
            support_stiffness: self.support_stiffness,
            support_damping: self.support_damping,
            arm_mass: self.arm_mass,
        }
    }

    /// The core's body, held over `support` (m along the blade from the heel node).
    pub fn core(&self, support: (f64, f64)) -> Body {
        Body {
            params: self.params(),
            support,
            mode_cutoff: self.mode_cutoff,
        }
    }
}

/// The core's body of an optional spec: a support is required with a body, refused without.
pub fn body_of(body: Option<&BodySpec>, support: Option<(f64, f64)>) -> PyResult<Option<Body>> {
    match (body, support) {
        (Some(b), Some(s)) => Ok(Some(b.core(s))),
        (None, None) => Ok(None),
        (Some(_), None) => Err(crate::errors::input_error(
            "support = None is invalid with a body: give the connector's extent (s_start, s_end) \
             in m along the blade from the heel",
        )),
        (None, Some(_)) => Err(crate::errors::input_error(
            "support is only for a run with a body (body = None)",
        )),
    }
}

/// A friction law by kind ("makkar", "coulomb", "exponential_stribeck") and parameters in
/// constructor order, checked when built; evaluates `mu(v)` and its exact slope with the
/// core's kernels (the very ones the integrators use).
#[pyclass(frozen, module = "wiperrs._core")]
pub struct FrictionSpec {
    law: FrictionLaw,
    kind: String,
    params: Vec<f64>,
}

#[pymethods]
impl FrictionSpec {
    #[new]
    #[pyo3(signature = (*, kind, params))]
    fn new(kind: &str, params: Vec<f64>) -> PyResult<Self> {
        let law = FrictionLaw::from_parts(kind, &params).map_err(to_pyerr)?;
        Ok(FrictionSpec {
            law,
            kind: kind.to_string(),
            params,
        })
    }

    #[getter]
    fn kind(&self) -> &str {
        &self.kind
    }

    #[getter]
    fn params(&self) -> Vec<f64> {
        self.params.clone()
    }

    /// `mu(v)` at each slip velocity (m/s).
    fn mu<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.each(py, &v, FrictionLaw::mu_into)
    }

    /// The exact slope `mu'(v)` (s/m) at each slip velocity.
    fn slope<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.each(py, &v, FrictionLaw::slope_into)
    }

    /// Rigorous bounds `(lo, hi)` of `mu'(v)` over all `v`.
    fn slope_bounds(&self) -> (f64, f64) {
        self.law.slope_bounds()
    }

    /// Slip speed (m/s) below which `mu'` depends on the law's regularisation, not on its
    /// physics.
    #[getter]
    fn regularised_below(&self) -> f64 {
        self.law.regularised_below()
    }
}

impl FrictionSpec {
    /// The core's value.
    pub fn core(&self) -> FrictionLaw {
        self.law
    }

    /// One of the law's vector kernels over `v`, GIL released.
    fn each<'py>(
        &self,
        py: Python<'py>,
        v: &PyReadonlyArray1<'py, f64>,
        kernel: fn(&FrictionLaw, &[f64], &mut [f64]) -> wiperrs_core::Result<()>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = slice1(v, "v")?;
        let law = self.law;
        let out = run_detached(py, || {
            let mut out = vec![0.0; v.len()];
            kernel(&law, v, &mut out)?;
            Ok(out)
        })?;
        Ok(out.into_pyarray(py))
    }
}
