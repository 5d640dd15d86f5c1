//! Fixed-step classic RK4 of the two-layer blade ([`crate::dynamics::two_layer`]), fused as
//! the chain's ([`super::rk4`]): each of the four passes evaluates one stage over the lip nodes
//! one SIMD vector at a time (friction, lip springs and dampers, the body's pull `Phi u`, and
//! the body force `Phi^T h` into stripes) and writes the next stage's lip state and the running
//! sums in the same sweep; the body's modal coordinates follow with the same RK4 weights. No
//! allocation per step; compiled per instruction set, the same bits on every one.
use crate::cancel;
use crate::dynamics::chain::{cut, ld, padded_len, st, NodeBuf};
use crate::dynamics::friction::{with_kernel, Mu};
use crate::dynamics::two_layer::{for_blocks, lip_vector, take_force, Pull, StageView, TwoLayer};
use crate::error::Result;
use crate::kernels::isa::dispatch_kernel;
use crate::kernels::lanes::Lanes;

use super::rk4::all_finite;
use super::{non_finite_error, poll_block, Prepared, Sink};

/// The lip's work arrays (padded): two stage states, the stage sums, and (energy) the stage
/// power sums and the per-node work and dissipation (per unit lip mass).
pub(crate) struct LipBufs {
    xa: NodeBuf,
    va: NodeBuf,
    xb: NodeBuf,
    vb: NodeBuf,
    ax: NodeBuf,
    av: NodeBuf,
    pw: NodeBuf,
    pd: NodeBuf,
    wf: NodeBuf,
    wd: NodeBuf,
}

/// The body's two modal stage states and their sums.
pub(crate) struct ModalStages {
    qa: Vec<f64>,
    pa: Vec<f64>,
    qb: Vec<f64>,
    pb: Vec<f64>,
    sq: Vec<f64>,
    sp: Vec<f64>,
}

/// The body's work of a stage: the body force and accelerations, the pull (modal `u` and
/// nodal `g`, `gv`) and the tie's nodal pull on the body `h`; and (energy) the stage sum of
/// the modal damping power and its integral.
pub(crate) struct ModalBufs {
    force: Vec<f64>,
    pdot: Vec<f64>,
    u: Vec<f64>,
    stripes: Vec<f64>,
    g: NodeBuf,
    gv: NodeBuf,
    h: NodeBuf,
    power: f64,
    work: f64,
}

/// Every work buffer of a two-layer run (allocated once).
pub(crate) struct Buffers {
    lip: LipBufs,
    stages: ModalStages,
    body: ModalBufs,
}

impl Buffers {
    pub(crate) fn new(n: usize, modes: usize) -> Buffers {
        let z = || NodeBuf::zeros(n);
        let m = || vec![0.0; modes];
        Buffers {
            lip: LipBufs {
                xa: z(),
                va: z(),
                xb: z(),
                vb: z(),
                ax: z(),
                av: z(),
                pw: z(),
                pd: z(),
                wf: z(),
                wd: z(),
            },
            stages: ModalStages {
                qa: m(),
                pa: m(),
                qb: m(),
                pb: m(),
                sq: m(),
                sp: m(),
            },
            body: ModalBufs {
                force: m(),
                pdot: m(),
                u: m(),
                stripes: vec![0.0; 8 * modes],
                g: z(),
                gv: z(),
                h: z(),
                power: 0.0,
                work: 0.0,
            },
        }
    }

    /// Work done by friction and dissipated by every damper so far (J).
    pub(crate) fn energy(&self, tl: &TwoLayer) -> (f64, f64) {
        let n = tl.n;
        let m = &tl.model.lip_mass;
        let sum = |a: &NodeBuf| -> f64 { a.nodes(n).iter().zip(m).map(|(w, m)| w * m).sum() };
        (sum(&self.lip.wf), sum(&self.lip.wd) + self.body.work)
    }
}

/// The lip and modal body state of a run.
pub(crate) struct State {
    pub x: NodeBuf,
    pub v: NodeBuf,
    pub q: Vec<f64>,
    pub p: Vec<f64>,
}

/// Stage 1 over the lip: accelerations at `(x, v)`; next stage `(x + hc v, v + hc a)`; the
/// sums start; the body's pull and force as the nodes go ([`for_blocks`]).
#[inline(always)]
fn pass1<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    s: &StageView<'_>,
    hc: f64,
    b: &mut LipBufs,
    pull: &mut Pull<'_>,
) {
    let n = s.tl.n;
    let (x, v) = (s.x, s.v);
    let (xn, vn) = (b.xa.all_mut(), b.va.all_mut());
    let (ax, av) = (b.ax.all_mut(), b.av.all_mut());
    let (pw, pd) = (b.pw.all_mut(), b.pd.all_mut());
    cut!(n => x, v; xn, vn, ax, av, pw, pd);
    let h = V::splat(hc);
    macro_rules! body {
        ($j:expr, $g:expr, $gv:expr) => {{
            let j = $j;
            // SAFETY: `s`'s arrays are padded for n nodes.
            let lv = unsafe { lip_vector::<V, M, E>(law, s, j, $g, $gv) };
            st!(V, lv.h, pull.h, j);
            let (xi, vi) = (ld!(V, x, j), ld!(V, v, j));
            st!(V, h.fma(vi, xi), xn, j);
            st!(V, h.fma(lv.a, vi), vn, j);
            st!(V, vi, ax, j);
            st!(V, lv.a, av, j);
            if E {
                st!(V, lv.power_friction, pw, j);
                st!(V, lv.power_damping, pd, j);
            }
        }};
    }
    for_blocks!(V, E, s.tl, pull, body);
}

/// The running sums of a step (mutable borrows of [`LipBufs`]' sum arrays).
struct Sums<'a> {
    ax: &'a mut [f64],
    av: &'a mut [f64],
    pw: &'a mut [f64],
    pd: &'a mut [f64],
}

/// Stages 2 and 3 over the lip: accelerations at the stage `(s.x, s.v)`; next stage
/// `(x + hc vs, v + hc a)` into `(xn, vn)`; sums `+= 2 (vs, a)`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pass23<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    s: &StageView<'_>,
    hc: f64,
    x: &[f64],
    v: &[f64],
    xn: &mut [f64],
    vn: &mut [f64],
    sums: &mut Sums<'_>,
    pull: &mut Pull<'_>,
) {
    let n = s.tl.n;
    let vs = s.v;
    let Sums { ax, av, pw, pd } = sums;
    let (ax, av, pw, pd): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]) = (ax, av, pw, pd);
    cut!(n => x, v, vs; xn, vn, ax, av, pw, pd);
    let h = V::splat(hc);
    let two = V::splat(2.0);
    macro_rules! body {
        ($j:expr, $g:expr, $gv:expr) => {{
            let j = $j;
            // SAFETY: as in pass1.
            let lv = unsafe { lip_vector::<V, M, E>(law, s, j, $g, $gv) };
            st!(V, lv.h, pull.h, j);
            let vsi = ld!(V, vs, j);
            st!(V, h.fma(vsi, ld!(V, x, j)), xn, j);
            st!(V, h.fma(lv.a, ld!(V, v, j)), vn, j);
            st!(V, two.fma(vsi, ld!(V, ax, j)), ax, j);
            st!(V, two.fma(lv.a, ld!(V, av, j)), av, j);
            if E {
                st!(V, two.fma(lv.power_friction, ld!(V, pw, j)), pw, j);
                st!(V, two.fma(lv.power_damping, ld!(V, pd, j)), pd, j);
            }
        }};
    }
    for_blocks!(V, E, s.tl, pull, body);
}

/// Stage 4 over the lip: accelerations at the stage `(s.x, s.v)`; `x += h6 (ax + vs)`,
/// `v += h6 (av + a)`, the work likewise. Returns whether every new lane is finite.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pass4<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    s: &StageView<'_>,
    h6: f64,
    x: &mut [f64],
    v: &mut [f64],
    [ax, av, pw, pd]: [&[f64]; 4],
    [wf, wd]: [&mut [f64]; 2],
    pull: &mut Pull<'_>,
) -> bool {
    let n = s.tl.n;
    let vs = s.v;
    cut!(n => vs, ax, av, pw, pd; x, v, wf, wd);
    let h = V::splat(h6);
    let zero = V::splat(0.0);
    let mut bad = zero;
    macro_rules! body {
        ($j:expr, $g:expr, $gv:expr) => {{
            let j = $j;
            // SAFETY: as in pass1.
            let lv = unsafe { lip_vector::<V, M, E>(law, s, j, $g, $gv) };
            st!(V, lv.h, pull.h, j);
            let vsi = ld!(V, vs, j);
            let xnew = h.fma(ld!(V, ax, j).add(vsi), ld!(V, x, j));
            let vnew = h.fma(ld!(V, av, j).add(lv.a), ld!(V, v, j));
            st!(V, xnew, x, j);
            st!(V, vnew, v, j);
            bad = vnew.fma(zero, xnew.fma(zero, bad));
            if E {
                let f = lv.power_friction.add(ld!(V, pw, j));
                st!(V, h.fma(f, ld!(V, wf, j)), wf, j);
                let d = lv.power_damping.add(ld!(V, pd, j));
                st!(V, h.fma(d, ld!(V, wd, j)), wd, j);
            }
        }};
    }
    for_blocks!(V, E, s.tl, pull, body);
    !bad.any_nan()
}

/// `out = base + hc rate` over the modes.
fn advance(base: &[f64], hc: f64, rate: &[f64], out: &mut [f64]) {
    for ((o, &b), &r) in out.iter_mut().zip(base).zip(rate) {
        *o = hc.mul_add(r, b);
    }
}

/// The body's side of a pass at modal state `(q, p)`: its pull `u` is set here, the rest is
/// filled as the pass goes.
fn pull_at<'a>(tl: &TwoLayer, q: &[f64], p: &'a [f64], mb: &'a mut ModalBufs) -> Pull<'a> {
    tl.pull(q, p, &mut mb.u);
    let len = crate::dynamics::chain::padded_len(tl.n);
    Pull {
        u: &mb.u,
        p,
        g: &mut mb.g.all_mut()[..len],
        gv: &mut mb.gv.all_mut()[..len],
        h: &mut mb.h.all_mut()[..len],
        stripes: &mut mb.stripes,
    }
}

/// After a stage's lip pass: the body force from the stripes and the modal accelerations at
/// `(q, p)`.
fn stage_accel(tl: &TwoLayer, q: &[f64], p: &[f64], mb: &mut ModalBufs) {
    take_force(&mut mb.stripes, &mut mb.force);
    tl.body.accel(&mb.force, q, p, &mut mb.pdot);
}

/// Stage 1 of a step at the state: the lip pass from `(x, v)`, the body's accelerations,
/// the next modal stage `a` and the sums' start.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage1<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    tl: &TwoLayer,
    h2: f64,
    omega: f64,
    nm: &[f64],
    state: &State,
    b: &mut Buffers,
) {
    let len = padded_len(tl.n);
    let Buffers {
        lip,
        stages: ms,
        body: mb,
    } = b;
    let body = &tl.body;
    {
        let s = StageView {
            tl,
            omega,
            nm,
            x: &state.x.all()[..len],
            v: &state.v.all()[..len],
        };
        let mut pull = pull_at(tl, &state.q, &state.p, mb);
        pass1::<V, M, E>(law, &s, h2, lip, &mut pull);
    }
    stage_accel(tl, &state.q, &state.p, mb);
    advance(&state.q, h2, &state.p, &mut ms.qa);
    advance(&state.p, h2, &mb.pdot, &mut ms.pa);
    ms.sq.copy_from_slice(&state.p);
    ms.sp.copy_from_slice(&mb.pdot);
    if E {
        mb.power = body.damping_power(&state.p);
    }
}

/// Stage 2 (`from_a`: from stage a into b) or 3 (from b into a) of a step of `hc`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage23<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    tl: &TwoLayer,
    hc: f64,
    from_a: bool,
    omega: f64,
    nm: &[f64],
    state: &State,
    b: &mut Buffers,
) {
    let len = padded_len(tl.n);
    let Buffers {
        lip,
        stages: ms,
        body: mb,
    } = b;
    let body = &tl.body;
    let ModalStages {
        qa,
        pa,
        qb,
        pb,
        sq,
        sp,
    } = &mut *ms;
    let (qs, ps, qn, pn) = if from_a {
        (&*qa, &*pa, qb, pb)
    } else {
        (&*qb, &*pb, qa, pa)
    };
    {
        let LipBufs {
            xa,
            va,
            xb,
            vb,
            ax,
            av,
            pw,
            pd,
            ..
        } = &mut *lip;
        let ((xs, vs), (xn, vn)) = if from_a {
            ((&*xa, &*va), (xb, vb))
        } else {
            ((&*xb, &*vb), (xa, va))
        };
        let s = StageView {
            tl,
            omega,
            nm,
            x: &xs.all()[..len],
            v: &vs.all()[..len],
        };
        let mut sums = Sums {
            ax: ax.all_mut(),
            av: av.all_mut(),
            pw: pw.all_mut(),
            pd: pd.all_mut(),
        };
        let mut pull = pull_at(tl, qs, ps, mb);
        pass23::<V, M, E>(
            law,
            &s,
            hc,
            state.x.all(),
            state.v.all(),
            xn.all_mut(),
            vn.all_mut(),
            &mut sums,
            &mut pull,
        );
    }
    stage_accel(tl, qs, ps, mb);
    advance(&state.q, hc, ps, qn);
    advance(&state.p, hc, &mb.pdot, pn);
    for k in 0..body.count() {
        sq[k] = 2.0_f64.mul_add(ps[k], sq[k]);
        sp[k] = 2.0_f64.mul_add(mb.pdot[k], sp[k]);
    }
    if E {
        mb.power = 2.0_f64.mul_add(body.damping_power(ps), mb.power);
    }
}

/// Stage 4 at stage a: the new state and (energy) the work. Returns whether it is finite.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage4<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    tl: &TwoLayer,
    h6: f64,
    omega: f64,
    nm: &[f64],
    state: &mut State,
    b: &mut Buffers,
) -> bool {
    let len = padded_len(tl.n);
    let Buffers {
        lip,
        stages: ms,
        body: mb,
    } = b;
    let body = &tl.body;
    let (qs, ps) = (&ms.qa, &ms.pa);
    let finite = {
        let LipBufs {
            xa,
            va,
            ax,
            av,
            pw,
            pd,
            wf,
            wd,
            ..
        } = &mut *lip;
        let s = StageView {
            tl,
            omega,
            nm,
            x: &xa.all()[..len],
            v: &va.all()[..len],
        };
        let mut pull = pull_at(tl, qs, ps, mb);
        pass4::<V, M, E>(
            law,
            &s,
            h6,
            state.x.all_mut(),
            state.v.all_mut(),
            [ax.all(), av.all(), pw.all(), pd.all()],
            [wf.all_mut(), wd.all_mut()],
            &mut pull,
        )
    };
    stage_accel(tl, qs, ps, mb);
    for k in 0..body.count() {
        state.q[k] = h6.mul_add(ms.sq[k] + ps[k], state.q[k]);
        state.p[k] = h6.mul_add(ms.sp[k] + mb.pdot[k], state.p[k]);
    }
    if E {
        let total = mb.power + body.damping_power(ps);
        mb.work = h6.mul_add(total, mb.work);
    }
    // Ghost and phantom lanes stay exactly zero (zero coefficients): `finite` is the nodes'.
    finite && all_finite(&state.q) && all_finite(&state.p)
}

/// One RK4 step of size `h`: `omega` and the padded per-lip-mass forces `nm` at `t`,
/// `t + h/2`, `t + h`. Returns whether the new state is finite.
#[inline(always)]
fn step_kernel<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    tl: &TwoLayer,
    h: f64,
    omega: [f64; 3],
    nm: [&[f64]; 3],
    state: &mut State,
    b: &mut Buffers,
) -> bool {
    let (h2, h6) = (0.5 * h, h / 6.0);
    stage1::<V, M, E>(law, tl, h2, omega[0], nm[0], state, b);
    stage23::<V, M, E>(law, tl, h2, true, omega[1], nm[1], state, b);
    stage23::<V, M, E>(law, tl, h, false, omega[1], nm[1], state, b);
    stage4::<V, M, E>(law, tl, h6, omega[2], nm[2], state, b)
}

dispatch_kernel! {
    pub(crate) fn step<M: Mu; const E: bool>(
        law: &M, tl: &TwoLayer, h: f64, omega: [f64; 3], nm: [&[f64]; 3],
        state: &mut State, b: &mut Buffers
    ) -> bool => step_kernel
}

impl State {
    /// The lip at `(x0, v0)` and the body at the modal projection of `(y0, w0)` (node values;
    /// empty: at rest).
    pub(crate) fn new(tl: &TwoLayer, x0: &[f64], v0: &[f64], y0: &[f64], w0: &[f64]) -> State {
        let nb = tl.modes();
        let modal = |y: &[f64]| -> Vec<f64> {
            if y.is_empty() {
                vec![0.0; nb]
            } else {
                tl.body.project(&tl.model.body_mass, y)
            }
        };
        State {
            x: NodeBuf::from_nodes(x0),
            v: NodeBuf::from_nodes(v0),
            q: modal(y0),
            p: modal(w0),
        }
    }
}

impl State {
    /// The lip at `(x, v)` and the body at the modal coordinates `(q, p)`, exactly (a state
    /// saved between the chunks of a wipe run).
    pub(crate) fn from_modal(x: &[f64], v: &[f64], q: &[f64], p: &[f64]) -> State {
        State {
            x: NodeBuf::from_nodes(x),
            v: NodeBuf::from_nodes(v),
            q: q.to_vec(),
            p: p.to_vec(),
        }
    }

    /// The error of a state that is not finite: the lip's lowest bad node, else the body's
    /// lowest bad mode.
    pub(crate) fn non_finite_error(&self, t: f64, n: usize) -> crate::error::Error {
        let (x, v) = (self.x.nodes(n), self.v.nodes(n));
        if all_finite(x) && all_finite(v) {
            let all = self.q.iter().chain(&self.p);
            if let Some((mode, &value)) = all.enumerate().find(|(_, a)| !a.is_finite()) {
                return crate::error::Error::NonFinite {
                    t,
                    node: mode % self.q.len().max(1),
                    quantity: "body modal coordinate",
                    value,
                };
            }
        }
        non_finite_error(t, x, v)
    }
}

/// Run the whole grid; returns the number of steps.
pub(super) fn run(p: &Prepared<'_>, tl: &TwoLayer, sink: &mut Sink<'_>) -> Result<usize> {
    with_kernel!(p.problem.friction, k => {
        if p.energy {
            run_law::<_, true>(p, tl, k, sink)
        } else {
            run_law::<_, false>(p, tl, k, sink)
        }
    })
}

fn run_law<M: Mu, const E: bool>(
    p: &Prepared<'_>,
    tl: &TwoLayer,
    law: &M,
    sink: &mut Sink<'_>,
) -> Result<usize> {
    let prob = p.problem;
    let n = tl.n;
    let h = p.dt;
    let mut state = State::new(tl, &prob.x0, &prob.v0, &prob.body_x0, &prob.body_v0);
    let mut b = Buffers::new(n, tl.modes());
    let constant = prob.normal_force.is_constant();
    let [mut nm0, mut nmh, mut nm1] = [(); 3].map(|_| NodeBuf::zeros(n));
    let forces_at = |t: f64, out: &mut NodeBuf| {
        prob.normal_force
            .eval_per_node(t, &tl.inv_mass, out.nodes_mut(n))
    };
    forces_at(0.0, &mut nm0);
    let energy = |b: &Buffers| if E { b.energy(tl) } else { (0.0, 0.0) };
    sink.push_two_layer(tl, 0.0, &state, (0.0, 0.0));
    let total = p.samples * p.stride;
    let block = poll_block(n);
    let (mut until_poll, mut until_sample) = (0usize, p.stride);
    let mut om0 = prob.omega.at(0.0);
    for k in 0..total {
        if until_poll == 0 {
            cancel::poll(p.cancel, "simulate (rk4 steps)", k as u64, total as u64)?;
            until_poll = block;
        }
        until_poll -= 1;
        let t = k as f64 * h;
        let (th, t1) = (t + 0.5 * h, (k + 1) as f64 * h);
        let omega = [om0, prob.omega.at(th), prob.omega.at(t1)];
        if !constant {
            forces_at(th, &mut nmh);
            forces_at(t1, &mut nm1);
        }
        let nm = if constant {
            [nm0.all(), nm0.all(), nm0.all()]
        } else {
            [nm0.all(), nmh.all(), nm1.all()]
        };
        if !step::<M, E>(p.isa, law, tl, h, omega, nm, &mut state, &mut b) {
            return Err(state.non_finite_error(t1, n));
        }
        if !constant {
            std::mem::swap(&mut nm0, &mut nm1);
        }
        om0 = omega[2];
        until_sample -= 1;
        if until_sample == 0 {
            until_sample = p.stride;
            let ts = p.sample_time((k + 1) / p.stride);
            sink.push_two_layer(tl, ts, &state, energy(&b));
        }
    }
    Ok(total)
}
