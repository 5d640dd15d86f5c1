//! Binding of the lip dynamics: the RK4 stability estimate and `simulate`, which writes its
//! samples straight into the NumPy arrays it returns (no copy after the run).
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use wiperrs_core::{
    EnergyOutput, Keep, Method, NormalForce, Options, Output, Problem, Schedule, StabilityLimit,
};

use crate::arrays::{empty1, empty2};
use crate::convert::{slice1, slice2};
use crate::errors::{input_error, run_cancellable, run_detached, to_pyerr};
use crate::specs::{body_of, BodySpec, FrictionSpec, LipSpec};

fn normal_force(
    times: Option<&PyReadonlyArray1<'_, f64>>,
    forces: &PyReadonlyArray2<'_, f64>,
    n: usize,
) -> PyResult<NormalForce> {
    let (data, rows, cols) = slice2(forces, "normal_force")?;
    if cols != n {
        return Err(input_error(format!(
            "normal_force has {cols} columns, expected one per node ({n})"
        )));
    }
    match times {
        None if rows == 1 => Ok(NormalForce::Constant(data.to_vec())),
        None => Err(input_error(format!(
            "normal_force has {rows} rows but no times were given"
        ))),
        Some(t) => {
            let t = slice1(t, "normal_force times")?;
            if t.len() != rows {
                return Err(input_error(format!(
                    "normal_force has {rows} rows, expected one per time ({})",
                    t.len()
                )));
            }
            Ok(NormalForce::Table {
                times: t.to_vec(),
                forces: data.to_vec(),
            })
        }
    }
}

fn schedule(
    kind: &str,
    values: &[f64],
    times: Option<&[f64]>,
    spacing: Option<f64>,
) -> PyResult<Schedule> {
    match (kind, times, spacing) {
        ("constant", None, None) if values.len() == 1 => Ok(Schedule::Constant(values[0])),
        ("table", Some(t), None) => Ok(Schedule::Table {
            times: t.to_vec(),
            values: values.to_vec(),
        }),
        ("uniform", None, Some(s)) => Ok(Schedule::Uniform {
            spacing: s,
            values: values.to_vec(),
        }),
        _ => Err(input_error(format!(
            "omega_kind = {kind:?} with {} values, times {}, spacing {}: allowed 'constant' \
             (one value), 'table' (with times) or 'uniform' (with spacing)",
            values.len(),
            if times.is_some() { "given" } else { "absent" },
            if spacing.is_some() { "given" } else { "absent" },
        ))),
    }
}

/// The estimated RK4 stability limit: (dt_max, omega_max, rate, zeta_max); with a body, of
/// the two-layer blade held over `support`. `max_force`: each node's largest normal force
/// (N), length `n_nodes`, as `simulate` bounds it (the chain uses their maximum).
#[pyfunction]
#[pyo3(signature = (*, lip, friction, node_length, n_nodes, max_force, body=None, support=None))]
#[allow(clippy::too_many_arguments)]
pub fn stability_limit(
    py: Python<'_>,
    lip: PyRef<'_, LipSpec>,
    friction: PyRef<'_, FrictionSpec>,
    node_length: f64,
    n_nodes: usize,
    max_force: PyReadonlyArray1<'_, f64>,
    body: Option<PyRef<'_, BodySpec>>,
    support: Option<(f64, f64)>,
) -> PyResult<(f64, f64, f64, f64)> {
    let max_force = slice1(&max_force, "max_force")?.to_vec();
    if max_force.len() != n_nodes {
        return Err(input_error(format!(
            "max_force has {} values, expected n_nodes = {n_nodes} (one per node)",
            max_force.len()
        )));
    }
    let problem = Problem {
        lip: lip.core(),
        node_length,
        friction: friction.core(),
        radius: vec![0.0; n_nodes],
        normal_force: NormalForce::Constant(max_force),
        omega: Schedule::Constant(0.0),
        x0: vec![0.0; n_nodes],
        v0: vec![0.0; n_nodes],
        body: body_of(body.as_deref(), support)?,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    };
    let StabilityLimit {
        dt_max,
        omega_max,
        rate,
        zeta_max,
    } = run_detached(py, || wiperrs_core::stability_limit(&problem))?;
    Ok((dt_max, omega_max, rate, zeta_max))
}

/// Frequencies (Hz) and shapes `[modes, nodes]` of the body's modes.
type ModeArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// The undamped modes of a body held over `support` on `n_nodes` nodes spaced `node_length`,
/// with a lip of `lip_mass` kg/m riding on it: `(frequencies (Hz), shapes [modes, nodes])`,
/// mass-normalised, the lowest `count` (`None`: all).
#[pyfunction]
#[pyo3(signature = (*, body, support, lip_mass, n_nodes, node_length, count=None))]
pub fn body_modes<'py>(
    py: Python<'py>,
    body: PyRef<'py, BodySpec>,
    support: (f64, f64),
    lip_mass: f64,
    n_nodes: usize,
    node_length: f64,
    count: Option<usize>,
) -> PyResult<ModeArrays<'py>> {
    let body = body.core(support);
    let keep = count.map_or(Keep::Below(f64::INFINITY), Keep::Lowest);
    let modes = run_detached(py, || {
        wiperrs_core::body_modes(&body, lip_mass, n_nodes, node_length, keep)
    })?;
    let f = numpy::PyArray1::from_vec(py, modes.frequencies());
    let shapes =
        numpy::PyArray1::from_vec(py, modes.shapes).reshape([modes.omega2.len(), n_nodes])?;
    Ok((f, shapes))
}

/// `(friction_work, dissipated, stored)` per sample (J).
type EnergyArrays = (Py<PyArray1<f64>>, Py<PyArray1<f64>>, Py<PyArray1<f64>>);

/// The samples of one run, in the arrays the core wrote them into.
#[pyclass(frozen, module = "wiperrs._core", get_all)]
pub struct SimulationOutput {
    /// Sample times (s).
    t: Py<PyArray1<f64>>,
    /// Displacements (m), samples x recorded nodes; `None` when not recorded.
    x: Option<Py<PyArray2<f64>>>,
    /// Velocities (m/s), same shape; `None` when not recorded.
    v: Option<Py<PyArray2<f64>>>,
    /// (friction_work, dissipated, stored) per sample (J), or `None`.
    energy: Option<EnergyArrays>,
    /// Body displacements (m), samples x recorded nodes; `None` without a body.
    body_x: Option<Py<PyArray2<f64>>>,
    /// Body velocities (m/s), same shape; `None` without a body.
    body_v: Option<Py<PyArray2<f64>>>,
    /// Body modes the run kept (0 without a body).
    body_modes: usize,
    /// The recorded node indices.
    record: Vec<usize>,
    /// Accepted and rejected steps.
    steps: usize,
    rejected: usize,
    /// The instruction set the kernels ran on.
    isa: &'static str,
}

/// The problem a run integrates.
#[allow(clippy::too_many_arguments)]
fn problem(
    lip: &LipSpec,
    friction: &FrictionSpec,
    node_length: f64,
    radius: &PyReadonlyArray1<'_, f64>,
    forces: &PyReadonlyArray2<'_, f64>,
    force_times: Option<&PyReadonlyArray1<'_, f64>>,
    omega: Schedule,
    x0: &PyReadonlyArray1<'_, f64>,
    v0: &PyReadonlyArray1<'_, f64>,
    body: BodyInputs<'_, '_>,
) -> PyResult<Problem> {
    let radius = slice1(radius, "radius")?.to_vec();
    let state = |a: Option<&PyReadonlyArray1<'_, f64>>, name: &str| -> PyResult<Vec<f64>> {
        Ok(match a {
            Some(a) => slice1(a, name)?.to_vec(),
            None => Vec::new(),
        })
    };
    let n = radius.len();
    Ok(Problem {
        lip: lip.core(),
        node_length,
        friction: friction.core(),
        normal_force: normal_force(force_times, forces, n)?,
        omega,
        radius,
        x0: slice1(x0, "x0")?.to_vec(),
        v0: slice1(v0, "v0")?.to_vec(),
        body: body_of(body.spec, body.support)?,
        body_x0: state(body.x0, "body_x0")?,
        body_v0: state(body.v0, "body_v0")?,
    })
}

/// A run's body: its spec, support and initial state (absent: at rest).
struct BodyInputs<'a, 'py> {
    spec: Option<&'a BodySpec>,
    support: Option<(f64, f64)>,
    x0: Option<&'a PyReadonlyArray1<'py, f64>>,
    v0: Option<&'a PyReadonlyArray1<'py, f64>>,
}

/// One simulation of the lip chain, written into fresh NumPy arrays with the GIL released;
/// Ctrl-C stops it within milliseconds (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (*, lip, friction, node_length, radius, forces, force_times, omega_kind,
    omega_values, omega_times, omega_spacing, x0, v0, method, t_end, dt, sample_rate, record,
    record_x, record_v, rtol, atol, energy, max_steps, body=None, support=None, body_x0=None,
    body_v0=None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    lip: PyRef<'py, LipSpec>,
    friction: PyRef<'py, FrictionSpec>,
    node_length: f64,
    radius: PyReadonlyArray1<'py, f64>,
    forces: PyReadonlyArray2<'py, f64>,
    force_times: Option<PyReadonlyArray1<'py, f64>>,
    omega_kind: &str,
    omega_values: PyReadonlyArray1<'py, f64>,
    omega_times: Option<PyReadonlyArray1<'py, f64>>,
    omega_spacing: Option<f64>,
    x0: PyReadonlyArray1<'py, f64>,
    v0: PyReadonlyArray1<'py, f64>,
    method: &str,
    t_end: f64,
    dt: f64,
    sample_rate: f64,
    record: Option<Vec<usize>>,
    record_x: bool,
    record_v: bool,
    rtol: f64,
    atol: f64,
    energy: bool,
    max_steps: u64,
    body: Option<PyRef<'py, BodySpec>>,
    support: Option<(f64, f64)>,
    body_x0: Option<PyReadonlyArray1<'py, f64>>,
    body_v0: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<SimulationOutput> {
    let omega_times = match &omega_times {
        Some(t) => Some(slice1(t, "omega times")?),
        None => None,
    };
    let omega = schedule(
        omega_kind,
        slice1(&omega_values, "omega values")?,
        omega_times,
        omega_spacing,
    )?;
    let problem = problem(
        &lip,
        &friction,
        node_length,
        &radius,
        &forces,
        force_times.as_ref(),
        omega,
        &x0,
        &v0,
        BodyInputs {
            spec: body.as_deref(),
            support,
            x0: body_x0.as_ref(),
            v0: body_v0.as_ref(),
        },
    )?;
    let options = Options {
        method: Method::from_name(method).map_err(to_pyerr)?,
        t_end,
        dt,
        sample_rate,
        record,
        rtol,
        atol,
        energy,
        isa: None,
        max_steps,
        cancel: None,
    };
    let layout = wiperrs_core::output_layout(&problem, &options).map_err(to_pyerr)?;
    let (rows, cols) = (layout.samples, layout.record.len());
    // Every element is written by the core before the arrays reach Python (the sink writes
    // each sample row in order and the run fails as a whole otherwise).
    let t = empty1::<f64>(py, "the output times", rows)?;
    let samples = |name: &str| empty2::<f64>(py, name, rows, cols);
    let x = record_x.then(|| samples("the output x")).transpose()?;
    let v = record_v.then(|| samples("the output v")).transpose()?;
    let e = if energy {
        let one = || empty1::<f64>(py, "the output energy", rows);
        Some((one()?, one()?, one()?))
    } else {
        None
    };
    let with_body = problem.body.is_some();
    let bx = with_body
        .then(|| samples("the output body_x"))
        .transpose()?;
    let bv = with_body
        .then(|| samples("the output body_v"))
        .transpose()?;
    let stats = {
        let mut tw = t.readwrite();
        let mut xw = x.as_ref().map(|a| a.readwrite());
        let mut vw = v.as_ref().map(|a| a.readwrite());
        let mut ew = e
            .as_ref()
            .map(|(a, b, c)| (a.readwrite(), b.readwrite(), c.readwrite()));
        let ts = tw
            .as_slice_mut()
            .map_err(|_| input_error("t buffer not contiguous"))?;
        let xs = match xw.as_mut() {
            Some(w) => Some(w.as_slice_mut().map_err(|_| input_error("x buffer"))?),
            None => None,
        };
        let vs = match vw.as_mut() {
            Some(w) => Some(w.as_slice_mut().map_err(|_| input_error("v buffer"))?),
            None => None,
        };
        let mut bxw = bx.as_ref().map(|a| a.readwrite());
        let mut bvw = bv.as_ref().map(|a| a.readwrite());
        let bxs = match bxw.as_mut() {
            Some(w) => Some(w.as_slice_mut().map_err(|_| input_error("body_x buffer"))?),
            None => None,
        };
        let bvs = match bvw.as_mut() {
            Some(w) => Some(w.as_slice_mut().map_err(|_| input_error("body_v buffer"))?),
            None => None,
        };
        let es = match ew.as_mut() {
            Some((a, b, c)) => Some(EnergyOutput {
                friction_work: a.as_slice_mut().map_err(|_| input_error("energy buffer"))?,
                dissipated: b.as_slice_mut().map_err(|_| input_error("energy buffer"))?,
                stored: c.as_slice_mut().map_err(|_| input_error("energy buffer"))?,
            }),
            None => None,
        };
        run_cancellable(py, move |cancel| {
            let options = Options {
                cancel: Some(cancel.clone()),
                ..options
            };
            let out = Output {
                t: Some(ts),
                x: xs,
                v: vs,
                energy: es,
                body_x: bxs,
                body_v: bvs,
            };
            wiperrs_core::simulate_into(&problem, &options, out)
        })?
    };
    Ok(SimulationOutput {
        t: t.unbind(),
        x: x.map(Bound::unbind),
        v: v.map(Bound::unbind),
        energy: e.map(|(a, b, c)| (a.unbind(), b.unbind(), c.unbind())),
        body_x: bx.map(Bound::unbind),
        body_v: bv.map(Bound::unbind),
        body_modes: stats.body_modes,
        record: layout.record,
        steps: stats.steps,
        rejected: stats.rejected,
        isa: stats.isa.name(),
    })
}
