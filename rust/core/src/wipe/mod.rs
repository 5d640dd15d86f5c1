//! Whole wipe cycles (physics notes §4): the wipe motion `theta(t)`, `omega(t)` with
//! reversals at both ends of the arc, the contact forces over the arc `N_i(theta)` (static
//! solutions at grid angles, linear in `theta` between them) and the RK4 integration of the
//! lip through them, one chunk of time at a time from a given state: the paper's chain on a
//! fixed body, or with a [`Body`] the blade in motion (the lip tip on the body, the body in
//! its kept modes, [`crate::dynamics::two_layer`]).
//!
//! The friction direction follows the wipe: the conveyor speed is `V_i = omega(t) r_i`, so it
//! changes sign at each reversal, and the odd friction law flips with it.
//!
//! Chunks do not change the numerics. Step `k` always runs from `t_k = k dt` (`k` counted from
//! the start of the run, not of the chunk) with `omega` and the forces evaluated at `t_k`,
//! `t_k + dt/2` and `t_{k+1}`, exactly as one long run evaluates them, and it is the same
//! fused RK4 step as [`crate::dynamics::integrate::simulate`]'s (the chain's, or the
//! two-layer one with the forces scaled per node by the lip masses `m_l w_i`). So a run cut
//! into chunks, or stopped and resumed from a saved [`WipeState`] (the body's modal
//! coordinates included), is bit-identical to an uninterrupted one.
use std::f64::consts::PI;

use crate::cancel::Cancel;
use crate::dynamics::body::Body;
use crate::dynamics::chain::{Chain, LipParams};
use crate::dynamics::friction::FrictionLaw;
use crate::dynamics::integrate::schedule::check_times;
use crate::dynamics::integrate::{
    chain_on_radius, check_rk4_step, check_samples, record_nodes, steps_per_sample,
};
use crate::dynamics::stability::{rk4_limit, StabilityLimit};
use crate::dynamics::two_layer::TwoLayer;
use crate::error::{check_finite_slice, check_positive, Error, Result};
use crate::kernels::isa::Isa;

/// Relative tolerance on a motion table's last time against the period.
const PERIOD_RTOL: f64 = 1e-9;
/// Largest step index: `k dt` stays exact in f64 below 2^53.
const MAX_STEPS: u64 = 1 << 53;

/// The wipe angle as a function of time, periodic with `period`; `theta(0) = start` (the inner
/// reversal, at rest).
#[derive(Debug, Clone, PartialEq)]
pub enum WipeMotion {
    /// `theta = start + arc (1 - cos(2 pi t / period)) / 2`.
    Sinusoidal {
        /// Angle of the inner reversal (rad).
        start: f64,
        /// Wipe arc (rad).
        arc: f64,
        /// Period of one cycle (s).
        period: f64,
    },
    /// A cubic Hermite curve through `(times[j], start + theta[j])` with slopes `slopes[j]`
    /// (rad/s) over one cycle: `times` strictly increasing from 0 to `period`.
    Table {
        /// Angle of the inner reversal (rad).
        start: f64,
        /// Wipe arc (rad).
        arc: f64,
        /// Period of one cycle (s).
        period: f64,
        /// Table times over one cycle (s).
        times: Vec<f64>,
        /// Angle above `start` at each time (rad).
        theta: Vec<f64>,
        /// Angular velocity at each time (rad/s).
        slopes: Vec<f64>,
    },
}

fn check_arc(start: f64, arc: f64, period: f64) -> Result<()> {
    check_finite_slice("start", std::slice::from_ref(&start), 1)?;
    if !(arc.is_finite() && arc > 0.0 && arc < 2.0 * PI) {
        return Err(Error::InvalidParameter {
            name: "arc",
            value: arc,
            allowed: "in (0, 2 pi) rad",
        });
    }
    check_positive("period", period)?;
    Ok(())
}

impl WipeMotion {
    /// Check the parameters (arc in (0, 2 pi), period > 0; a table's shape and times).
    pub fn validate(&self) -> Result<()> {
        match self {
            WipeMotion::Sinusoidal { start, arc, period } => check_arc(*start, *arc, *period),
            WipeMotion::Table {
                start,
                arc,
                period,
                times,
                theta,
                slopes,
            } => {
                check_arc(*start, *arc, *period)?;
                check_times("motion times", times)?;
                if times.len() < 2 {
                    return Err(Error::LengthMismatch {
                        name: "motion times",
                        got: times.len(),
                        expected: 2,
                    });
                }
                check_finite_slice("motion theta", theta, times.len())?;
                check_finite_slice("motion slopes", slopes, times.len())?;
                if times[0] != 0.0 {
                    return Err(Error::InvalidParameter {
                        name: "motion times[0]",
                        value: times[0],
                        allowed: "0 (the table covers one cycle from t = 0)",
                    });
                }
                let last = times[times.len() - 1];
                if (last - period).abs() > PERIOD_RTOL * period {
                    return Err(Error::InvalidParameter {
                        name: "motion times[-1]",
                        value: last,
                        allowed: "the period (the table covers one cycle)",
                    });
                }
                Ok(())
            }
        }
    }

    /// The period (s).
    pub fn period(&self) -> f64 {
        match self {
            WipeMotion::Sinusoidal { period, .. } | WipeMotion::Table { period, .. } => *period,
        }
    }

    /// `(theta, omega)` at time `t` (rad, rad/s).
    pub fn at(&self, t: f64) -> (f64, f64) {
        match self {
            WipeMotion::Sinusoidal { start, arc, period } => {
                let w = 2.0 * PI / period;
                let a = w * t.rem_euclid(*period);
                let (s, c) = a.sin_cos();
                (start + 0.5 * arc * (1.0 - c), 0.5 * arc * w * s)
            }
            WipeMotion::Table {
                start,
                period,
                times,
                theta,
                slopes,
                ..
            } => {
                let tau = t.rem_euclid(*period);
                let last = times.len() - 1;
                let j = times.partition_point(|&s| s <= tau).clamp(1, last);
                let k = j - 1;
                let h = times[j] - times[k];
                let u = ((tau - times[k]) / h).clamp(0.0, 1.0);
                let (y0, y1) = (theta[k], theta[j]);
                let (m0, m1) = (slopes[k] * h, slopes[j] * h);
                let (u2, u3) = (u * u, u * u * u);
                let value = (2.0 * u3 - 3.0 * u2 + 1.0) * y0
                    + (u3 - 2.0 * u2 + u) * m0
                    + (-2.0 * u3 + 3.0 * u2) * y1
                    + (u3 - u2) * m1;
                let deriv = ((6.0 * u2 - 6.0 * u) * y0
                    + (3.0 * u2 - 4.0 * u + 1.0) * m0
                    + (-6.0 * u2 + 6.0 * u) * y1
                    + (3.0 * u2 - 2.0 * u) * m1)
                    / h;
                (start + value, deriv)
            }
        }
    }
}

/// Contact forces at grid wipe angles: `forces` row-major `[angles.len(), n]` (N), linear in
/// `theta` between the angles and held at the first / last row outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcForces {
    /// Grid wipe angles (rad), strictly increasing.
    pub angles: Vec<f64>,
    /// Normal force per angle and node, row-major (N).
    pub forces: Vec<f64>,
}

impl ArcForces {
    /// Check for `n` nodes: angles finite and strictly increasing, forces finite, >= 0.
    pub fn validate(&self, n: usize) -> Result<()> {
        check_times("arc angles", &self.angles)?;
        check_finite_slice("arc forces", &self.forces, self.angles.len() * n)?;
        if let Some(&bad) = self.forces.iter().find(|&&f| f < 0.0) {
            return Err(Error::InvalidParameter {
                name: "arc forces",
                value: bad,
                allowed: "values >= 0",
            });
        }
        Ok(())
    }

    /// The largest force.
    pub fn max(&self) -> f64 {
        self.forces.iter().copied().fold(0.0, f64::max)
    }

    /// The largest force on each of `n` nodes over the arc's angles (N).
    pub fn max_per_node(&self, n: usize) -> Vec<f64> {
        let mut m = vec![0.0_f64; n];
        for row in self.forces.chunks_exact(n.max(1)) {
            for (m, &f) in m.iter_mut().zip(row) {
                *m = m.max(f);
            }
        }
        m
    }

    /// The grid interval of `theta` and the weight in it: `(k, w)` with
    /// `N = N_k + w (N_{k+1} - N_k)`; `w = 0` at and beyond the ends.
    fn locate(&self, theta: f64) -> (usize, f64) {
        let a = &self.angles;
        let last = a.len() - 1;
        if last == 0 || theta <= a[0] {
            (0, 0.0)
        } else if theta >= a[last] {
            (last, 0.0)
        } else {
            let j = a.partition_point(|&s| s <= theta);
            (j - 1, (theta - a[j - 1]) / (a[j] - a[j - 1]))
        }
    }

    /// Write `scale * N_i(theta)` into `out` (length n).
    pub fn eval_into(&self, theta: f64, scale: f64, out: &mut [f64]) {
        let n = out.len();
        let (k, w) = self.locate(theta);
        let row0 = &self.forces[k * n..(k + 1) * n];
        if w == 0.0 {
            for (o, &f0) in out.iter_mut().zip(row0) {
                *o = scale * f0;
            }
        } else {
            let row1 = &self.forces[(k + 1) * n..(k + 2) * n];
            for ((o, &f0), &f1) in out.iter_mut().zip(row0).zip(row1) {
                *o = scale * (f0 + w * (f1 - f0));
            }
        }
    }

    /// Write `scale[i] * N_i(theta)` into `out` (length n): the force per unit mass of nodes
    /// of different masses (the two-layer lip's `m_l w_i`), by the very expressions of
    /// [`crate::NormalForce`]'s per-node evaluation.
    pub fn eval_per_node(&self, theta: f64, scale: &[f64], out: &mut [f64]) {
        let n = out.len();
        let (k, w) = self.locate(theta);
        let row0 = &self.forces[k * n..(k + 1) * n];
        if w == 0.0 {
            for ((o, &f0), &s) in out.iter_mut().zip(row0).zip(scale) {
                *o = s * f0;
            }
        } else {
            let row1 = &self.forces[(k + 1) * n..(k + 2) * n];
            for (((o, &f0), &f1), &s) in out.iter_mut().zip(row0).zip(row1).zip(scale) {
                *o = s * (f0 + w * (f1 - f0));
            }
        }
    }
}

/// Everything that defines a wipe run.
#[derive(Debug, Clone, PartialEq)]
pub struct WipeProblem {
    /// The lip's per-length mass, stiffness and damping.
    pub lip: LipParams,
    /// Node length ds (m).
    pub node_length: f64,
    /// The friction law.
    pub friction: FrictionLaw,
    /// Distance of each node from the spindle (m), >= 0; its length is the node count.
    pub radius: Vec<f64>,
    /// The wipe angle over time.
    pub motion: WipeMotion,
    /// The contact forces over the arc.
    pub forces: ArcForces,
    /// The body that carries the lip (`None`: the paper's chain on a fixed body); with a
    /// body, `lip` is the lip tip on its tie to the body.
    pub body: Option<Body>,
}

/// How to step and sample it.
#[derive(Debug, Clone, PartialEq)]
pub struct WipeOptions {
    /// RK4 step (s).
    pub dt: f64,
    /// Output samples per second (`1/(dt sample_rate)` a whole number).
    pub sample_rate: f64,
    /// Node indices to record (`None`: all).
    pub record: Option<Vec<usize>>,
    /// Instruction set (`None`: the fastest available); results are identical on every one.
    pub isa: Option<Isa>,
}

/// The exact state of a run between chunks: the number of steps taken and the state then.
#[derive(Debug, Clone, PartialEq)]
pub struct WipeState {
    /// Steps taken since t = 0.
    pub step: u64,
    /// Displacement per node (m); with a body, of the lip tip.
    pub x: Vec<f64>,
    /// Velocity per node (m/s).
    pub v: Vec<f64>,
    /// The body's modal coordinates, one per kept mode (empty without a body): the exact
    /// state, which node values (`Phi q`) would not restore bit for bit.
    pub q: Vec<f64>,
    /// The body's modal velocities, likewise.
    pub p: Vec<f64>,
}

impl WipeState {
    /// The chain of `n` nodes at rest at `t = 0` (no body; for a run with one,
    /// [`WipeIntegrator::at_rest`]).
    pub fn at_rest(n: usize) -> WipeState {
        WipeState {
            step: 0,
            x: vec![0.0; n],
            v: vec![0.0; n],
            q: Vec::new(),
            p: Vec::new(),
        }
    }
}

/// The samples of one chunk (after its start; the start's own sample belongs to the chunk
/// before): `x`, `v` (and with a body `body_x`, `body_v`) row-major `[t.len(), record.len()]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WipeChunk {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Wipe angle at each sample (rad).
    pub theta: Vec<f64>,
    /// Angular velocity at each sample (rad/s).
    pub omega: Vec<f64>,
    /// Displacements, row-major `[t.len(), record.len()]` (m).
    pub x: Vec<f64>,
    /// Velocities, same layout (m/s).
    pub v: Vec<f64>,
    /// Body displacements at the recorded nodes, same layout (m; empty without a body).
    pub body_x: Vec<f64>,
    /// Body velocities, same layout (m/s; empty without a body).
    pub body_v: Vec<f64>,
}

/// A validated wipe problem, ready to advance states chunk by chunk.
#[derive(Debug, Clone)]
pub struct WipeIntegrator {
    problem: WipeProblem,
    chain: Chain,
    /// The two-layer kernel constants (runs with a body).
    two_layer: Option<TwoLayer>,
    dt: f64,
    stride: u64,
    record: Vec<usize>,
    isa: Isa,
    limit: StabilityLimit,
}

impl WipeIntegrator {
    /// Validate everything, including the RK4 stability estimate at the largest force (per
    /// node, with a body: [`TwoLayer::rk4_limit`]).
    pub fn new(problem: WipeProblem, options: &WipeOptions) -> Result<WipeIntegrator> {
        let chain = chain_on_radius(&problem.lip, &problem.radius, problem.node_length)?;
        let n = problem.radius.len();
        problem.motion.validate()?;
        problem.forces.validate(n)?;
        let stride = steps_per_sample(options.dt, options.sample_rate)?;
        if stride >= 1e12 {
            return Err(Error::SampleRateMismatch {
                dt: options.dt,
                sample_rate: options.sample_rate,
                steps_per_sample: stride,
            });
        }
        let record = record_nodes(&options.record, n)?;
        let two_layer = match &problem.body {
            Some(body) => Some(TwoLayer::new(
                &problem.lip,
                body,
                &problem.radius,
                problem.node_length,
            )?),
            None => None,
        };
        let limit = match &two_layer {
            Some(tl) => tl.rk4_limit(&problem.friction, &problem.forces.max_per_node(n)),
            None => rk4_limit(&chain, &problem.friction, problem.forces.max()),
        };
        check_rk4_step(options.dt, &limit)?;
        Ok(WipeIntegrator {
            problem,
            chain,
            two_layer,
            dt: options.dt,
            stride: stride as u64,
            record,
            isa: Isa::resolve(options.isa),
            limit,
        })
    }

    /// Steps per output sample.
    pub fn steps_per_sample(&self) -> u64 {
        self.stride
    }

    /// The recorded node indices.
    pub fn record(&self) -> &[usize] {
        &self.record
    }

    /// The instruction set the kernels run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// The RK4 stability estimate the step was checked against.
    pub fn stability_limit(&self) -> StabilityLimit {
        self.limit
    }

    /// The body modes the run keeps (0 without a body): the length of [`WipeState::q`].
    pub fn body_modes(&self) -> usize {
        self.two_layer.as_ref().map_or(0, TwoLayer::modes)
    }

    /// The two-layer model (runs with a body).
    pub fn two_layer(&self) -> Option<&TwoLayer> {
        self.two_layer.as_ref()
    }

    /// The lip (and the body, if any) at rest at `t = 0`.
    pub fn at_rest(&self) -> WipeState {
        let modes = self.body_modes();
        WipeState {
            q: vec![0.0; modes],
            p: vec![0.0; modes],
            ..WipeState::at_rest(self.problem.radius.len())
        }
    }

    /// Time of step `k` (s).
    pub fn time(&self, k: u64) -> f64 {
        k as f64 * self.dt
    }

    /// Advance `state` by `samples` output samples (`samples * steps_per_sample` RK4 steps)
    /// and return them. `state.step` must sit on the sample grid. On error `state` is left as
    /// it was.
    pub fn advance(&self, state: &mut WipeState, samples: usize) -> Result<WipeChunk> {
        self.advance_with(state, samples, None)
    }

    /// As [`WipeIntegrator::advance`], stopping with [`Error::Cancelled`] (progress in steps)
    /// soon after `cancel` is raised (it is polled every few milliseconds of work); `state` is
    /// then left as it was. The chunk's buffers are checked against the memory limit first
    /// ([`Error::TooLarge`]).
    pub fn advance_with(
        &self,
        state: &mut WipeState,
        samples: usize,
        cancel: Option<&Cancel>,
    ) -> Result<WipeChunk> {
        self.check_state(state)?;
        let steps = (samples as u64).checked_mul(self.stride);
        let end = steps.and_then(|s| s.checked_add(state.step));
        match end {
            Some(e) if e <= MAX_STEPS => {}
            _ => {
                return Err(Error::InvalidParameter {
                    name: "samples",
                    value: samples as f64,
                    allowed: "a run of at most 2^53 steps",
                })
            }
        }
        let arrays = if self.two_layer.is_some() { 4 } else { 2 };
        check_samples("wipe chunk samples", samples, self.record.len(), arrays, 3)?;
        self.advance_checked(state, samples, cancel)
    }

    /// Check a state against the problem: finite values of the right lengths (the body's
    /// modal coordinates one per kept mode), on the sample grid.
    pub fn check_state(&self, state: &WipeState) -> Result<()> {
        let n = self.problem.radius.len();
        check_finite_slice("x", &state.x, n)?;
        check_finite_slice("v", &state.v, n)?;
        let modes = self.body_modes();
        for (name, modal) in [("q", &state.q), ("p", &state.p)] {
            if modal.len() != modes {
                return Err(Error::LengthMismatch {
                    name,
                    got: modal.len(),
                    expected: modes,
                });
            }
            check_finite_slice(name, modal, modes)?;
        }
        if state.step.checked_rem(self.stride) != Some(0) {
            return Err(Error::InvalidParameter {
                name: "step",
                value: state.step as f64,
                allowed: "a multiple of the steps per sample (a state saved between chunks)",
            });
        }
        Ok(())
    }
}

mod advance;
pub mod stepper;
pub mod strokes;
pub mod welch;

pub use stepper::{WipeReducer, WipeStepper};
pub use strokes::{FinishedStrokes, StrokeAccumulator, StrokeClock};
pub use welch::WelchAccumulator;

#[cfg(test)]
mod stepper_tests;
#[cfg(test)]
mod tests;
