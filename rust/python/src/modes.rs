//! Binding of the linear stability of steady sliding (`wiperrs.chatter`): one analysis, many
//! in parallel, and the sensitivities of the rightmost eigenvalue. GIL released; Ctrl-C stops
//! a batch.
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use wiperrs_core::{ModesOptions, Sliding, SlidingCase, Solver, Stability, Which};

use crate::convert::{slice1, slice2};
use crate::errors::{input_error, run_cancellable, run_detached};
use crate::specs::{body_of, BodySpec, FrictionSpec, LipSpec};

/// One analysis, as NumPy arrays (modes sorted by growth rate, descending).
#[pyclass(frozen, module = "wiperrs._core", get_all)]
pub struct StabilityOutput {
    /// Growth rate of each mode (1/s).
    growth_rate: Py<PyArray1<f64>>,
    /// Frequency of each mode (Hz; 0 for a real eigenvalue).
    frequency: Py<PyArray1<f64>>,
    /// Damping ratio of each mode.
    damping_ratio: Py<PyArray1<f64>>,
    /// Inclusion radius of each eigenvalue (1/s; NaN from the dense solver).
    error_bound: Py<PyArray1<f64>>,
    /// Mode shapes, modes x nodes (complex, largest component 1), or None.
    shapes: Option<Py<PyArray2<Complex64>>>,
    /// The two-layer blade's body part of each mode, scaled with the lip's; None for the
    /// chain or without shapes.
    body_shapes: Option<Py<PyArray2<Complex64>>>,
    /// Steady-sliding displacement per node (m).
    steady_state: Py<PyArray1<f64>>,
    /// Friction slope mu'(V_i) per node (s/m).
    friction_slope: Py<PyArray1<f64>>,
    /// Each node's own damping with friction, c + mu'(V_i) N_i (N s/m).
    node_damping: Py<PyArray1<f64>>,
    /// Nodes with c + mu' N < 0.
    negative_damping: Py<PyArray1<bool>>,
    /// Nodes in the law's regularised regime.
    regularised: Py<PyArray1<bool>>,
    /// Slip speed below which the law is regularised (m/s).
    regularised_below: f64,
    /// "aberth", "dense" or "shift-invert" (the two-layer blade's).
    solver: &'static str,
    /// Whether the reported eigenvalues are certified.
    certified: bool,
}

fn output(py: Python<'_>, s: Stability, shapes: bool) -> PyResult<StabilityOutput> {
    let k = s.modes.len();
    let n = s.steady_state.len();
    let col = |f: fn(&wiperrs_core::Mode) -> f64| -> Vec<f64> { s.modes.iter().map(f).collect() };
    let growth = col(|m| m.growth_rate);
    let freq = col(|m| m.frequency);
    let zeta = col(|m| m.damping_ratio);
    let bound = col(|m| m.error_bound);
    let table = |re: fn(&wiperrs_core::Mode) -> &Vec<f64>,
                 im: fn(&wiperrs_core::Mode) -> &Vec<f64>|
     -> PyResult<Option<Py<PyArray2<Complex64>>>> {
        if !(shapes && k > 0 && s.modes.iter().all(|m| re(m).len() == n)) {
            return Ok(None);
        }
        let data: Vec<Complex64> = s
            .modes
            .iter()
            .flat_map(|m| re(m).iter().zip(im(m)).map(|(&a, &b)| Complex64::new(a, b)))
            .collect();
        Ok(Some(data.into_pyarray(py).reshape([k, n])?.unbind()))
    };
    let body_shapes = table(|m| &m.body_shape_re, |m| &m.body_shape_im)?;
    let shapes = if shapes && k == 0 {
        Some(
            Vec::<Complex64>::new()
                .into_pyarray(py)
                .reshape([0, n])?
                .unbind(),
        )
    } else {
        table(|m| &m.shape_re, |m| &m.shape_im)?
    };
    Ok(StabilityOutput {
        growth_rate: growth.into_pyarray(py).unbind(),
        frequency: freq.into_pyarray(py).unbind(),
        damping_ratio: zeta.into_pyarray(py).unbind(),
        error_bound: bound.into_pyarray(py).unbind(),
        shapes,
        body_shapes,
        steady_state: s.steady_state.into_pyarray(py).unbind(),
        friction_slope: s.friction_slope.into_pyarray(py).unbind(),
        node_damping: s.node_damping.into_pyarray(py).unbind(),
        negative_damping: s.negative_damping.into_pyarray(py).unbind(),
        regularised: s.regularised.into_pyarray(py).unbind(),
        regularised_below: s.regularised_below,
        solver: match s.solver {
            Solver::Aberth => "aberth",
            Solver::Dense => "dense",
            Solver::ShiftInvert => "shift-invert",
        },
        certified: s.certified,
    })
}

/// The steady sliding one analysis linearises about.
fn sliding<'a>(
    lip: &LipSpec,
    friction: &FrictionSpec,
    node_length: f64,
    radius: &'a PyReadonlyArray1<'_, f64>,
    omega: f64,
    normal_force: &'a PyReadonlyArray1<'_, f64>,
) -> PyResult<Sliding<'a>> {
    Ok(Sliding {
        lip: lip.core(),
        node_length,
        law: friction.core(),
        radius: slice1(radius, "radius")?,
        omega,
        normal_force: slice1(normal_force, "normal_force")?,
    })
}

fn which(modes: Option<usize>) -> PyResult<Which> {
    match modes {
        None => Ok(Which::All),
        Some(0) => Err(input_error(
            "modes = 0 is invalid: allowed >= 1 or None (all)",
        )),
        Some(k) => Ok(Which::Rightmost(k)),
    }
}

/// The linear stability of steady sliding for one force distribution and speed; with a
/// body (and its support, the connector's extent in m from the heel), of the two-layer blade.
#[pyfunction]
#[pyo3(signature = (*, lip, friction, node_length, radius, omega, normal_force, modes=None,
    shapes=true, body=None, support=None))]
#[allow(clippy::too_many_arguments)]
pub fn sliding_stability(
    py: Python<'_>,
    lip: PyRef<'_, LipSpec>,
    friction: PyRef<'_, FrictionSpec>,
    node_length: f64,
    radius: PyReadonlyArray1<'_, f64>,
    omega: f64,
    normal_force: PyReadonlyArray1<'_, f64>,
    modes: Option<usize>,
    shapes: bool,
    body: Option<PyRef<'_, BodySpec>>,
    support: Option<(f64, f64)>,
) -> PyResult<StabilityOutput> {
    let problem = sliding(&lip, &friction, node_length, &radius, omega, &normal_force)?;
    let body = body_of(body.as_deref(), support)?;
    let options = ModesOptions {
        which: which(modes)?,
        shapes,
    };
    let s = run_cancellable(py, |cancel| match &body {
        Some(b) => wiperrs_core::analyse_two_layer(&problem, b, &options, Some(cancel)),
        None => wiperrs_core::analyse(&problem, &options, Some(cancel)),
    })?;
    output(py, s, shapes)
}

/// One case of a batch: its analysis, or its own error `(exception class, message)`.
#[derive(IntoPyObject)]
pub enum CaseOutput {
    /// The analysis.
    Ok(StabilityOutput),
    /// The error.
    Err((String, String)),
}

/// Many analyses in parallel (rayon; bit-identical whatever the thread count): one lip, law
/// and node length per case (or one for all), radii and forces cases x nodes. Each case gives
/// its StabilityOutput (without shapes) or its own error `(class name, message)`.
#[pyfunction]
#[pyo3(signature = (*, lips, frictions, node_lengths, radius, omegas, normal_force, modes,
    n_threads=None, bodies=None, supports=None))]
#[allow(clippy::too_many_arguments)]
pub fn sliding_stability_many(
    py: Python<'_>,
    lips: Vec<PyRef<'_, LipSpec>>,
    frictions: Vec<PyRef<'_, FrictionSpec>>,
    node_lengths: PyReadonlyArray1<'_, f64>,
    radius: PyReadonlyArray2<'_, f64>,
    omegas: PyReadonlyArray1<'_, f64>,
    normal_force: PyReadonlyArray2<'_, f64>,
    modes: usize,
    n_threads: Option<usize>,
    bodies: Option<Vec<Option<PyRef<'_, BodySpec>>>>,
    supports: Option<Vec<Option<(f64, f64)>>>,
) -> PyResult<Vec<CaseOutput>> {
    let (r, m, n) = slice2(&radius, "radius")?;
    let (f, fm, fname) = slice2(&normal_force, "normal_force")?;
    let ds = slice1(&node_lengths, "node_lengths")?;
    let pick = |len: usize, what: &str| -> PyResult<()> {
        if len == 1 || len == m {
            Ok(())
        } else {
            Err(input_error(format!(
                "{what} has {len} entries, expected 1 or {m} (the cases)"
            )))
        }
    };
    pick(lips.len(), "lips")?;
    pick(frictions.len(), "frictions")?;
    pick(ds.len(), "node_lengths")?;
    if fm != m || fname != n || omegas.len() != m {
        return Err(input_error(format!(
            "radius is {m}x{n}, normal_force {fm}x{fname}, omegas {}: they must agree",
            omegas.len()
        )));
    }
    let om = slice1(&omegas, "omegas")?;
    let cases: Vec<SlidingCase> = (0..m)
        .map(|k| SlidingCase {
            lip: lips[k.min(lips.len() - 1)].core(),
            node_length: ds[k.min(ds.len() - 1)],
            law: frictions[k.min(frictions.len() - 1)].core(),
            radius: r[k * n..(k + 1) * n].to_vec(),
            omega: om[k],
            normal_force: f[k * n..(k + 1) * n].to_vec(),
        })
        .collect();
    let options = ModesOptions {
        which: which(Some(modes))?,
        shapes: false,
    };
    let bodies = case_bodies(bodies, supports, m)?;
    let results = run_cancellable(py, |cancel| match &bodies {
        Some(b) => {
            wiperrs_core::analyse_each_on_bodies(&cases, b, &options, n_threads, Some(cancel))
        }
        None => wiperrs_core::analyse_each(&cases, &options, n_threads, Some(cancel)),
    })?;
    results
        .into_iter()
        .map(|r| match r {
            Ok(s) => Ok(CaseOutput::Ok(output(py, s, false)?)),
            Err(e) => {
                let err = crate::errors::to_pyerr(e);
                let name = err.get_type(py).name()?.to_string();
                Ok(CaseOutput::Err((name, err.value(py).to_string())))
            }
        })
        .collect()
}

/// Each case's body (`None` for the chain) of optional body specs and supports (1 or `m`
/// each, the same length); `None` when no case has a body.
#[allow(clippy::type_complexity)]
fn case_bodies(
    bodies: Option<Vec<Option<PyRef<'_, BodySpec>>>>,
    supports: Option<Vec<Option<(f64, f64)>>>,
    m: usize,
) -> PyResult<Option<Vec<Option<wiperrs_core::Body>>>> {
    let (bodies, supports) = match (bodies, supports) {
        (None, None) => return Ok(None),
        (Some(b), Some(s)) => (b, s),
        _ => {
            return Err(input_error(
                "bodies and supports go together: give both (one per case, or one for all)",
            ))
        }
    };
    if bodies.len() != supports.len() || !(bodies.len() == 1 || bodies.len() == m) {
        return Err(input_error(format!(
            "bodies has {} entries and supports {}: expected the same, 1 or {m} (the cases)",
            bodies.len(),
            supports.len()
        )));
    }
    let out = bodies
        .iter()
        .zip(&supports)
        .map(|(b, s)| body_of(b.as_deref(), *s))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Some(out))
}

/// Sensitivities of the rightmost eigenvalue: (growth_rate, frequency, d growth / d N_i,
/// d frequency / d N_i, d growth / d omega, d frequency / d omega, separation).
#[pyfunction]
#[pyo3(signature = (*, lip, friction, node_length, radius, omega, normal_force))]
#[allow(clippy::type_complexity)]
pub fn sliding_sensitivity<'py>(
    py: Python<'py>,
    lip: PyRef<'py, LipSpec>,
    friction: PyRef<'py, FrictionSpec>,
    node_length: f64,
    radius: PyReadonlyArray1<'py, f64>,
    omega: f64,
    normal_force: PyReadonlyArray1<'py, f64>,
) -> PyResult<(
    f64,
    f64,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
    f64,
    f64,
)> {
    let problem = sliding(&lip, &friction, node_length, &radius, omega, &normal_force)?;
    let s = run_detached(py, || wiperrs_core::sensitivity(&problem, None))?;
    Ok((
        s.growth_rate,
        s.frequency,
        s.d_growth_rate_d_normal_force.into_pyarray(py),
        s.d_frequency_d_normal_force.into_pyarray(py),
        s.d_growth_rate_d_omega,
        s.d_frequency_d_omega,
        s.separation,
    ))
}
