//! The ode45 stepper of the lip chain: a step is seven sweeps over the nodes, fused as the RK4
//! passes are. The first writes stage 2's state `y + h a21 k1`; each of the next five
//! evaluates one stage's accelerations one SIMD vector at a time and, in the same sweep, writes
//! the next stage's state `y + h sum_j a_sj k_j` (fused multiply-adds in j order); the last
//! evaluates `f(y_new)` (the FSAL stage) and reduces the error norm. The stage velocities are
//! the `x` derivatives, so they are stored once. Power sums for the energy balance use
//! [`Stripes`], the same bits on every instruction set.
use crate::dynamics::chain::{
    cut, for_vectors, ld, neighbours, node_accel, st, zero_ghost, NodeBuf, NodeConsts, PAD,
};
use crate::dynamics::friction::{with_kernel, Mu};
use crate::error::{Error, Result};
use crate::kernels::isa::dispatch_kernel;
use crate::kernels::lanes::{Lanes, Stripes};

use super::super::rk4::all_finite;
use super::super::{non_finite_error, Prepared, Sink};
use super::{drive, interpolate, weighted, LastPass, Stepper, A, C, E_WEIGHTS};

/// The inputs of a pass shared by every stage: the chain, `omega` and the padded per-mass
/// normal forces at the stage time, the step, and the step's start state `(x, v)`.
struct PassIn<'a> {
    nc: &'a NodeConsts,
    omega: f64,
    nm: &'a [f64],
    h: f64,
    x: &'a [f64],
    v: &'a [f64],
}

/// Accelerations at `(x, v)` (the first stage of the run): `kv0`, and the friction and
/// damping power sums `(sum f v, sum d v)` per unit mass when `E`.
#[inline(always)]
fn eval_kernel<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    pin: &PassIn<'_>,
    kv0: &mut [f64],
) -> (f64, f64) {
    let nc = pin.nc;
    let n = nc.n;
    let (r, k0, c0, nm, x, v) = (nc.r.all(), nc.k0.all(), nc.c0.all(), pin.nm, pin.x, pin.v);
    cut!(n => r, k0, c0, nm, x, v; kv0);
    let (mut pf, mut pd) = (Stripes::<V>::new(), Stripes::<V>::new());
    macro_rules! body {
        ($j:expr) => {{
            let j = $j;
            let (xi, vi) = (ld!(V, x, j), ld!(V, v, j));
            let nb = neighbours!(V, k0, c0, x, v, j);
            let (a, f, d) = node_accel::<V, M>(
                law,
                &nc.co,
                pin.omega,
                ld!(V, r, j),
                ld!(V, nm, j),
                xi,
                vi,
                nb,
            );
            st!(V, a, kv0, j);
            if E {
                pf.add(j, f.mul(vi));
                pd.add(j, d.mul(vi));
            }
        }};
    }
    for_vectors!(V, n, body);
    (pf.total(), pd.total())
}

/// Stage 1's state (zero-based) `(x + h a_10 v, v + h a_10 kv_0)` into `(xs1, kx1)`.
#[inline(always)]
#[allow(clippy::extra_unused_type_parameters)]
fn first_state_kernel<V: Lanes>(pin: &PassIn<'_>, kv0: &[f64], xs1: &mut [f64], kx1: &mut [f64]) {
    let n = pin.nc.n;
    let (x, v) = (pin.x, pin.v);
    cut!(n => x, v, kv0; xs1, kx1);
    let h = V::splat(pin.h);
    let w = V::splat(A[1][0]);
    macro_rules! body {
        ($j:expr) => {{
            let j = $j;
            let (xi, vi) = (ld!(V, x, j), ld!(V, v, j));
            st!(V, h.fma(w.mul(vi), xi), xs1, j);
            st!(V, h.fma(w.mul(ld!(V, kv0, j)), vi), kx1, j);
        }};
    }
    for_vectors!(V, n, body);
    zero_ghost(n, &mut [xs1, kx1]);
}

/// Stage `S` (zero-based, 1..=5): accelerations at the stage state `(xs, kx[S])` into `kv_out`
/// (`kv_S`), and stage `S + 1`'s state `(x + h sum_j A[S+1][j] kx_j, v + h sum_j A[S+1][j]
/// kv_j)` into `(xs_next, kx_next)` (`kx[0]` is `v`); returns the power sums when `E`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage_kernel<V: Lanes, M: Mu, const E: bool, const S: usize>(
    law: &M,
    pin: &PassIn<'_>,
    xs: &[f64],
    kx: [&[f64]; 7],
    kv: [&[f64]; 7],
    kv_out: &mut [f64],
    xs_next: &mut [f64],
    kx_next: &mut [f64],
) -> (f64, f64) {
    let nc = pin.nc;
    let n = nc.n;
    let len = crate::dynamics::chain::padded_len(n);
    let kx: [&[f64]; 7] = kx.map(|k| &k[..len]);
    let kv: [&[f64]; 7] = kv.map(|k| &k[..len]);
    let (r, k0, c0, nm, x, v) = (nc.r.all(), nc.k0.all(), nc.c0.all(), pin.nm, pin.x, pin.v);
    let vs = kx[S];
    cut!(n => r, k0, c0, nm, x, v, xs, vs; kv_out, xs_next, kx_next);
    let h = V::splat(pin.h);
    let (mut pf, mut pd) = (Stripes::<V>::new(), Stripes::<V>::new());
    macro_rules! body {
        ($j:expr) => {{
            let j = $j;
            let (xsi, vsi) = (ld!(V, xs, j), ld!(V, vs, j));
            let nb = neighbours!(V, k0, c0, xs, vs, j);
            let (a, f, d) = node_accel::<V, M>(
                law,
                &nc.co,
                pin.omega,
                ld!(V, r, j),
                ld!(V, nm, j),
                xsi,
                vsi,
                nb,
            );
            st!(V, a, kv_out, j);
            let sx = weighted!(V, A[S + 1], S, kx, vsi, j);
            let sv = weighted!(V, A[S + 1], S, kv, a, j);
            st!(V, h.fma(sx, ld!(V, x, j)), xs_next, j);
            st!(V, h.fma(sv, ld!(V, v, j)), kx_next, j);
            if E {
                pf.add(j, f.mul(vsi));
                pd.add(j, d.mul(vsi));
            }
        }};
    }
    for_vectors!(V, n, body);
    zero_ghost(n, &mut [xs_next, kx_next]);
    (pf.total(), pd.total())
}

/// The last pass's result and the FSAL stage's power sums (per unit mass).
struct LastSums {
    last: LastPass,
    pf: f64,
    pd: f64,
}

/// Stage 6 (zero-based; the 7th): accelerations at the new state `(xs, kx[6])` into `kv_out`
/// (the next step's first stage), and the error norm `max_i |h sum_j E_j k_j| / max(atol, rtol max(|y_i|,
/// |ynew_i|))` over both halves of the state. The ratios are >= 0, so their maximum does not
/// depend on the order (any lane width gives the same bits); a NaN ratio is tracked apart.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn last_kernel<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    pin: &PassIn<'_>,
    tol: (f64, f64),
    xs: &[f64],
    kx: [&[f64]; 7],
    kv: [&[f64]; 7],
    kv_out: &mut [f64],
) -> LastSums {
    let nc = pin.nc;
    let n = nc.n;
    let len = crate::dynamics::chain::padded_len(n);
    let kx: [&[f64]; 7] = kx.map(|k| &k[..len]);
    let kv: [&[f64]; 7] = kv.map(|k| &k[..len]);
    let (r, k0, c0, nm, x, v) = (nc.r.all(), nc.k0.all(), nc.c0.all(), pin.nm, pin.x, pin.v);
    let live = nc.live.all();
    let vs = kx[6];
    cut!(n => r, k0, c0, nm, x, v, xs, vs, live; kv_out);
    let h = pin.h;
    let (rtol, atol) = (V::splat(tol.0), V::splat(tol.1));
    let zero = V::splat(0.0);
    let (mut pf, mut pd) = (Stripes::<V>::new(), Stripes::<V>::new());
    let mut worst = zero;
    // `y * 0` is 0 for finite y, NaN otherwise: NaN ratios and a non-finite state show here.
    let mut nan_ratio = zero;
    let mut bad_state = zero;
    macro_rules! body {
        ($j:expr) => {{
            let j = $j;
            let (xsi, vsi) = (ld!(V, xs, j), ld!(V, vs, j));
            let nb = neighbours!(V, k0, c0, xs, vs, j);
            let (a, f, d) = node_accel::<V, M>(
                law,
                &nc.co,
                pin.omega,
                ld!(V, r, j),
                ld!(V, nm, j),
                xsi,
                vsi,
                nb,
            );
            st!(V, a, kv_out, j);
            let ex = weighted!(V, E_WEIGHTS, 6, kx, vsi, j);
            let ev = weighted!(V, E_WEIGHTS, 6, kv, a, j);
            let (xi, vi) = (ld!(V, x, j), ld!(V, v, j));
            let hv = V::splat(h);
            let scale_x = rtol.mul(xi.abs().max(xsi.abs())).max(atol);
            let scale_v = rtol.mul(vi.abs().max(vsi.abs())).max(atol);
            let rx = hv.mul(ex).abs().div(scale_x);
            // The ghost lane's acceleration is not a node's: masked out.
            let rv = hv.mul(ev).abs().div(scale_v).mul(ld!(V, live, j));
            worst = worst.max(rx).max(rv);
            nan_ratio = rv.fma(zero, rx.fma(zero, nan_ratio));
            bad_state = vsi.fma(zero, xsi.fma(zero, bad_state));
            if E {
                pf.add(j, f.mul(vsi));
                pd.add(j, d.mul(vsi));
            }
        }};
    }
    for_vectors!(V, n, body);
    let err = if nan_ratio.any_nan() {
        f64::NAN
    } else {
        worst.max_lane()
    };
    LastSums {
        last: LastPass {
            err,
            finite: !bad_state.any_nan(),
        },
        pf: pf.total(),
        pd: pd.total(),
    }
}

dispatch_kernel! {
    fn eval<M: Mu; const E: bool>(law: &M, pin: &PassIn<'_>, kv0: &mut [f64]) -> (f64, f64)
        => eval_kernel
}

dispatch_kernel! {
    fn first_state<>(pin: &PassIn<'_>, kv0: &[f64], xs1: &mut [f64], kx1: &mut [f64])
        => first_state_kernel
}

dispatch_kernel! {
    fn stage<M: Mu; const E: bool; const S: usize>(
        law: &M, pin: &PassIn<'_>, xs: &[f64], kx: [&[f64]; 7], kv: [&[f64]; 7],
        kv_out: &mut [f64], xs_next: &mut [f64], kx_next: &mut [f64]
    ) -> (f64, f64) => stage_kernel
}

dispatch_kernel! {
    fn last<M: Mu; const E: bool>(
        law: &M, pin: &PassIn<'_>, tol: (f64, f64), xs: &[f64], kx: [&[f64]; 7],
        kv: [&[f64]; 7], kv_out: &mut [f64]
    ) -> LastSums => last_kernel
}

/// The step's state and stages (zero-based s = 0..6), padded: `x`, `v` at the step start; the
/// stage `x` states alternating, stage s in `xs[(s - 1) % 2]` (so the new state, stage 6, is
/// in `xs[1]`); stage velocities `kx[1..7]` (`kx[0]` is `v`); stage accelerations `kv[0..7]`.
struct StepBufs {
    x: NodeBuf,
    v: NodeBuf,
    xs: [NodeBuf; 2],
    kx: [NodeBuf; 7],
    kv: [NodeBuf; 7],
}

/// Normal forces and conveyor speed at stage times.
struct Inputs<'a> {
    p: &'a Prepared<'a>,
    inv_m: f64,
    constant_force: bool,
    nm: NodeBuf,
}

impl Inputs<'_> {
    /// `omega(t)`, refreshing the forces at `t` unless constant.
    fn at(&mut self, t: f64) -> f64 {
        let prob = self.p.problem;
        if !self.constant_force {
            let n = prob.radius.len();
            prob.normal_force
                .eval_into(t, self.inv_m, self.nm.nodes_mut(n));
        }
        prob.omega.at(t)
    }
}

/// Run the six stage passes of one step of size `h` from `t`; returns the last pass's result
/// and the stages' power sums (W, with `m`).
fn try_step<M: Mu, const E: bool>(
    law: &M,
    nc: &NodeConsts,
    inp: &mut Inputs<'_>,
    b: &mut StepBufs,
    t: f64,
    h: f64,
    pw: &mut [(f64, f64); 7],
) -> LastPass {
    let isa = inp.p.isa;
    let m = inp.p.chain.m;
    let StepBufs { x, v, xs, kx, kv } = b;
    let (x, v) = (x.all(), v.all());
    {
        let pin = PassIn {
            nc,
            omega: 0.0,
            nm: inp.nm.all(),
            h,
            x,
            v,
        };
        first_state(isa, &pin, kv[0].all(), xs[0].all_mut(), kx[1].all_mut());
    }
    macro_rules! stage_pass {
        ($s:literal) => {{
            let omega = inp.at(t + C[$s] * h);
            let pin = PassIn {
                nc,
                omega,
                nm: inp.nm.all(),
                h,
                x,
                v,
            };
            // Stage s reads its state from xs[(s - 1) % 2] and writes stage s + 1's to xs[s % 2].
            let [xa, xb] = xs;
            let (xs_in, xs_out) = if $s % 2 == 1 { (&*xa, xb) } else { (&*xb, xa) };
            let (kx_lo, kx_hi) = kx.split_at_mut($s + 1);
            let (kv_lo, kv_hi) = kv.split_at_mut($s);
            let mut kxs: [&[f64]; 7] = [v; 7];
            for j in 1..=$s {
                kxs[j] = kx_lo[j].all();
            }
            let mut kvs: [&[f64]; 7] = [v; 7];
            for j in 0..$s {
                kvs[j] = kv_lo[j].all();
            }
            let (pf, pd) = stage::<M, E, $s>(
                isa,
                law,
                &pin,
                xs_in.all(),
                kxs,
                kvs,
                kv_hi[0].all_mut(),
                xs_out.all_mut(),
                kx_hi[0].all_mut(),
            );
            pw[$s] = (m * pf, m * pd);
        }};
    }
    stage_pass!(1);
    stage_pass!(2);
    stage_pass!(3);
    stage_pass!(4);
    stage_pass!(5);
    final_pass::<M, E>(law, nc, inp, b, t, h, pw)
}

/// The seventh pass of a step (FSAL): the new state's rates and the error norm.
fn final_pass<M: Mu, const E: bool>(
    law: &M,
    nc: &NodeConsts,
    inp: &mut Inputs<'_>,
    b: &mut StepBufs,
    t: f64,
    h: f64,
    pw: &mut [(f64, f64); 7],
) -> LastPass {
    let isa = inp.p.isa;
    let m = inp.p.chain.m;
    let StepBufs { x, v, xs, kx, kv } = b;
    let (x, v) = (x.all(), v.all());
    let omega = inp.at(t + C[6] * h);
    let pin = PassIn {
        nc,
        omega,
        nm: inp.nm.all(),
        h,
        x,
        v,
    };
    let mut kxs: [&[f64]; 7] = [v; 7];
    for j in 1..7 {
        kxs[j] = kx[j].all();
    }
    let (kv_lo, kv_hi) = kv.split_at_mut(6);
    let mut kvs: [&[f64]; 7] = [v; 7];
    for j in 0..6 {
        kvs[j] = kv_lo[j].all();
    }
    let tol = (inp.p.rtol, inp.p.atol);
    let last = last::<M, E>(
        isa,
        law,
        &pin,
        tol,
        xs[1].all(),
        kxs,
        kvs,
        kv_hi[0].all_mut(),
    );
    pw[6] = (m * last.pf, m * last.pd);
    last.last
}

/// The chain under the ode45 controller: its kernels, inputs and buffers.
struct ChainStepper<'a, M: Mu, const E: bool> {
    p: &'a Prepared<'a>,
    law: &'a M,
    nc: NodeConsts,
    inp: Inputs<'a>,
    b: StepBufs,
    /// Interpolated state of a sample.
    xi: NodeBuf,
    vi: NodeBuf,
    /// Power of each stage (W): (friction, damping).
    pw: [(f64, f64); 7],
}

impl<'a, M: Mu, const E: bool> ChainStepper<'a, M, E> {
    fn new(p: &'a Prepared<'a>, law: &'a M) -> ChainStepper<'a, M, E> {
        let prob = p.problem;
        let n = prob.radius.len();
        let inv_m = 1.0 / p.chain.m;
        let mut inp = Inputs {
            p,
            inv_m,
            constant_force: prob.normal_force.is_constant(),
            nm: NodeBuf::zeros(n),
        };
        prob.normal_force.eval_into(0.0, inv_m, inp.nm.nodes_mut(n));
        let z = || NodeBuf::zeros(n);
        ChainStepper {
            p,
            law,
            nc: NodeConsts::new(&p.chain, &prob.radius),
            inp,
            b: StepBufs {
                x: NodeBuf::from_nodes(&prob.x0),
                v: NodeBuf::from_nodes(&prob.v0),
                xs: [z(), z()],
                kx: std::array::from_fn(|_| z()),
                kv: std::array::from_fn(|_| z()),
            },
            xi: z(),
            vi: z(),
            pw: [(0.0, 0.0); 7],
        }
    }

    fn n(&self) -> usize {
        self.p.problem.radius.len()
    }
}

impl<M: Mu, const E: bool> Stepper for ChainStepper<'_, M, E> {
    fn start(&mut self, sink: &mut Sink<'_>) {
        let (p, n) = (self.p, self.n());
        sink.push(
            &p.chain,
            0.0,
            self.b.x.nodes(n),
            self.b.v.nodes(n),
            0.0,
            0.0,
        );
        let omega = self.inp.at(0.0);
        let pin = PassIn {
            nc: &self.nc,
            omega,
            nm: self.inp.nm.all(),
            h: 0.0,
            x: self.b.x.all(),
            v: self.b.v.all(),
        };
        let (pf0, pd0) = eval::<M, E>(p.isa, self.law, &pin, self.b.kv[0].all_mut());
        self.pw[0] = (p.chain.m * pf0, p.chain.m * pd0);
    }

    fn initial_rate(&self, threshold: f64) -> f64 {
        let n = self.n();
        let (x, v, a) = (self.b.x.nodes(n), self.b.v.nodes(n), self.b.kv[0].nodes(n));
        let mut rh = 0.0_f64;
        for (y, fy) in x.iter().chain(v).zip(v.iter().chain(a)) {
            rh = rh.max(fy.abs() / y.abs().max(threshold));
        }
        rh
    }

    fn try_step(&mut self, t: f64, h: f64) -> LastPass {
        try_step::<M, E>(
            self.law,
            &self.nc,
            &mut self.inp,
            &mut self.b,
            t,
            h,
            &mut self.pw,
        )
    }

    fn new_state_error(&self, t_new: f64) -> Option<Error> {
        // The new state: stage 6's, x in xs[1] and v in kx[6].
        let nodes = PAD..PAD + self.n();
        let (x, v) = (
            &self.b.xs[1].all()[nodes.clone()],
            &self.b.kx[6].all()[nodes],
        );
        (!(all_finite(x) && all_finite(v))).then(|| non_finite_error(t_new, x, v))
    }

    fn powers(&self) -> &[(f64, f64); 7] {
        &self.pw
    }

    fn push_new(&mut self, sink: &mut Sink<'_>, ts: f64, (work, diss): (f64, f64)) {
        let n = self.n();
        let (x, v) = (self.b.xs[1].nodes(n), self.b.kx[6].nodes(n));
        sink.push(&self.p.chain, ts, x, v, work, diss);
    }

    fn push_interpolated(
        &mut self,
        sink: &mut Sink<'_>,
        ts: f64,
        h: f64,
        w: &[f64; 7],
        (work, diss): (f64, f64),
    ) {
        let (p, b, n) = (self.p, &self.b, self.n());
        let (x, v) = (b.x.all(), b.v.all());
        let mut kxs: [&[f64]; 7] = [v; 7];
        for j in 1..7 {
            kxs[j] = b.kx[j].all();
        }
        let kvs: [&[f64]; 7] = std::array::from_fn(|j| b.kv[j].all());
        let (xi, vi) = (self.xi.all_mut(), self.vi.all_mut());
        interpolate(p.isa, n, h, w, x, v, kxs, kvs, xi, vi);
        sink.push(&p.chain, ts, self.xi.nodes(n), self.vi.nodes(n), work, diss);
    }

    fn accept(&mut self) {
        let b = &mut self.b;
        std::mem::swap(&mut b.x, &mut b.xs[1]);
        std::mem::swap(&mut b.v, &mut b.kx[6]);
        b.kv.swap(0, 6);
        self.pw[0] = self.pw[6];
    }
}

/// Run the whole interval; returns (accepted, rejected) steps.
pub(in crate::dynamics::integrate) fn run(
    p: &Prepared<'_>,
    sink: &mut Sink<'_>,
) -> Result<(usize, usize)> {
    with_kernel!(p.problem.friction, k => {
        if p.energy {
            drive(p, &mut ChainStepper::<_, true>::new(p, k), sink)
        } else {
            drive(p, &mut ChainStepper::<_, false>::new(p, k), sink)
        }
    })
}
