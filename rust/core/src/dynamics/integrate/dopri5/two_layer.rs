//! The ode45 stepper of the two-layer blade ([`crate::dynamics::two_layer`]): the lip's nodes
//! and the body's kept modes as one state. Each stage first forms its state
//! `y + h sum_j a_sj k_j` (lip arrays one SIMD vector at a time, modes in a scalar loop, the
//! same fused multiply-adds in j order on every instruction set), then evaluates it block by
//! block as the RK4 passes do ([`for_blocks`]: the body's pull, the lip's accelerations, the
//! body force), then the modal accelerations. The error norm counts a modal coordinate by
//! the largest nodal displacement it makes (`|Phi_k|` at its peak), so `atol` keeps its unit.
use crate::dynamics::chain::{cut, for_vectors, ld, padded_len, st, NodeBuf};
use crate::dynamics::friction::{with_kernel, Mu};
use crate::dynamics::two_layer::{for_blocks, lip_vector, take_force, Pull, StageView, TwoLayer};
use crate::error::{Error, Result};
use crate::kernels::isa::dispatch_kernel;
use crate::kernels::lanes::{Lanes, Stripes};

use super::super::non_finite_error;
use super::super::rk4::all_finite;
use super::super::rk4_two_layer::State;
use super::super::{Prepared, Sink};
use super::{drive, interpolate, LastPass, Stepper, A, C, E_WEIGHTS};

/// `out = base + h sum_{j < terms} w_j k_j` over the padded nodes (`w_0 k_0` then fused
/// multiply-adds in j order, zero weights skipped: the chain's stage sums).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn combine_kernel<V: Lanes>(
    n: usize,
    h: f64,
    w: &[f64; 7],
    terms: usize,
    base: &[f64],
    k: [&[f64]; 7],
    out: &mut [f64],
) {
    let len = padded_len(n);
    let terms = terms.min(7);
    // Only the first `terms` stages are read (the rest may be empty placeholders).
    let k: [&[f64]; 7] = std::array::from_fn(|j| if j < terms { &k[j][..len] } else { k[j] });
    cut!(n => base; out);
    let hv = V::splat(h);
    macro_rules! body {
        ($j:expr) => {{
            let j0 = $j;
            let mut acc = V::splat(w[0]).mul(ld!(V, k[0], j0));
            for j in 1..terms {
                if w[j] != 0.0 {
                    acc = V::splat(w[j]).fma(ld!(V, k[j], j0), acc);
                }
            }
            st!(V, hv.fma(acc, ld!(V, base, j0)), out, j0);
        }};
    }
    for_vectors!(V, n, body);
}

/// The same over the modes (scalars).
fn combine_modes(
    h: f64,
    w: &[f64; 7],
    terms: usize,
    base: &[f64],
    k: [&[f64]; 7],
    out: &mut [f64],
) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = w[0] * k[0][i];
        for j in 1..terms {
            if w[j] != 0.0 {
                acc = w[j].mul_add(k[j][i], acc);
            }
        }
        *o = h.mul_add(acc, base[i]);
    }
}

/// The lip accelerations of a stage at `(s.x, s.v)` into `kv`, the body's pull and force as
/// the nodes go; with `E`, the stage's friction and lip damping powers (W: per unit lip mass
/// times each node's mass, summed in [`Stripes`]).
#[inline(always)]
fn eval_kernel<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    s: &StageView<'_>,
    pull: &mut Pull<'_>,
    kv: &mut [f64],
) -> (f64, f64) {
    let n = s.tl.n;
    let mass = s.tl.lip_mass.all();
    cut!(n => mass; kv);
    let (mut pf, mut pd) = (Stripes::<V>::new(), Stripes::<V>::new());
    macro_rules! body {
        ($j:expr, $g:expr, $gv:expr) => {{
            let j = $j;
            // SAFETY: `s`'s arrays are padded for n nodes.
            let lv = unsafe { lip_vector::<V, M, E>(law, s, j, $g, $gv) };
            st!(V, lv.h, pull.h, j);
            st!(V, lv.a, kv, j);
            if E {
                let m = ld!(V, mass, j);
                pf.add(j, lv.power_friction.mul(m));
                pd.add(j, lv.power_damping.mul(m));
            }
        }};
    }
    for_blocks!(V, E, s.tl, pull, body);
    (pf.total(), pd.total())
}

/// The lip's part of the error norm: `max |h sum_j E_j k_j| / max(atol, rtol max(|y|, |y_new|))`
/// over `x` and `v`, a NaN ratio tracked apart; and whether the new lip state is finite.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn error_kernel<V: Lanes>(
    n: usize,
    h: f64,
    tol: (f64, f64),
    [x, v]: [&[f64]; 2],
    [xn, vn]: [&[f64]; 2],
    kx: [&[f64]; 7],
    kv: [&[f64]; 7],
) -> (f64, bool, bool) {
    let len = padded_len(n);
    let kx: [&[f64]; 7] = kx.map(|a| &a[..len]);
    let kv: [&[f64]; 7] = kv.map(|a| &a[..len]);
    cut!(n => x, v, xn, vn;);
    let (rtol, atol, hv, zero) = (V::splat(tol.0), V::splat(tol.1), V::splat(h), V::splat(0.0));
    let (mut worst, mut nan_ratio, mut bad) = (zero, zero, zero);
    macro_rules! body {
        ($j:expr) => {{
            let j0 = $j;
            let (mut ex, mut ev) = (zero, zero);
            for j in 0..7 {
                ex = V::splat(E_WEIGHTS[j]).fma(ld!(V, kx[j], j0), ex);
                ev = V::splat(E_WEIGHTS[j]).fma(ld!(V, kv[j], j0), ev);
            }
            let (xi, vi, xni, vni) = (ld!(V, x, j0), ld!(V, v, j0), ld!(V, xn, j0), ld!(V, vn, j0));
            let rx = hv
                .mul(ex)
                .abs()
                .div(rtol.mul(xi.abs().max(xni.abs())).max(atol));
            let rv = hv
                .mul(ev)
                .abs()
                .div(rtol.mul(vi.abs().max(vni.abs())).max(atol));
            worst = worst.max(rx).max(rv);
            nan_ratio = rv.fma(zero, rx.fma(zero, nan_ratio));
            bad = vni.fma(zero, xni.fma(zero, bad));
        }};
    }
    for_vectors!(V, n, body);
    (worst.max_lane(), nan_ratio.any_nan(), !bad.any_nan())
}

dispatch_kernel! {
    fn combine<>(
        n: usize, h: f64, w: &[f64; 7], terms: usize, base: &[f64], k: [&[f64]; 7],
        out: &mut [f64]
    ) => combine_kernel
}

dispatch_kernel! {
    fn eval<M: Mu; const E: bool>(
        law: &M, s: &StageView<'_>, pull: &mut Pull<'_>, kv: &mut [f64]
    ) -> (f64, f64) => eval_kernel
}

dispatch_kernel! {
    fn error_norm<>(
        n: usize, h: f64, tol: (f64, f64), start: [&[f64]; 2], new: [&[f64]; 2],
        kx: [&[f64]; 7], kv: [&[f64]; 7]
    ) -> (f64, bool, bool) => error_kernel
}

/// The step's stages: the lip's stage state (`xs`, and the new state `xn` of stage 6), stage
/// velocities `kx[1..7]` (`kx[0]` is the start's `v`) and accelerations `kv[0..7]`; the
/// body's likewise in modal coordinates.
struct Stages {
    xs: NodeBuf,
    xn: NodeBuf,
    kx: [NodeBuf; 7],
    kv: [NodeBuf; 7],
    qs: Vec<f64>,
    qn: Vec<f64>,
    kq: [Vec<f64>; 7],
    kp: [Vec<f64>; 7],
}

/// The body's stage work: pull, stripes, force (see [`Pull`]).
struct BodyWork {
    u: Vec<f64>,
    g: NodeBuf,
    gv: NodeBuf,
    h: NodeBuf,
    stripes: Vec<f64>,
    force: Vec<f64>,
}

/// The two-layer blade under the ode45 controller.
struct TwoLayerStepper<'a, M: Mu, const E: bool> {
    p: &'a Prepared<'a>,
    tl: &'a TwoLayer,
    law: &'a M,
    state: State,
    st: Stages,
    work: BodyWork,
    /// Per-lip-mass normal forces at the stage time.
    nm: NodeBuf,
    /// The interpolated state of a sample.
    interp: State,
    pw: [(f64, f64); 7],
}

impl<'a, M: Mu, const E: bool> TwoLayerStepper<'a, M, E> {
    fn new(p: &'a Prepared<'a>, tl: &'a TwoLayer, law: &'a M) -> TwoLayerStepper<'a, M, E> {
        let prob = p.problem;
        let (n, nb) = (tl.n, tl.modes());
        let z = || NodeBuf::zeros(n);
        let m = || vec![0.0; nb];
        TwoLayerStepper {
            p,
            tl,
            law,
            state: State::new(tl, &prob.x0, &prob.v0, &prob.body_x0, &prob.body_v0),
            st: Stages {
                xs: z(),
                xn: z(),
                kx: std::array::from_fn(|_| z()),
                kv: std::array::from_fn(|_| z()),
                qs: m(),
                qn: m(),
                kq: std::array::from_fn(|_| m()),
                kp: std::array::from_fn(|_| m()),
            },
            work: BodyWork {
                u: m(),
                g: z(),
                gv: z(),
                h: z(),
                stripes: vec![0.0; 8 * nb],
                force: m(),
            },
            nm: z(),
            interp: State {
                x: z(),
                v: z(),
                q: m(),
                p: m(),
            },
            pw: [(0.0, 0.0); 7],
        }
    }

    /// `omega(t)`, with the per-lip-mass forces at `t` (refreshed unless constant).
    fn inputs_at(&mut self, t: f64) -> f64 {
        let prob = self.p.problem;
        if t == 0.0 || !prob.normal_force.is_constant() {
            prob.normal_force
                .eval_per_node(t, &self.tl.inv_mass, self.nm.nodes_mut(self.tl.n));
        }
        prob.omega.at(t)
    }

    /// Evaluate stage `s` at the lip state `(x, kx[s])` (`x` the start's for stage 0, `xs`,
    /// or `xn` for stage 6) and the modal state `(q, kq[s])`: `kv[s]`, `kp[s]`, `pw[s]`.
    fn evaluate(&mut self, s: usize, t: f64, which: StageState) {
        let omega = self.inputs_at(t);
        let (tl, len) = (self.tl, padded_len(self.tl.n));
        let Stages {
            xs,
            xn,
            kx,
            kv,
            qs,
            qn,
            kq,
            kp,
        } = &mut self.st;
        let (x, q): (&NodeBuf, &[f64]) = match which {
            StageState::Start => (&self.state.x, &self.state.q),
            StageState::Stage => (xs, qs),
            StageState::New => (xn, qn),
        };
        let v = if s == 0 { &self.state.v } else { &kx[s] };
        let p: &[f64] = if s == 0 { &self.state.p } else { &kq[s] };
        let view = StageView {
            tl,
            omega,
            nm: &self.nm.all()[..len],
            x: &x.all()[..len],
            v: &v.all()[..len],
        };
        let w = &mut self.work;
        tl.pull(q, p, &mut w.u);
        let (pf, pd) = {
            let mut pull = Pull {
                u: &w.u,
                p,
                g: &mut w.g.all_mut()[..len],
                gv: &mut w.gv.all_mut()[..len],
                h: &mut w.h.all_mut()[..len],
                stripes: &mut w.stripes,
            };
            eval::<M, E>(self.p.isa, self.law, &view, &mut pull, kv[s].all_mut())
        };
        take_force(&mut w.stripes, &mut w.force);
        tl.body.accel(&w.force, q, p, &mut kp[s]);
        self.pw[s] = if E {
            (pf, pd + tl.body.damping_power(p))
        } else {
            (0.0, 0.0)
        };
    }

    /// Form stage `s`'s state (`s` in 1..=6) from the start and the earlier stages: the
    /// position into `xs`/`qs` (`xn`/`qn` for stage 6), the velocity into `kx[s]`/`kq[s]`.
    fn form(&mut self, s: usize, h: f64) {
        let (isa, n) = (self.p.isa, self.tl.n);
        let mut w = [0.0; 7];
        w[..6].copy_from_slice(&A[s]);
        let State { x, v, q, p } = &self.state;
        let Stages {
            xs,
            xn,
            kx,
            kv,
            qs,
            qn,
            kq,
            kp,
        } = &mut self.st;
        let (kx_lo, kx_hi) = kx.split_at_mut(s);
        let (kq_lo, kq_hi) = kq.split_at_mut(s);
        // Stage j < s; stage 0's velocities are the start's.
        // Stages at and after s are not read: the start's stand in for them.
        let kxs: [&[f64]; 7] = std::array::from_fn(|j| match j {
            j if j > 0 && j < s => kx_lo[j].all(),
            _ => v.all(),
        });
        let kvs: [&[f64]; 7] = std::array::from_fn(|j| kv[j.min(s - 1)].all());
        let kqs: [&[f64]; 7] = std::array::from_fn(|j| match j {
            j if j > 0 && j < s => kq_lo[j].as_slice(),
            _ => p.as_slice(),
        });
        let kps: [&[f64]; 7] = std::array::from_fn(|j| kp[j.min(s - 1)].as_slice());
        let (x_out, q_out) = if s == 6 { (xn, qn) } else { (xs, qs) };
        combine(isa, n, h, &w, s, x.all(), kxs, x_out.all_mut());
        combine(isa, n, h, &w, s, v.all(), kvs, kx_hi[0].all_mut());
        combine_modes(h, &w, s, q, kqs, q_out);
        combine_modes(h, &w, s, p, kps, &mut kq_hi[0]);
    }

    /// The modes' part of the error norm (each coordinate counted by the nodal displacement
    /// it makes at its peak) and whether any ratio is NaN.
    fn modal_error(&self, h: f64) -> (f64, bool) {
        let (rtol, atol) = (self.p.rtol, self.p.atol);
        let (kq, kp) = modal_stages(&self.state, &self.st);
        let (mut worst, mut nan) = (0.0_f64, false);
        for (k, &peak) in self.tl.body.peak.iter().enumerate() {
            let a = atol / peak;
            for (ks, y, yn) in [
                (&kq, &self.state.q, &self.st.qn),
                (&kp, &self.state.p, &self.st.kq[6]),
            ] {
                let mut e = 0.0;
                for j in 0..7 {
                    e = E_WEIGHTS[j].mul_add(ks[j][k], e);
                }
                let ratio = (h * e).abs() / (rtol * y[k].abs().max(yn[k].abs())).max(a);
                nan |= ratio.is_nan();
                worst = worst.max(ratio);
            }
        }
        (worst, nan)
    }
}

/// The lip's stage velocities and accelerations `[kx, kv]`, stage 0's `kx` the start's `v`.
fn lip_stages<'a>(state: &'a State, st: &'a Stages) -> ([&'a [f64]; 7], [&'a [f64]; 7]) {
    let kx = std::array::from_fn(|j| {
        if j == 0 {
            state.v.all()
        } else {
            st.kx[j].all()
        }
    });
    (kx, std::array::from_fn(|j| st.kv[j].all()))
}

/// The modal ones `[kq, kp]`, stage 0's `kq` the start's `p`.
fn modal_stages<'a>(state: &'a State, st: &'a Stages) -> ([&'a [f64]; 7], [&'a [f64]; 7]) {
    let kq = std::array::from_fn(|j| {
        if j == 0 {
            state.p.as_slice()
        } else {
            st.kq[j].as_slice()
        }
    });
    (kq, std::array::from_fn(|j| st.kp[j].as_slice()))
}

/// Which lip and modal positions a stage is evaluated at.
#[derive(Clone, Copy)]
enum StageState {
    Start,
    Stage,
    New,
}

impl<M: Mu, const E: bool> Stepper for TwoLayerStepper<'_, M, E> {
    fn start(&mut self, sink: &mut Sink<'_>) {
        sink.push_two_layer(self.tl, 0.0, &self.state, (0.0, 0.0));
        self.evaluate(0, 0.0, StageState::Start);
    }

    fn initial_rate(&self, threshold: f64) -> f64 {
        let n = self.tl.n;
        let (x, v, a) = (
            self.state.x.nodes(n),
            self.state.v.nodes(n),
            self.st.kv[0].nodes(n),
        );
        let mut rh = 0.0_f64;
        for (y, fy) in x.iter().chain(v).zip(v.iter().chain(a)) {
            rh = rh.max(fy.abs() / y.abs().max(threshold));
        }
        let (q, p, pdot) = (&self.state.q, &self.state.p, &self.st.kp[0]);
        for (k, &peak) in self.tl.body.peak.iter().enumerate() {
            for (y, fy) in [(q[k], p[k]), (p[k], pdot[k])] {
                rh = rh.max((peak * fy).abs() / (peak * y).abs().max(threshold));
            }
        }
        rh
    }

    fn try_step(&mut self, t: f64, h: f64) -> LastPass {
        for s in 1..7 {
            self.form(s, h);
            let at = if s == 6 {
                StageState::New
            } else {
                StageState::Stage
            };
            self.evaluate(s, t + C[s] * h, at);
        }
        let n = self.tl.n;
        let (kx, kv) = lip_stages(&self.state, &self.st);
        let start = [self.state.x.all(), self.state.v.all()];
        let new = [self.st.xn.all(), self.st.kx[6].all()];
        let tol = (self.p.rtol, self.p.atol);
        let (lip, lip_nan, finite) = error_norm(self.p.isa, n, h, tol, start, new, kx, kv);
        let (modal, modal_nan) = self.modal_error(h);
        let modal_finite = all_finite(&self.st.qn) && all_finite(&self.st.kq[6]);
        LastPass {
            err: if lip_nan || modal_nan {
                f64::NAN
            } else {
                lip.max(modal)
            },
            finite: finite && modal_finite,
        }
    }

    fn new_state_error(&self, t_new: f64) -> Option<Error> {
        let n = self.tl.n;
        let (x, v) = (self.st.xn.nodes(n), self.st.kx[6].nodes(n));
        if !(all_finite(x) && all_finite(v)) {
            return Some(non_finite_error(t_new, x, v));
        }
        let modal = self.st.qn.iter().chain(&self.st.kq[6]);
        modal
            .enumerate()
            .find(|(_, a)| !a.is_finite())
            .map(|(k, &value)| Error::NonFinite {
                t: t_new,
                node: k % self.st.qn.len().max(1),
                quantity: "body modal coordinate",
                value,
            })
    }

    fn powers(&self) -> &[(f64, f64); 7] {
        &self.pw
    }

    fn push_new(&mut self, sink: &mut Sink<'_>, ts: f64, energy: (f64, f64)) {
        let n = self.tl.n;
        let lip = [self.st.xn.nodes(n), self.st.kx[6].nodes(n)];
        sink.push_two_layer_at(self.tl, ts, lip, [&self.st.qn, &self.st.kq[6]], energy);
    }

    fn push_interpolated(
        &mut self,
        sink: &mut Sink<'_>,
        ts: f64,
        h: f64,
        w: &[f64; 7],
        energy: (f64, f64),
    ) {
        let n = self.tl.n;
        let (state, st, at) = (&self.state, &self.st, &mut self.interp);
        let (kx, kv) = lip_stages(state, st);
        let (x, v) = (state.x.all(), state.v.all());
        interpolate(
            self.p.isa,
            n,
            h,
            w,
            x,
            v,
            kx,
            kv,
            at.x.all_mut(),
            at.v.all_mut(),
        );
        let (kq, kp) = modal_stages(state, st);
        for k in 0..self.tl.modes() {
            let (mut sq, mut sp) = (0.0, 0.0);
            for j in 0..7 {
                sq += w[j] * kq[j][k];
                sp += w[j] * kp[j][k];
            }
            at.q[k] = state.q[k] + h * sq;
            at.p[k] = state.p[k] + h * sp;
        }
        let lip = [at.x.nodes(n), at.v.nodes(n)];
        sink.push_two_layer_at(self.tl, ts, lip, [&at.q, &at.p], energy);
    }

    fn accept(&mut self) {
        let (state, st) = (&mut self.state, &mut self.st);
        std::mem::swap(&mut state.x, &mut st.xn);
        std::mem::swap(&mut state.v, &mut st.kx[6]);
        st.kv.swap(0, 6);
        std::mem::swap(&mut state.q, &mut st.qn);
        std::mem::swap(&mut state.p, &mut st.kq[6]);
        st.kp.swap(0, 6);
        self.pw[0] = self.pw[6];
    }
}

/// Run the whole interval; returns (accepted, rejected) steps.
pub(in crate::dynamics::integrate) fn run(
    p: &Prepared<'_>,
    tl: &TwoLayer,
    sink: &mut Sink<'_>,
) -> Result<(usize, usize)> {
    with_kernel!(p.problem.friction, k => {
        if p.energy {
            drive(p, &mut TwoLayerStepper::<_, true>::new(p, tl, k), sink)
        } else {
            drive(p, &mut TwoLayerStepper::<_, false>::new(p, tl, k), sink)
        }
    })
}
