//! Binding of the lip dynamics: the RK4 stability estimate and `simulate`, which writes its
//! samples straight into the NumPy arrays it returns (no copy after the run).
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use wiperrs_core::{
    EnergyOutput, Method, NormalForce, Options, Output, Problem, Schedule, StabilityLimit,
};

use crate::convert::{slice1, slice2};
use crate::errors::{input_error, run_cancellable, to_pyerr};
use crate::specs::{FrictionSpec, LipSpec};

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

/// The estimated RK4 stability limit: (dt_max, omega_max, rate, zeta_max).
#[pyfunction]
#[pyo3(signature = (*, lip, friction, node_length, n_nodes, max_force))]
pub fn stability_limit(
    lip: PyRef<'_, LipSpec>,
    friction: PyRef<'_, FrictionSpec>,
    node_length: f64,
    n_nodes: usize,
    max_force: f64,
) -> PyResult<(f64, f64, f64, f64)> {
    let problem = Problem {
        lip: lip.core(),
        node_length,
        friction: friction.core(),
        radius: vec![0.0; n_nodes],
        normal_force: NormalForce::Constant(vec![max_force; n_nodes]),
        omega: Schedule::Constant(0.0),
        x0: vec![0.0; n_nodes],
        v0: vec![0.0; n_nodes],
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    };
    let StabilityLimit {
        dt_max,
        omega_max,
        rate,
        zeta_max,
    } = wiperrs_core::stability_limit(&problem).map_err(to_pyerr)?;
    Ok((dt_max, omega_max, rate, zeta_max))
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
    /// The recorded node indices.
    record: Vec<usize>,
    /// Accepted and rejected steps.
    steps: usize,
    rejected: usize,
    /// The instruction set the kernels ran on.
    isa: &'static str,
}

/// An output array the core will fill completely (so it is not zeroed first).
fn empty2<'py>(py: Python<'py>, rows: usize, cols: usize) -> Bound<'py, PyArray2<f64>> {
    // SAFETY: every element is written by the core before the array reaches Python (the
    // sink writes each sample row in order and the run fails as a whole otherwise).
    unsafe { PyArray2::new(py, [rows, cols], false) }
}

fn empty1<'py>(py: Python<'py>, len: usize) -> Bound<'py, PyArray1<f64>> {
    // SAFETY: as for `empty2`.
    unsafe { PyArray1::new(py, [len], false) }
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
) -> PyResult<Problem> {
    let radius = slice1(radius, "radius")?.to_vec();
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
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    })
}

/// One simulation of the lip chain, written into fresh NumPy arrays with the GIL released;
/// Ctrl-C stops it within milliseconds (`KeyboardInterrupt`).
#[pyfunction]
#[pyo3(signature = (*, lip, friction, node_length, radius, forces, force_times, omega_kind,
    omega_values, omega_times, omega_spacing, x0, v0, method, t_end, dt, sample_rate, record,
    record_x, record_v, rtol, atol, energy, max_steps))]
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
    let t = empty1(py, rows);
    let x = record_x.then(|| empty2(py, rows, cols));
    let v = record_v.then(|| empty2(py, rows, cols));
    let e = energy.then(|| (empty1(py, rows), empty1(py, rows), empty1(py, rows)));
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
                ..Default::default()
            };
            wiperrs_core::simulate_into(&problem, &options, out)
        })?
    };
    Ok(SimulationOutput {
        t: t.unbind(),
        x: x.map(Bound::unbind),
        v: v.map(Bound::unbind),
        energy: e.map(|(a, b, c)| (a.unbind(), b.unbind(), c.unbind())),
        record: layout.record,
        steps: stats.steps,
        rejected: stats.rejected,
        isa: stats.isa.name(),
    })
}
