//! Time integration of the lip chain: fixed-step RK4 (the fast path) and adaptive
//! Dormand–Prince 5(4) with MATLAB ode45's error control (for parity with the paper).
//!
//! Both write the state at the sample times `t_j = j * stride * dt` (`stride = 1/(dt
//! sample_rate)`, a whole number), from `t = 0` to the last sample time not after `t_end`.
//! RK4 lands on them exactly; dopri5 steps freely and interpolates them with ode45's
//! 4th-order continuous extension (`ntrp45`), hitting only the final time exactly.
//!
//! Outputs go straight into caller-provided buffers ([`simulate_into`] with an [`Output`]:
//! any of `t`, `x`, `v`, the energy balance), written sample by sample, in order, so a binding
//! can hand over the memory of its own arrays and no copy is made afterwards; [`simulate`] is
//! the same run into fresh `Vec`s. A run is refused before it starts when it would take more
//! than [`Options::max_steps`] steps (RK4) or its outputs would not fit in memory
//! ([`crate::alloc`]); dopri5 stops at `max_steps`; both poll an optional [`Cancel`] token
//! between blocks of steps.
//!
//! Optionally the run integrates the energy balance alongside the state: the work done by
//! friction on the lip `W = int sum mu N x' dt`, the energy dissipated by the dampers
//! `D = int sum (c x'^2 + c_c (x'_{i+1} - x'_i)^2) dt` (the same quadrature as the state), and
//! the stored energy `E` at each sample; `E(t) - E(0) = W - D` up to the integration error.
mod dopri5;
mod pages;
pub(crate) mod rk4;
pub(crate) mod rk4_two_layer;
pub mod schedule;

use crate::cancel::Cancel;
use crate::dynamics::body::Body;
use crate::dynamics::chain::{Chain, LipParams};
use crate::dynamics::friction::FrictionLaw;
use crate::dynamics::stability::{rk4_limit, StabilityLimit};
use crate::dynamics::two_layer::TwoLayer;
use crate::error::{check_finite_slice, check_positive, Error, Result};
use crate::kernels::isa::Isa;
pub use schedule::{NormalForce, Schedule};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Classic 4th-order Runge–Kutta with the fixed step `dt` (guarded by the stability
    /// estimate of [`crate::dynamics::stability`]).
    Rk4,
    /// Adaptive Dormand–Prince 5(4) as MATLAB's ode45 (`rtol`, `atol`).
    Dopri5,
}

impl Method {
    /// `"rk4"` or `"dopri5"`.
    pub fn from_name(name: &str) -> Result<Method> {
        match name {
            "rk4" => Ok(Method::Rk4),
            "dopri5" => Ok(Method::Dopri5),
            _ => Err(Error::UnknownName {
                name: "method",
                got: name.to_string(),
                allowed: "rk4, dopri5",
            }),
        }
    }
}

/// Everything that defines a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The lip's per-length mass, stiffness and damping.
    pub lip: LipParams,
    /// Node length ds (m).
    pub node_length: f64,
    /// The friction law `mu(v)`.
    pub friction: FrictionLaw,
    /// Distance of each node from the wiper spindle (m), >= 0; its length is the node count.
    pub radius: Vec<f64>,
    /// The normal force on each node (N).
    pub normal_force: NormalForce,
    /// The wiper angular velocity (rad/s).
    pub omega: Schedule,
    /// Initial displacement and velocity per node (m, m/s).
    pub x0: Vec<f64>,
    /// Initial velocity per node (m/s).
    pub v0: Vec<f64>,
    /// The body that carries the lip (`None`: the lip chain on a fixed body, the paper's
    /// model); with a body, `lip` is the lip tip on its tie to the body.
    pub body: Option<Body>,
    /// Initial body displacement per node (m; empty: at rest), projected on the kept modes.
    pub body_x0: Vec<f64>,
    /// Initial body velocity per node (m/s; empty: at rest), likewise.
    pub body_v0: Vec<f64>,
}

/// How to run it.
#[derive(Debug, Clone)]
pub struct Options {
    /// The integration method.
    pub method: Method,
    /// End time (s), > 0.
    pub t_end: f64,
    /// RK4 step (s); for dopri5 only the sample grid (`1/dt` a multiple of `sample_rate`).
    pub dt: f64,
    /// Output samples per second.
    pub sample_rate: f64,
    /// Node indices to record (`None`: all).
    pub record: Option<Vec<usize>>,
    /// dopri5 tolerances.
    pub rtol: f64,
    /// dopri5 absolute tolerance (m, m/s).
    pub atol: f64,
    /// Integrate and return the energy balance.
    pub energy: bool,
    /// Instruction set for the kernels (`None`: the fastest available); results are
    /// bit-identical across instruction sets.
    pub isa: Option<Isa>,
    /// The most steps a run may take, 1 to 2^53 ([`DEFAULT_MAX_STEPS`] by default): RK4 refuses
    /// a longer run (`t_end / dt` steps) before it starts with [`Error::TooManySteps`];
    /// dopri5 stops with [`Error::StepLimit`] once it has tried this many steps (accepted and
    /// rejected), as a stiff lip at a tight tolerance would otherwise run for a very long time.
    pub max_steps: u64,
    /// Stop early with [`Error::Cancelled`] once this token is raised (polled between blocks of
    /// steps, every few milliseconds).
    pub cancel: Option<Cancel>,
}

/// The default [`Options::max_steps`]: ten million steps (about 25 s of RK4 at 308 nodes, or
/// 1000 s of simulated time at dt = 1e-4 s).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

/// The largest [`Options::max_steps`]: step times `k dt` stay exact below 2^53 steps.
pub const MAX_STEPS_LIMIT: u64 = 1 << 53;

/// What to do when the sample buffers would not fit (the hint of [`Error::TooLarge`]).
pub(crate) const SAMPLES_HINT: &str = "record fewer nodes, lower sample_rate, or use a store";

impl PartialEq for Options {
    /// Every field but the cancellation token (a token is a handle, not a setting).
    fn eq(&self, other: &Options) -> bool {
        self.method == other.method
            && self.t_end == other.t_end
            && self.dt == other.dt
            && self.sample_rate == other.sample_rate
            && self.record == other.record
            && self.rtol == other.rtol
            && self.atol == other.atol
            && self.energy == other.energy
            && self.isa == other.isa
            && self.max_steps == other.max_steps
    }
}

impl Options {
    /// RK4 at `dt`, sampled at `sample_rate`, recording every node, no energy, the default
    /// step cap, no cancellation.
    pub fn rk4(t_end: f64, dt: f64, sample_rate: f64) -> Options {
        Options {
            method: Method::Rk4,
            t_end,
            dt,
            sample_rate,
            record: None,
            rtol: 1e-6,
            atol: 1e-9,
            energy: false,
            isa: None,
            max_steps: DEFAULT_MAX_STEPS,
            cancel: None,
        }
    }
}

/// The energy balance at each sample time (J).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnergyBalance {
    /// Work done by friction on the lip since t = 0.
    pub friction_work: Vec<f64>,
    /// Energy dissipated by the dampers since t = 0.
    pub dissipated: Vec<f64>,
    /// Kinetic + elastic energy.
    pub stored: Vec<f64>,
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Recorded node indices.
    pub record: Vec<usize>,
    /// Displacements, row-major `[t.len(), record.len()]` (m).
    pub x: Vec<f64>,
    /// Velocities, same layout (m/s).
    pub v: Vec<f64>,
    /// The energy balance, when asked for.
    pub energy: Option<EnergyBalance>,
    /// Body displacements at the recorded nodes, same layout as `x` (m; empty without a body).
    pub body_x: Vec<f64>,
    /// Body velocities, same layout (m/s; empty without a body).
    pub body_v: Vec<f64>,
    /// Body modes the run kept (0 without a body).
    pub body_modes: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (dopri5).
    pub rejected: usize,
    /// The instruction set the kernels ran on.
    pub isa: Isa,
}

/// Validated inputs, ready for the integrators.
pub(crate) struct Prepared<'a> {
    pub chain: Chain,
    /// The body, validated (the two-layer model is built when the run starts).
    pub body: Option<&'a Body>,
    pub problem: &'a Problem,
    pub isa: Isa,
    pub dt: f64,
    pub stride: usize,
    /// Number of samples after t = 0 (the run ends at `samples * stride * dt`).
    pub samples: usize,
    pub record: Vec<usize>,
    pub energy: bool,
    pub rtol: f64,
    pub atol: f64,
    pub max_steps: u64,
    pub cancel: Option<&'a Cancel>,
    pub method: Method,
}

impl Prepared<'_> {
    /// Sample time j.
    pub fn sample_time(&self, j: usize) -> f64 {
        (j * self.stride) as f64 * self.dt
    }

    /// Output rows: the samples after t = 0 and t = 0 itself.
    pub fn rows(&self) -> usize {
        self.samples + 1
    }
}

/// Caller-provided output buffers of [`simulate_into`], each optional: `t` (one value per
/// sample), `x` and `v` (row-major `[samples, recorded nodes]`), the energy balance (with
/// [`Options::energy`]). Their lengths must be exactly those of [`output_layout`]; every entry
/// is overwritten, in order, so the buffers need no initialisation beyond what the type
/// demands (fresh pages are touched once, sequentially). Big buffers (4 MiB and more) are
/// advised to transparent huge pages on Linux, and their rows written with streaming stores
/// once they outgrow the caches (8 MiB), so that recording every node at every step stays
/// within a small factor of the unrecorded run.
#[derive(Debug, Default)]
pub struct Output<'a> {
    /// Sample times (s), `samples` values.
    pub t: Option<&'a mut [f64]>,
    /// Displacements (m), `samples * record.len()` values, row-major.
    pub x: Option<&'a mut [f64]>,
    /// Velocities (m/s), same layout.
    pub v: Option<&'a mut [f64]>,
    /// The energy balance (J), `samples` values each.
    pub energy: Option<EnergyOutput<'a>>,
    /// Body displacements at the recorded nodes (m), the layout of `x` (runs with a body).
    pub body_x: Option<&'a mut [f64]>,
    /// Body velocities (m/s), likewise.
    pub body_v: Option<&'a mut [f64]>,
}

/// Caller-provided buffers for the energy balance, `samples` values each (J).
#[derive(Debug)]
pub struct EnergyOutput<'a> {
    /// Work done by friction on the lip since t = 0.
    pub friction_work: &'a mut [f64],
    /// Energy dissipated by the dampers since t = 0.
    pub dissipated: &'a mut [f64],
    /// Kinetic + elastic energy.
    pub stored: &'a mut [f64],
}

/// The shape of a run's outputs, for sizing [`Output`] buffers.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputLayout {
    /// Sample rows, t = 0 included.
    pub samples: usize,
    /// Recorded node indices (the columns of `x` and `v`).
    pub record: Vec<usize>,
}

/// What a run did (the outputs are in the caller's buffers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunStats {
    /// Sample rows written (t = 0 included).
    pub samples: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (dopri5).
    pub rejected: usize,
    /// The instruction set the kernels ran on.
    pub isa: Isa,
    /// Body modes the run kept (0 without a body).
    pub body_modes: usize,
}

/// One output buffer: the caller's slice (written in place) or a `Vec` reserved for the whole
/// run (appended to: sequential writes into untouched memory, nothing zeroed first).
pub(crate) enum Buf<'a> {
    Slice(&'a mut [f64]),
    Grow(&'a mut Vec<f64>),
}

impl Buf<'_> {
    /// Write row `r`: the recorded nodes' values of `state` (every node, in order, when
    /// `all_nodes`: a straight copy, with streaming stores when `stream`).
    #[inline]
    fn put_row(
        &mut self,
        r: usize,
        state: &[f64],
        record: &[usize],
        all_nodes: bool,
        stream: bool,
    ) {
        let cols = record.len();
        match self {
            Buf::Slice(b) => {
                if let Some(row) = b.get_mut(r * cols..(r + 1) * cols) {
                    if all_nodes && stream {
                        crate::kernels::stream::copy(row, &state[..cols]);
                    } else if all_nodes {
                        row.copy_from_slice(&state[..cols]);
                    } else {
                        for (o, &i) in row.iter_mut().zip(record) {
                            *o = state[i];
                        }
                    }
                }
            }
            // Within the reserved capacity: no reallocation.
            Buf::Grow(v) => {
                if all_nodes && stream && v.spare_capacity_mut().len() >= cols {
                    let start = v.len();
                    crate::kernels::stream::copy_uninit(
                        &mut v.spare_capacity_mut()[..cols],
                        &state[..cols],
                    );
                    // SAFETY: copy_uninit initialised the `cols` slots after `start`.
                    unsafe { v.set_len(start + cols) };
                } else if all_nodes {
                    v.extend_from_slice(&state[..cols]);
                } else {
                    v.extend(record.iter().map(|&i| state[i]));
                }
            }
        }
    }

    /// Write the value of row `r`.
    #[inline]
    fn put(&mut self, r: usize, value: f64) {
        match self {
            Buf::Slice(b) => {
                if let Some(slot) = b.get_mut(r) {
                    *slot = value;
                }
            }
            Buf::Grow(v) => v.push(value),
        }
    }
}

/// The output buffers of a run, filled one sample row at a time.
pub(crate) struct Sink<'a> {
    t: Option<Buf<'a>>,
    x: Option<Buf<'a>>,
    v: Option<Buf<'a>>,
    /// Body displacement and velocity (two-layer runs).
    body: [Option<Buf<'a>>; 2],
    /// The recorded nodes' body values of the row being written.
    body_row: [Vec<f64>; 2],
    /// Friction work, dissipation, stored energy.
    energy: Option<[Buf<'a>; 3]>,
    record: &'a [usize],
    /// The record is every node in order (rows are then straight copies).
    all_nodes: bool,
    /// The samples far outgrow the caches: copy rows with streaming stores.
    stream: bool,
    row: usize,
}

/// Check that an output buffer holds exactly `expected` values.
fn check_output(name: &'static str, buf: &Option<&mut [f64]>, expected: usize) -> Result<()> {
    match buf {
        Some(b) if b.len() != expected => Err(Error::LengthMismatch {
            name,
            got: b.len(),
            expected,
        }),
        _ => Ok(()),
    }
}

impl<'a> Sink<'a> {
    /// The caller's buffers, their lengths checked against the run's layout.
    fn new(p: &'a Prepared<'a>, out: Output<'a>) -> Result<Sink<'a>> {
        let rows = p.rows();
        let cols = p.record.len();
        let cells = rows.checked_mul(cols).ok_or(Error::TooLarge {
            what: "x and v samples",
            bytes: rows as f64 * cols as f64 * 8.0,
            limit: crate::alloc::limit() as f64,
            hint: SAMPLES_HINT,
        })?;
        check_output("t output", &out.t, rows)?;
        check_output("x output", &out.x, cells)?;
        check_output("v output", &out.v, cells)?;
        check_output("body_x output", &out.body_x, cells)?;
        check_output("body_v output", &out.body_v, cells)?;
        if p.body.is_none() && (out.body_x.is_some() || out.body_v.is_some()) {
            return Err(Error::InvalidParameter {
                name: "body output",
                value: 1.0,
                allowed: "only for a run with a body",
            });
        }
        if let Some(e) = &out.energy {
            if !p.energy {
                return Err(Error::InvalidParameter {
                    name: "energy output",
                    value: 1.0,
                    allowed: "only with options.energy = true",
                });
            }
            for (name, b) in [
                ("friction_work output", &e.friction_work),
                ("dissipated output", &e.dissipated),
                ("stored output", &e.stored),
            ] {
                if b.len() != rows {
                    return Err(Error::LengthMismatch {
                        name,
                        got: b.len(),
                        expected: rows,
                    });
                }
            }
        }
        let mut out = out;
        for b in [
            out.x.as_deref_mut(),
            out.v.as_deref_mut(),
            out.body_x.as_deref_mut(),
            out.body_v.as_deref_mut(),
        ]
        .into_iter()
        .flatten()
        {
            pages::advise_huge_pages(b);
        }
        let mut sink = Sink::from_bufs(
            p,
            out.t.map(Buf::Slice),
            out.x.map(Buf::Slice),
            out.v.map(Buf::Slice),
            out.energy.map(|e| {
                [
                    Buf::Slice(e.friction_work),
                    Buf::Slice(e.dissipated),
                    Buf::Slice(e.stored),
                ]
            }),
        );
        sink.body = [out.body_x.map(Buf::Slice), out.body_v.map(Buf::Slice)];
        Ok(sink)
    }

    fn from_bufs(
        p: &'a Prepared<'a>,
        t: Option<Buf<'a>>,
        x: Option<Buf<'a>>,
        v: Option<Buf<'a>>,
        energy: Option<[Buf<'a>; 3]>,
    ) -> Sink<'a> {
        let n = p.problem.radius.len();
        let cols = p.record.len();
        let all_nodes = cols == n && p.record.iter().enumerate().all(|(c, &i)| c == i);
        let bytes = p.rows() as f64 * cols as f64 * 8.0;
        Sink {
            t,
            x,
            v,
            body: [None, None],
            body_row: [vec![0.0; cols], vec![0.0; cols]],
            energy,
            record: &p.record,
            all_nodes,
            stream: bytes >= STREAM_BYTES && cols >= 16,
            row: 0,
        }
    }

    /// Record the state of the nodes (`x`, `v`: n values each) at time `t` (`work`,
    /// `dissipated` in J) in the next row.
    pub fn push(&mut self, chain: &Chain, t: f64, x: &[f64], v: &[f64], work: f64, diss: f64) {
        let stored = if self.energy.is_some() {
            chain.stored_energy(x, v)
        } else {
            0.0
        };
        self.push_lip(t, x, v, (work, diss, stored));
    }

    /// The time, the lip's rows and the energy of the next row.
    fn push_lip(&mut self, t: f64, x: &[f64], v: &[f64], (work, diss, stored): (f64, f64, f64)) {
        let r = self.row;
        self.row += 1;
        if let Some(b) = self.t.as_mut() {
            b.put(r, t);
        }
        for (buf, state) in [(self.x.as_mut(), x), (self.v.as_mut(), v)] {
            if let Some(buf) = buf {
                buf.put_row(r, state, self.record, self.all_nodes, self.stream);
            }
        }
        if let Some([w, d, s]) = self.energy.as_mut() {
            w.put(r, work);
            d.put(r, diss);
            s.put(r, stored);
        }
    }

    /// Record a two-layer state at time `t` (`work`, `dissipated` in J): the lip's rows, the
    /// body's at the recorded nodes (`Phi q`, `Phi q'`), the stored energy of both layers.
    pub(crate) fn push_two_layer(
        &mut self,
        tl: &TwoLayer,
        t: f64,
        state: &rk4_two_layer::State,
        (work, diss): (f64, f64),
    ) {
        let n = tl.model.n;
        let (x, v) = (state.x.nodes(n), state.v.nodes(n));
        self.push_two_layer_at(tl, t, [x, v], [&state.q, &state.p], (work, diss));
    }

    /// As [`Sink::push_two_layer`] from the lip's node values and the body's modal ones.
    pub(crate) fn push_two_layer_at(
        &mut self,
        tl: &TwoLayer,
        t: f64,
        [x, v]: [&[f64]; 2],
        [q, p]: [&[f64]; 2],
        (work, diss): (f64, f64),
    ) {
        let r = self.row;
        for (k, modal) in [q, p].into_iter().enumerate() {
            if let Some(buf) = self.body[k].as_mut() {
                tl.body.nodal_at(modal, self.record, &mut self.body_row[k]);
                // The row holds the recorded nodes in order: a straight copy.
                buf.put_row(r, &self.body_row[k], self.record, true, self.stream);
            }
        }
        let stored = if self.energy.is_some() {
            tl.stored_energy(x, v, q, p)
        } else {
            0.0
        };
        self.push_lip(t, x, v, (work, diss, stored));
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.row
    }
}

impl Drop for Sink<'_> {
    /// The streaming stores are ordered before the buffers are handed back.
    fn drop(&mut self) {
        if self.stream {
            crate::kernels::stream::fence();
        }
    }
}

/// Outputs at least this big (bytes per array) are written with streaming stores.
const STREAM_BYTES: f64 = 8.0 * 1024.0 * 1024.0;

/// Steps between polls of the cancellation token for a chain of `n` nodes: about 2^20
/// node-steps (a few milliseconds of RK4), at least 1, at most 4096 steps.
pub(crate) fn poll_block(n: usize) -> usize {
    ((1usize << 20) / n.max(1)).clamp(1, 4096)
}

/// The lowest-index node whose displacement (else velocity) is not finite, as an error at
/// time `t` (the end of the step that produced it).
pub(crate) fn non_finite_error(t: f64, x: &[f64], v: &[f64]) -> Error {
    for (quantity, arr) in [("x", x), ("v", v)] {
        if let Some(node) = arr.iter().position(|a| !a.is_finite()) {
            return Error::NonFinite {
                t,
                node,
                quantity,
                value: arr[node],
            };
        }
    }
    Error::NonFinite {
        t,
        node: 0,
        quantity: "x",
        value: f64::NAN,
    }
}

/// The chain for nodes at `radius` (m from the spindle, finite, >= 0, at least one node).
pub(crate) fn chain_on_radius(lip: &LipParams, radius: &[f64], node_length: f64) -> Result<Chain> {
    let n = radius.len();
    if n == 0 {
        return Err(Error::LengthMismatch {
            name: "radius",
            got: 0,
            expected: 1,
        });
    }
    let chain = Chain::new(lip, n, node_length)?;
    check_finite_slice("radius", radius, n)?;
    if let Some(&bad) = radius.iter().find(|&&r| r < 0.0) {
        return Err(Error::InvalidParameter {
            name: "radius",
            value: bad,
            allowed: "values >= 0 (distance from the wiper spindle)",
        });
    }
    Ok(chain)
}

/// Steps of `dt` per output sample, which must be a whole number (returned as a float).
pub(crate) fn steps_per_sample(dt: f64, sample_rate: f64) -> Result<f64> {
    check_positive("dt", dt)?;
    check_positive("sample_rate", sample_rate)?;
    let per_sample = 1.0 / (dt * sample_rate);
    let stride = per_sample.round();
    if !(stride >= 1.0 && (per_sample - stride).abs() <= 1e-9 * stride) {
        return Err(Error::SampleRateMismatch {
            dt,
            sample_rate,
            steps_per_sample: per_sample,
        });
    }
    Ok(stride)
}

/// The recorded node indices (`None`: all `n`), each checked to be below `n`.
pub(crate) fn record_nodes(record: &Option<Vec<usize>>, n: usize) -> Result<Vec<usize>> {
    match record {
        None => Ok((0..n).collect()),
        Some(rec) => {
            if let Some((position, &index)) = rec.iter().enumerate().find(|(_, &i)| i >= n) {
                return Err(Error::IndexOutOfRange {
                    name: "record",
                    position,
                    index,
                    len: n,
                });
            }
            Ok(rec.clone())
        }
    }
}

/// Refuse an RK4 step beyond the stability estimate `limit`, naming the largest stable one.
pub(crate) fn check_rk4_step(dt: f64, limit: &StabilityLimit) -> Result<()> {
    if dt > limit.dt_max {
        return Err(Error::StepBeyondStability {
            dt,
            dt_max: limit.dt_max,
            omega_max: limit.omega_max,
            rate: limit.rate,
        });
    }
    Ok(())
}

/// Validate `problem` and `options` and derive the step grid.
fn prepare<'a>(problem: &'a Problem, options: &'a Options) -> Result<Prepared<'a>> {
    let chain = chain_on_radius(&problem.lip, &problem.radius, problem.node_length)?;
    let n = problem.radius.len();
    problem.normal_force.validate(n)?;
    problem.omega.validate()?;
    check_finite_slice("x0", &problem.x0, n)?;
    check_finite_slice("v0", &problem.v0, n)?;
    check_body(problem, n)?;
    check_positive("t_end", options.t_end)?;
    let stride = steps_per_sample(options.dt, options.sample_rate)?;
    let samples_f = (options.t_end * options.sample_rate * (1.0 + 1e-12)).floor();
    if samples_f < 1.0 {
        return Err(Error::InvalidParameter {
            name: "t_end",
            value: options.t_end,
            allowed: "at least one sample interval (1/sample_rate)",
        });
    }
    if !(1..=MAX_STEPS_LIMIT).contains(&options.max_steps) {
        return Err(Error::InvalidParameter {
            name: "max_steps",
            value: options.max_steps as f64,
            allowed: "1 to 2^53",
        });
    }
    let grid_steps = samples_f * stride;
    if grid_steps > MAX_STEPS_LIMIT as f64 {
        return Err(Error::InvalidParameter {
            name: "t_end",
            value: options.t_end,
            allowed: "at most 2^53 time steps of dt (t_end / dt), so that step times stay exact",
        });
    }
    if options.method == Method::Rk4 && grid_steps > options.max_steps as f64 {
        return Err(Error::TooManySteps {
            what: "simulate (rk4)",
            steps: grid_steps,
            max_steps: options.max_steps,
        });
    }
    let record = record_nodes(&options.record, n)?;
    let (rtol, atol) = (options.rtol, options.atol);
    if options.method == Method::Dopri5 {
        let min_rtol = 100.0 * f64::EPSILON;
        if !(rtol.is_finite() && (min_rtol..1.0).contains(&rtol)) {
            return Err(Error::InvalidParameter {
                name: "rtol",
                value: rtol,
                allowed: "in [2.2e-14 (100 eps), 1)",
            });
        }
        check_positive("atol", atol)?;
    }
    Ok(Prepared {
        chain,
        body: problem.body.as_ref(),
        problem,
        isa: Isa::resolve(options.isa),
        dt: options.dt,
        stride: stride as usize,
        samples: samples_f as usize,
        record,
        energy: options.energy,
        rtol,
        atol,
        max_steps: options.max_steps,
        cancel: options.cancel.as_ref(),
        method: options.method,
    })
}

/// Check a problem's body and the body's initial state (empty or one finite value per node).
fn check_body(problem: &Problem, n: usize) -> Result<()> {
    let Some(body) = &problem.body else {
        if !(problem.body_x0.is_empty() && problem.body_v0.is_empty()) {
            return Err(Error::InvalidParameter {
                name: "body_x0",
                value: problem.body_x0.len() as f64,
                allowed: "empty without a body",
            });
        }
        return Ok(());
    };
    body.validate(n, problem.node_length)?;
    for (name, state) in [("body_x0", &problem.body_x0), ("body_v0", &problem.body_v0)] {
        if !state.is_empty() {
            check_finite_slice(name, state, n)?;
        }
    }
    Ok(())
}

/// The two-layer model of a problem with a body.
pub(crate) fn two_layer(problem: &Problem, body: &Body) -> Result<TwoLayer> {
    TwoLayer::new(&problem.lip, body, &problem.radius, problem.node_length)
}

/// The RK4 stability estimate for a problem (see [`crate::dynamics::stability`]; with a
/// body, [`TwoLayer::rk4_limit`]).
pub fn stability_limit(problem: &Problem) -> Result<StabilityLimit> {
    let n = problem.radius.len().max(1);
    let chain = Chain::new(&problem.lip, n, problem.node_length)?;
    problem.normal_force.validate(problem.radius.len())?;
    if let Some(body) = &problem.body {
        let tl = two_layer(problem, body)?;
        let n_max = problem.normal_force.max_per_node(problem.radius.len());
        return Ok(tl.rk4_limit(&problem.friction, &n_max));
    }
    Ok(rk4_limit(
        &chain,
        &problem.friction,
        problem.normal_force.max(),
    ))
}

/// The shape of the outputs of `simulate(problem, options)` (validating both): the sample
/// rows and the recorded nodes, to size [`Output`] buffers for [`simulate_into`].
pub fn output_layout(problem: &Problem, options: &Options) -> Result<OutputLayout> {
    let p = prepare(problem, options)?;
    Ok(OutputLayout {
        samples: p.rows(),
        record: p.record,
    })
}

/// Run the simulation, writing the samples straight into the caller's buffers (see
/// [`Output`]; a buffer left `None` is not recorded). The buffers must have the lengths of
/// [`output_layout`].
pub fn simulate_into(problem: &Problem, options: &Options, out: Output<'_>) -> Result<RunStats> {
    let p = prepare(problem, options)?;
    run_prepared(&p, out)
}

fn run_prepared(p: &Prepared<'_>, out: Output<'_>) -> Result<RunStats> {
    let mut sink = Sink::new(p, out)?;
    run_sink(p, &mut sink)
}

fn run_sink(p: &Prepared<'_>, sink: &mut Sink<'_>) -> Result<RunStats> {
    if let Some(body) = p.body {
        return run_two_layer(p, body, sink);
    }
    let (steps, rejected) = match p.method {
        Method::Rk4 => {
            let limit = rk4_limit(&p.chain, &p.problem.friction, p.problem.normal_force.max());
            check_rk4_step(p.dt, &limit)?;
            (rk4::run(p, sink)?, 0)
        }
        Method::Dopri5 => dopri5::run(p, sink)?,
    };
    Ok(RunStats {
        samples: sink.rows(),
        steps,
        rejected,
        isa: p.isa,
        body_modes: 0,
    })
}

fn run_two_layer(p: &Prepared<'_>, body: &Body, sink: &mut Sink<'_>) -> Result<RunStats> {
    let tl = two_layer(p.problem, body)?;
    let (steps, rejected) = match p.method {
        Method::Rk4 => {
            let n_max = p.problem.normal_force.max_per_node(tl.model.n);
            check_rk4_step(p.dt, &tl.rk4_limit(&p.problem.friction, &n_max))?;
            (rk4_two_layer::run(p, &tl, sink)?, 0)
        }
        Method::Dopri5 => dopri5::run_two_layer(p, &tl, sink)?,
    };
    Ok(RunStats {
        samples: sink.rows(),
        steps,
        rejected,
        isa: p.isa,
        body_modes: tl.modes(),
    })
}

/// Check that `rows` samples of `cols` recorded values in `arrays` arrays (plus `per_row`
/// scalars per sample) fit in memory (`what` names them).
pub(crate) fn check_samples(
    what: &'static str,
    rows: usize,
    cols: usize,
    arrays: usize,
    per_row: usize,
) -> Result<()> {
    let values = rows as f64 * (cols as f64 * arrays as f64 + per_row as f64);
    let bytes = values * std::mem::size_of::<f64>() as f64;
    if bytes > crate::alloc::limit() as f64 || values > usize::MAX as f64 / 16.0 {
        return Err(Error::TooLarge {
            what,
            bytes,
            limit: crate::alloc::limit() as f64,
            hint: SAMPLES_HINT,
        });
    }
    crate::alloc::check(
        what,
        values as usize,
        std::mem::size_of::<f64>(),
        SAMPLES_HINT,
    )
}

/// Run the simulation into fresh `Vec`s (a thin wrapper of [`simulate_into`]); the sample
/// buffers are checked against the memory limit first ([`Error::TooLarge`]).
pub fn simulate(problem: &Problem, options: &Options) -> Result<Trajectory> {
    let p = prepare(problem, options)?;
    let rows = p.rows();
    let cols = p.record.len();
    let scalars = 1 + if p.energy { 3 } else { 0 };
    check_samples("trajectory samples (t, x, v)", rows, cols, 2, scalars)?;
    // Reserved, not zeroed: the run appends each sample row, so every page is written once.
    let reserve = |len: usize| -> Result<Vec<f64>> {
        let mut v = Vec::new();
        v.try_reserve_exact(len).map_err(|_| Error::TooLarge {
            what: "trajectory samples (t, x, v)",
            bytes: len as f64 * 8.0,
            limit: crate::alloc::limit() as f64,
            hint: SAMPLES_HINT,
        })?;
        Ok(v)
    };
    let mut t = reserve(rows)?;
    let mut x = reserve(rows * cols)?;
    let mut v = reserve(rows * cols)?;
    pages::advise_huge_pages_reserved(&mut x);
    pages::advise_huge_pages_reserved(&mut v);
    let mut e = if p.energy {
        Some([reserve(rows)?, reserve(rows)?, reserve(rows)?])
    } else {
        None
    };
    let body_cells = if p.body.is_some() { rows * cols } else { 0 };
    check_samples("body samples (x, v)", body_cells, 1, 2, 0)?;
    let (mut body_x, mut body_v) = (reserve(body_cells)?, reserve(body_cells)?);
    let stats = {
        let mut sink = Sink::from_bufs(
            &p,
            Some(Buf::Grow(&mut t)),
            Some(Buf::Grow(&mut x)),
            Some(Buf::Grow(&mut v)),
            e.as_mut()
                .map(|[w, d, s]| [Buf::Grow(w), Buf::Grow(d), Buf::Grow(s)]),
        );
        if p.body.is_some() {
            sink.body = [Some(Buf::Grow(&mut body_x)), Some(Buf::Grow(&mut body_v))];
        }
        run_sink(&p, &mut sink)?
    };
    let energy = e.map(|[friction_work, dissipated, stored]| EnergyBalance {
        friction_work,
        dissipated,
        stored,
    });
    Ok(Trajectory {
        t,
        record: p.record,
        x,
        v,
        energy,
        body_x,
        body_v,
        body_modes: stats.body_modes,
        steps: stats.steps,
        rejected: stats.rejected,
        isa: stats.isa,
    })
}
