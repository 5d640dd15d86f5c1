//! Adaptive Dormand–Prince 5(4), following MATLAB's ode45 step by step:
//! - the error of a step is `h ||sum_j E_j k_j||` in the mixed norm
//!   `max_i |err_i| / max(atol, rtol max(|y_i|, |ynew_i|))` over every component of the
//!   state; the step is accepted when this is <= 1;
//! - the initial step: `min(hmax, first output interval)`, reduced to
//!   `0.8 rtol^(1/5) / ||f0 / max(|y0|, atol/rtol)||_inf` if larger; `hmax = 0.1 t_end`
//!   (ode45's default MaxStep); `hmin = 16 eps(t)`;
//! - after a rejection the step shrinks by `max(0.1, 0.8 err^(-1/5))` (first failure of the
//!   step) or halves (further failures); after an accepted step without failure it grows by
//!   `1 / (1.25 err^(1/5))`, at most 5x; the last step is stretched to end exactly on t_end
//!   when within 10 % of it;
//! - FSAL: the 7th stage's derivative is the next step's first;
//! - output: the sample times inside each step come from ode45's continuous extension
//!   `ntrp45` (4th order); the end time is hit exactly.
//!
//! The energy integrals (when requested) use the same stages and weights, but do not take part
//! in the error control.
//!
//! The controller ([`drive`]) is the same for every system; what a system does in a step —
//! its stage passes, error norm, interpolation and samples — is its [`Stepper`]: the lip chain
//! ([`chain`]) and the two-layer blade ([`two_layer`]). The run stops at `max_steps` tried
//! steps ([`Error::StepLimit`]) and polls the cancellation token between blocks of steps.
mod chain;
mod two_layer;

pub(super) use chain::run;
pub(super) use two_layer::run as run_two_layer;

use crate::cancel;
use crate::dynamics::chain::PAD;
use crate::error::{Error, Result};
use crate::kernels::isa::dispatch_kernel;

use super::{poll_block, Prepared, Sink};

pub(crate) const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
pub(crate) const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order minus 4th-order weights (ode45's E).
pub(crate) const E_WEIGHTS: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// ntrp45: `y(t + s h) = y + h sum_j k_j (BI[j][0] s + BI[j][1] s^2 + BI[j][2] s^3 + BI[j][3] s^4)`.
const BI: [[f64; 4]; 7] = [
    [1.0, -183.0 / 64.0, 37.0 / 12.0, -145.0 / 128.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 1500.0 / 371.0, -1000.0 / 159.0, 1000.0 / 371.0],
    [0.0, -125.0 / 32.0, 125.0 / 12.0, -375.0 / 64.0],
    [0.0, 9477.0 / 3392.0, -729.0 / 106.0, 25515.0 / 6784.0],
    [0.0, -11.0 / 7.0, 11.0 / 3.0, -55.0 / 28.0],
    [0.0, 1.5, -4.0, 2.5],
];

/// `sum_{j<=s} w[j] k_j` over one vector of nodes: `w[0] k_0` then fused multiply-adds in j
/// order, skipping zero weights (exact); `k_s` is `last` (the value just computed) and the
/// others are loaded from `k[j]` at `j0`.
macro_rules! weighted {
    ($V:ty, $w:expr, $s:expr, $k:expr, $last:expr, $j0:expr) => {{
        let w: &[f64] = &$w;
        let s: usize = $s;
        let term = |j: usize| -> $V {
            if j == s {
                $last
            } else {
                ld!($V, $k[j], $j0)
            }
        };
        let mut acc = <$V>::splat(w[0]).mul(term(0));
        for j in 1..=s {
            if w[j] != 0.0 {
                acc = <$V>::splat(w[j]).fma(term(j), acc);
            }
        }
        acc
    }};
}
pub(crate) use weighted;

/// ntrp45 at `s` in the step: `xi = x + h sum_j w_j kx_j`, `vi` likewise, for every node
/// (the sums in j order from zero, multiply then add: one expression tree on every path).
#[inline(always)]
#[allow(clippy::extra_unused_type_parameters, clippy::too_many_arguments)]
fn interpolate_kernel<V>(
    n: usize,
    h: f64,
    w: &[f64; 7],
    x: &[f64],
    v: &[f64],
    kx: [&[f64]; 7],
    kv: [&[f64]; 7],
    xi: &mut [f64],
    vi: &mut [f64],
) {
    let nodes = PAD..PAD + n;
    let kx = kx.map(|k| &k[nodes.clone()]);
    let kv = kv.map(|k| &k[nodes.clone()]);
    let (x, v) = (&x[nodes.clone()], &v[nodes.clone()]);
    let (xi, vi) = (&mut xi[nodes.clone()], &mut vi[nodes]);
    for i in 0..n {
        let (mut sx, mut sv) = (0.0, 0.0);
        for j in 0..7 {
            sx += w[j] * kx[j][i];
            sv += w[j] * kv[j][i];
        }
        xi[i] = x[i] + h * sx;
        vi[i] = v[i] + h * sv;
    }
}

dispatch_kernel! {
    pub(crate) fn interpolate<>(
        n: usize, h: f64, w: &[f64; 7], x: &[f64], v: &[f64], kx: [&[f64]; 7],
        kv: [&[f64]; 7], xi: &mut [f64], vi: &mut [f64]
    ) => interpolate_kernel
}

/// Spacing of doubles at |t| (MATLAB's eps(t)).
fn eps_at(t: f64) -> f64 {
    let a = t.abs();
    f64::from_bits(a.to_bits() + 1) - a
}

/// What the last pass of a step gives the controller.
pub(crate) struct LastPass {
    /// The error in ode45's norm (NaN if any component's is).
    pub err: f64,
    /// Whether the new state is finite (a `false` is confirmed by [`Stepper::new_state_error`]).
    pub finite: bool,
}

/// One system under the ode45 controller: its state at the step start, its seven stages, and
/// the powers of friction and damping at each stage (W; zero without the energy).
pub(crate) trait Stepper {
    /// Record the initial state as the first sample and evaluate the first stage there.
    fn start(&mut self, sink: &mut Sink<'_>);
    /// `max_i |f_i| / max(|y_i|, threshold)` over the state's components at the start (the
    /// initial step's rate).
    fn initial_rate(&self, threshold: f64) -> f64;
    /// Run the six stage passes of a step of size `h` from `t` (the first stage is known).
    fn try_step(&mut self, t: f64, h: f64) -> LastPass;
    /// The error of a new state that is not finite (`None`: it is finite after all).
    fn new_state_error(&self, t_new: f64) -> Option<Error>;
    /// The stage powers of the last step tried: `(friction, damping)` per stage (W).
    fn powers(&self) -> &[(f64, f64); 7];
    /// Record the new state (the end of the step) as a sample at `ts`.
    fn push_new(&mut self, sink: &mut Sink<'_>, ts: f64, energy: (f64, f64));
    /// Record the continuous extension with weights `w` (see [`BI`]) as a sample at `ts`.
    fn push_interpolated(
        &mut self,
        sink: &mut Sink<'_>,
        ts: f64,
        h: f64,
        w: &[f64; 7],
        energy: (f64, f64),
    );
    /// The new state and its derivative start the next step (FSAL).
    fn accept(&mut self);
}

/// `(work, dissipated)` after `h` with weights `w` from `(work, diss)` (J).
fn energy_after(stepper: &impl Stepper, (work, diss): (f64, f64), h: f64, w: &[f64]) -> (f64, f64) {
    let (mut sw, mut sd) = (0.0, 0.0);
    for (&wj, &(pf, pd)) in w.iter().zip(stepper.powers()) {
        sw += wj * pf;
        sd += wj * pd;
    }
    (work + h * sw, diss + h * sd)
}

/// ode45's initial step.
fn initial_step<S: Stepper>(p: &Prepared<'_>, stepper: &S, hmax: f64) -> f64 {
    let (rtol, atol) = (p.rtol, p.atol);
    let mut absh = hmax.min(p.sample_time(1));
    let rh = stepper.initial_rate(atol / rtol) / (0.8 * rtol.powf(0.2));
    if absh * rh > 1.0 {
        absh = 1.0 / rh;
    }
    absh.max(16.0 * eps_at(0.0))
}

/// Record the samples inside `(t, t + h]` of an accepted step.
fn push_samples<S: Stepper>(
    p: &Prepared<'_>,
    stepper: &mut S,
    sink: &mut Sink<'_>,
    next_sample: &mut usize,
    (t, h, t_new): (f64, f64, f64),
    (energy, energy_new): ((f64, f64), (f64, f64)),
) {
    while *next_sample <= p.samples && p.sample_time(*next_sample) <= t_new {
        let ts = p.sample_time(*next_sample);
        if ts == t_new {
            stepper.push_new(sink, ts, energy_new);
        } else {
            let s = (ts - t) / h;
            let mut w = [0.0; 7];
            for (wj, bi) in w.iter_mut().zip(&BI) {
                *wj = s * (bi[0] + s * (bi[1] + s * (bi[2] + s * bi[3])));
            }
            let e = if p.energy {
                energy_after(stepper, energy, h, &w)
            } else {
                (0.0, 0.0)
            };
            stepper.push_interpolated(sink, ts, h, &w, e);
        }
        *next_sample += 1;
    }
}

/// The step-size controller's state between steps (MATLAB ode45's).
struct Control {
    t: f64,
    t_final: f64,
    hmax: f64,
    absh: f64,
    done: bool,
    accepted: usize,
    rejected: usize,
    /// Tries between cancellation polls.
    block: u64,
}

/// ode45's error exponent.
const POW: f64 = 0.2;

impl Control {
    /// The next step to try and the smallest allowed at `t`; the last one lands on `t_final`.
    fn next_step(&mut self) -> (f64, f64) {
        let hmin = 16.0 * eps_at(self.t);
        self.absh = self.hmax.min(self.absh.max(hmin));
        let mut h = self.absh;
        if 1.1 * self.absh >= (self.t_final - self.t).abs() {
            h = self.t_final - self.t;
            self.absh = h.abs();
            self.done = true;
        }
        (h, hmin)
    }

    /// Before a try: the step limit and (every `block` tries) the cancellation token.
    fn check_try(&self, p: &Prepared<'_>) -> Result<()> {
        let tried = (self.accepted + self.rejected) as u64;
        if tried >= p.max_steps {
            return Err(Error::StepLimit {
                t: self.t,
                t_end: self.t_final,
                steps: tried,
                rejected: self.rejected as u64,
                max_steps: p.max_steps,
            });
        }
        if tried.is_multiple_of(self.block) {
            cancel::poll(
                p.cancel,
                "simulate (dopri5, microseconds of simulated time)",
                (self.t * 1e6) as u64,
                (self.t_final * 1e6) as u64,
            )?;
        }
        Ok(())
    }

    /// After a failed try: a smaller step (or the error that no step is small enough).
    fn shrink(&mut self, err: f64, hmin: f64, first_failure: bool) -> Result<f64> {
        self.rejected += 1;
        if self.absh <= hmin {
            return Err(Error::StepSizeTooSmall {
                t: self.t,
                h: self.absh,
                h_min: hmin,
            });
        }
        self.absh = if first_failure {
            hmin.max(self.absh * 0.1_f64.max(0.8 * err.powf(-POW)))
        } else {
            hmin.max(0.5 * self.absh)
        };
        self.done = false;
        Ok(self.absh)
    }

    /// After an accepted step without failures: the next step from its error.
    fn grow(&mut self, err: f64) {
        let temp = 1.25 * err.powf(POW);
        if temp > 0.2 {
            self.absh /= temp;
        } else {
            self.absh *= 5.0;
        }
    }
}

/// Try steps from `c.t` until one passes the error test: `(t_new, h, err, no_failure)`.
fn accepted_step<S: Stepper>(
    p: &Prepared<'_>,
    stepper: &mut S,
    c: &mut Control,
) -> Result<(f64, f64, f64, bool)> {
    let (mut h, hmin) = c.next_step();
    let mut nofailed = true;
    loop {
        c.check_try(p)?;
        let t_new = if c.done { c.t_final } else { c.t + h };
        h = t_new - c.t;
        let last = stepper.try_step(c.t, h);
        if last.err > 1.0 {
            h = c.shrink(last.err, hmin, nofailed)?;
            nofailed = false;
            continue;
        }
        if !last.finite {
            if let Some(e) = stepper.new_state_error(t_new) {
                return Err(e);
            }
        }
        return Ok((t_new, h, last.err, nofailed));
    }
}

/// Drive `stepper` over the whole interval; returns (accepted, rejected) steps.
pub(crate) fn drive<S: Stepper>(
    p: &Prepared<'_>,
    stepper: &mut S,
    sink: &mut Sink<'_>,
) -> Result<(usize, usize)> {
    let t_final = p.sample_time(p.samples);
    let hmax = 0.1 * t_final;
    stepper.start(sink);
    let mut c = Control {
        t: 0.0,
        t_final,
        hmax,
        absh: initial_step(p, stepper, hmax),
        done: false,
        accepted: 0,
        rejected: 0,
        block: poll_block(p.problem.radius.len()) as u64,
    };
    let mut energy = (0.0, 0.0);
    let mut next_sample = 1usize;
    loop {
        let (t_new, h, err, nofailed) = accepted_step(p, stepper, &mut c)?;
        c.accepted += 1;
        let energy_new = if p.energy {
            energy_after(stepper, energy, h, &A[6])
        } else {
            energy
        };
        let span = (c.t, h, t_new);
        push_samples(
            p,
            stepper,
            sink,
            &mut next_sample,
            span,
            (energy, energy_new),
        );
        if c.done {
            break;
        }
        if nofailed {
            c.grow(err);
        }
        c.t = t_new;
        stepper.accept();
        energy = energy_new;
    }
    Ok((c.accepted, c.rejected))
}
