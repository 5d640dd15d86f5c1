//! Binding of whole wipe cycles: a stepper built once per run and kept across chunks
//! (`WipeStepper.advance`, GIL released, Ctrl-C stops it mid-chunk), the chunk it returns
//! (`WipeChunk`), and the streamed reductions fed with each chunk (`WipeReducer`).
use std::collections::HashMap;
use std::sync::Mutex;

use numpy::{Element, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use wiperrs_core::{
    ArcForces, FinishedStrokes as CoreStrokes, StrokeClock, WipeIntegrator, WipeMotion,
    WipeOptions, WipeProblem, WipeReducer as CoreReducer, WipeState, WipeStepper as CoreStepper,
};

use crate::arrays::{copy1, copy2};
use crate::convert::{slice1, slice2};
use crate::errors::{input_error, run_cancellable, run_detached, WiperrsError};
use crate::specs::{body_of, BodySpec, FrictionSpec, LipSpec};

fn poisoned() -> PyErr {
    WiperrsError::new_err(
        "this wipe object was poisoned by an earlier internal error; build a new one",
    )
}

fn array1<'py, T: Element + Copy>(
    py: Python<'py>,
    data: &[T],
) -> PyResult<Bound<'py, PyArray1<T>>> {
    copy1(py, "a wipe chunk's array", data)
}

fn array2<'py>(py: Python<'py>, data: &[f64], cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    copy2(py, "a wipe chunk's array", data, cols)
}

fn motion(
    kind: &str,
    start: f64,
    arc: f64,
    period: f64,
    table: &PyReadonlyArray2<'_, f64>,
) -> PyResult<WipeMotion> {
    match kind {
        "sinusoidal" => Ok(WipeMotion::Sinusoidal { start, arc, period }),
        "table" => {
            let (data, rows, cols) = slice2(table, "motion_table")?;
            if cols != 3 {
                return Err(input_error(format!(
                    "motion_table has {cols} columns, expected 3 (t, theta, slope)"
                )));
            }
            let col = |c: usize| (0..rows).map(|r| data[r * 3 + c]).collect::<Vec<f64>>();
            Ok(WipeMotion::Table {
                start,
                arc,
                period,
                times: col(0),
                theta: col(1),
                slopes: col(2),
            })
        }
        other => Err(input_error(format!(
            "motion_kind = {other:?} is invalid: allowed 'sinusoidal' or 'table'"
        ))),
    }
}

/// A saved modal state (None: none given).
fn modal(a: Option<&PyReadonlyArray1<'_, f64>>, name: &str) -> PyResult<Vec<f64>> {
    Ok(match a {
        Some(a) => slice1(a, name)?.to_vec(),
        None => Vec::new(),
    })
}

/// The body at rest in its `modes` when no modal state was given.
fn at_rest_if_empty(given: Vec<f64>, modes: usize) -> Vec<f64> {
    if given.is_empty() {
        vec![0.0; modes]
    } else {
        given
    }
}

fn arc_forces(
    angles: &PyReadonlyArray1<'_, f64>,
    forces: &PyReadonlyArray2<'_, f64>,
    n: usize,
) -> PyResult<ArcForces> {
    let (data, rows, cols) = slice2(forces, "arc_forces")?;
    let angles = slice1(angles, "arc_angles")?;
    if cols != n || rows != angles.len() {
        return Err(input_error(format!(
            "arc_forces has shape ({rows}, {cols}), expected ({}, {n}): one row per arc angle, \
             one column per node",
            angles.len()
        )));
    }
    Ok(ArcForces {
        angles: angles.to_vec(),
        forces: data.to_vec(),
    })
}

/// The samples of one chunk and the exact state after it. Each array attribute is a new
/// NumPy copy of the chunk's data.
#[pyclass(frozen, module = "wiperrs._core")]
pub struct WipeChunk {
    t: Vec<f64>,
    theta: Vec<f64>,
    omega: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
    /// The body's displacement and velocity at the recorded nodes (empty without a body).
    body_x: Vec<f64>,
    body_v: Vec<f64>,
    cols: usize,
    step: u64,
    x_end: Vec<f64>,
    v_end: Vec<f64>,
    /// The body's exact modal state after the chunk (empty without a body).
    q_end: Vec<f64>,
    p_end: Vec<f64>,
    with_body: bool,
}

#[pymethods]
impl WipeChunk {
    #[getter]
    fn rows(&self) -> usize {
        self.t.len()
    }
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.t)
    }
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.theta)
    }
    #[getter]
    fn omega<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.omega)
    }
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.x, self.cols)
    }
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.v, self.cols)
    }
    /// None without a body.
    #[getter]
    fn body_x<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.has_body()
            .then(|| array2(py, &self.body_x, self.cols))
            .transpose()
    }
    /// None without a body.
    #[getter]
    fn body_v<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.has_body()
            .then(|| array2(py, &self.body_v, self.cols))
            .transpose()
    }
    #[getter]
    fn step(&self) -> u64 {
        self.step
    }
    /// The body's modal coordinates after the chunk (None without a body).
    #[getter]
    fn q_end<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        self.has_body().then(|| array1(py, &self.q_end)).transpose()
    }
    /// The body's modal velocities after the chunk (None without a body).
    #[getter]
    fn p_end<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        self.has_body().then(|| array1(py, &self.p_end)).transpose()
    }
    #[getter]
    fn x_end<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.x_end)
    }
    #[getter]
    fn v_end<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.v_end)
    }
}

impl WipeChunk {
    fn has_body(&self) -> bool {
        self.with_body
    }
}

/// A wipe run's integrator and exact state, built once and advanced chunk by chunk.
#[pyclass(frozen, module = "wiperrs._core")]
pub struct WipeStepper {
    inner: Mutex<CoreStepper>,
    cols: usize,
    stride: u64,
    isa: &'static str,
}

#[pymethods]
impl WipeStepper {
    #[new]
    #[pyo3(signature = (*, lip, friction, node_length, radius, motion_kind, motion_start,
        motion_arc, motion_period, motion_table, arc_angles, arc_forces, dt, sample_rate,
        record, step=0, x=None, v=None, body=None, support=None, q=None, p=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        lip: PyRef<'_, LipSpec>,
        friction: PyRef<'_, FrictionSpec>,
        node_length: f64,
        radius: PyReadonlyArray1<'_, f64>,
        motion_kind: &str,
        motion_start: f64,
        motion_arc: f64,
        motion_period: f64,
        motion_table: PyReadonlyArray2<'_, f64>,
        arc_angles: PyReadonlyArray1<'_, f64>,
        arc_forces: PyReadonlyArray2<'_, f64>,
        dt: f64,
        sample_rate: f64,
        record: Option<Vec<usize>>,
        step: u64,
        x: Option<PyReadonlyArray1<'_, f64>>,
        v: Option<PyReadonlyArray1<'_, f64>>,
        body: Option<PyRef<'_, BodySpec>>,
        support: Option<(f64, f64)>,
        q: Option<PyReadonlyArray1<'_, f64>>,
        p: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<Self> {
        let radius = slice1(&radius, "radius")?.to_vec();
        let n = radius.len();
        let body = body_of(body.as_deref(), support)?;
        let problem = WipeProblem {
            lip: lip.core(),
            node_length,
            friction: friction.core(),
            radius,
            motion: motion(
                motion_kind,
                motion_start,
                motion_arc,
                motion_period,
                &motion_table,
            )?,
            forces: self::arc_forces(&arc_angles, &arc_forces, n)?,
            body,
        };
        let options = WipeOptions {
            dt,
            sample_rate,
            record,
            isa: None,
        };
        let state = WipeState {
            step,
            x: match &x {
                Some(a) => slice1(a, "x")?.to_vec(),
                None => vec![0.0; n],
            },
            v: match &v {
                Some(a) => slice1(a, "v")?.to_vec(),
                None => vec![0.0; n],
            },
            q: modal(q.as_ref(), "q")?,
            p: modal(p.as_ref(), "p")?,
        };
        let stepper = run_detached(py, move || {
            let integrator = WipeIntegrator::new(problem, &options)?;
            // A run with a body starts at rest in its modes unless given a saved q, p.
            let modes = integrator.body_modes();
            let state = WipeState {
                q: at_rest_if_empty(state.q, modes),
                p: at_rest_if_empty(state.p, modes),
                ..state
            };
            CoreStepper::new(integrator, state)
        })?;
        let w = stepper.integrator();
        Ok(WipeStepper {
            cols: w.record().len(),
            stride: w.steps_per_sample(),
            isa: w.isa().name(),
            inner: Mutex::new(stepper),
        })
    }

    /// Advance by `samples` output samples (GIL released; Ctrl-C stops it within the core's
    /// polling interval and leaves the stepper at the last completed chunk).
    fn advance(&self, py: Python<'_>, samples: usize) -> PyResult<WipeChunk> {
        let inner = &self.inner;
        let cols = self.cols;
        let out = run_cancellable(py, move |cancel| {
            let Ok(mut st) = inner.lock() else {
                return Ok(None);
            };
            let chunk = st.advance(samples, Some(cancel))?;
            let s = st.state();
            Ok(Some(WipeChunk {
                t: chunk.t,
                theta: chunk.theta,
                omega: chunk.omega,
                x: chunk.x,
                v: chunk.v,
                body_x: chunk.body_x,
                body_v: chunk.body_v,
                cols,
                step: s.step,
                x_end: s.x.clone(),
                v_end: s.v.clone(),
                q_end: s.q.clone(),
                p_end: s.p.clone(),
                with_body: st.integrator().two_layer().is_some(),
            }))
        })?;
        out.ok_or_else(poisoned)
    }

    /// Check that a chunk of `samples` fits in memory (raises InputError naming the size).
    fn check_chunk(&self, samples: usize) -> PyResult<()> {
        let st = self.inner.lock().map_err(|_| poisoned())?;
        st.check_chunk(samples).map_err(crate::errors::to_pyerr)
    }

    #[getter]
    fn step(&self) -> PyResult<u64> {
        Ok(self.inner.lock().map_err(|_| poisoned())?.state().step)
    }
    #[getter]
    fn steps_per_sample(&self) -> u64 {
        self.stride
    }
    #[getter]
    fn columns(&self) -> usize {
        self.cols
    }
    /// The body modes the run keeps (0 without a body): the length of `q_end`, `p_end`.
    #[getter]
    fn body_modes(&self) -> PyResult<usize> {
        Ok(self
            .inner
            .lock()
            .map_err(|_| poisoned())?
            .integrator()
            .body_modes())
    }
    #[getter]
    fn isa(&self) -> &'static str {
        self.isa
    }
}

/// The strokes one chunk finished (mean, rms, p2p of shape (strokes, columns)).
#[pyclass(frozen, module = "wiperrs._core")]
pub struct FinishedStrokes {
    inner: CoreStrokes,
    cols: usize,
}

#[pymethods]
impl FinishedStrokes {
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    #[getter]
    fn index<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        array1(py, &self.inner.index)
    }
    #[getter]
    fn samples<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        array1(py, &self.inner.samples)
    }
    #[getter]
    fn direction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        array1(py, &self.inner.direction)
    }
    #[getter]
    fn t_start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.inner.t_start)
    }
    #[getter]
    fn t_end<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        array1(py, &self.inner.t_end)
    }
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.inner.mean, self.cols)
    }
    #[getter]
    fn rms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.inner.rms, self.cols)
    }
    #[getter]
    fn p2p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.inner.p2p, self.cols)
    }
}

type State<'py> = HashMap<String, Bound<'py, PyAny>>;

/// A run's streamed reductions: per-stroke statistics and the running Welch spectrum.
#[pyclass(frozen, module = "wiperrs._core")]
pub struct WipeReducer {
    inner: Mutex<CoreReducer>,
    cols: usize,
}

#[pymethods]
impl WipeReducer {
    #[new]
    #[pyo3(signature = (*, columns, period, outer_reversal, strokes, nperseg, sample_rate,
        state=None))]
    fn new(
        columns: usize,
        period: f64,
        outer_reversal: f64,
        strokes: bool,
        nperseg: usize,
        sample_rate: f64,
        state: Option<HashMap<String, PyReadonlyArray1<'_, f64>>>,
    ) -> PyResult<Self> {
        let clock = strokes.then_some(StrokeClock {
            period,
            outer: outer_reversal,
        });
        let mut r = CoreReducer::new(columns, clock, nperseg, sample_rate)
            .map_err(crate::errors::to_pyerr)?;
        if let Some(state) = state {
            restore(&mut r, &state)?;
        }
        Ok(WipeReducer {
            inner: Mutex::new(r),
            cols: columns,
        })
    }

    /// Feed a chunk's samples (GIL released); returns the strokes it finished.
    fn update(&self, py: Python<'_>, chunk: Bound<'_, WipeChunk>) -> PyResult<FinishedStrokes> {
        let c = chunk.get();
        let (t, x) = (&c.t[..], &c.x[..]);
        let inner = &self.inner;
        let done = run_detached(py, move || {
            let Ok(mut r) = inner.lock() else {
                return Ok(None);
            };
            r.update(t, x).map(Some)
        })?;
        Ok(FinishedStrokes {
            inner: done.ok_or_else(poisoned)?,
            cols: self.cols,
        })
    }

    /// The exact state: named float64 arrays (counters stored exactly as float64 integers).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<State<'py>> {
        let r = self.inner.lock().map_err(|_| poisoned())?;
        let mut out = State::new();
        let mut put = |name: &str, data: &[f64]| -> PyResult<()> {
            out.insert(name.to_string(), array1(py, data)?.into_any());
            Ok(())
        };
        if let Some(s) = &r.strokes {
            put("strokes.counters", &[s.current as f64, s.count as f64])?;
            put("strokes.shift", &s.shift)?;
            put("strokes.s1", &s.s1)?;
            put("strokes.s2", &s.s2)?;
            put("strokes.lo", &s.lo)?;
            put("strokes.hi", &s.hi)?;
        }
        if let Some(w) = &r.welch {
            put(
                "welch.counters",
                &[w.buffer_start as f64, w.segments as f64],
            )?;
            put("welch.buffer", &w.buffer)?;
            put("welch.psd_sum", &w.psd_sum)?;
        }
        Ok(out)
    }

    /// The mean PSD per column, shape (columns, frequencies), NaN before the first segment;
    /// None without a spectrum.
    fn psd<'py>(&self, py: Python<'py>) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, u64)>> {
        let r = self.inner.lock().map_err(|_| poisoned())?;
        let Some(w) = &r.welch else {
            return Ok(None);
        };
        let segs = w.segments;
        let mean: Vec<f64> = w
            .psd_sum
            .iter()
            .map(|s| if segs == 0 { f64::NAN } else { s / segs as f64 })
            .collect();
        Ok(Some((array2(py, &mean, w.frequencies())?, segs)))
    }
}

fn counters(
    state: &HashMap<String, PyReadonlyArray1<'_, f64>>,
    name: &str,
) -> PyResult<(f64, f64)> {
    let c = get(state, name)?;
    if c.len() != 2 || c.iter().any(|v| !(v.is_finite() && v.fract() == 0.0)) {
        return Err(input_error(format!(
            "reducer state {name} must hold two whole numbers"
        )));
    }
    Ok((c[0], c[1]))
}

fn get<'a>(
    state: &'a HashMap<String, PyReadonlyArray1<'_, f64>>,
    name: &str,
) -> PyResult<&'a [f64]> {
    match state.get(name) {
        Some(a) => slice1(a, name),
        None => Err(input_error(format!("reducer state lacks {name}"))),
    }
}

fn restore(
    r: &mut CoreReducer,
    state: &HashMap<String, PyReadonlyArray1<'_, f64>>,
) -> PyResult<()> {
    let err = crate::errors::to_pyerr;
    if let Some(s) = r.strokes.as_mut() {
        let (current, count) = counters(state, "strokes.counters")?;
        let v = [
            get(state, "strokes.shift")?,
            get(state, "strokes.s1")?,
            get(state, "strokes.s2")?,
            get(state, "strokes.lo")?,
            get(state, "strokes.hi")?,
        ];
        s.restore(current as i64, count as u64, v).map_err(err)?;
    }
    if let Some(w) = r.welch.as_mut() {
        let (start, segs) = counters(state, "welch.counters")?;
        w.restore(
            get(state, "welch.buffer")?,
            start as u64,
            get(state, "welch.psd_sum")?,
            segs as u64,
        )
        .map_err(err)?;
    }
    Ok(())
}
