//! The step loop of a wipe chunk, shared by both models: the motion and the arc forces at
//! `t_k`, `t_k + dt/2`, `t_{k+1}` of every step, the cancel token polled between blocks of
//! steps, a sample every `steps_per_sample` steps. What a step does and what a sample records
//! is the model's ([`ChainRun`]: the paper's chain, [`rk4::step`]; [`TwoLayerRun`]: the lip
//! tip on the modal body, [`rk4_two_layer::step`], the very kernels `simulate` runs).
use crate::cancel::{self, Cancel};
use crate::dynamics::chain::{NodeBuf, NodeConsts};
use crate::dynamics::friction::{with_kernel, Mu};
use crate::dynamics::integrate::{non_finite_error, poll_block, rk4, rk4_two_layer};
use crate::dynamics::two_layer::TwoLayer;
use crate::error::Result;
use crate::kernels::isa::Isa;

use super::{ArcForces, WipeChunk, WipeIntegrator, WipeState};

/// A model's state through a chunk.
trait Model {
    /// One RK4 step of size `h` ending at `t1`: `omega` and the padded per-mass forces at its
    /// start, middle and end. A state that is not finite is an error at `t1`.
    fn step(&mut self, h: f64, omega: [f64; 3], nm: [&[f64]; 3], t1: f64) -> Result<()>;
    /// Append the recorded nodes' values to `out`.
    fn record(&mut self, nodes: &[usize], out: &mut WipeChunk);
    /// Write the state after the chunk into `state` (all but the step count).
    fn commit(&self, state: &mut WipeState);
}

/// How the arc forces become forces per unit mass: one mass for every node (the chain), or
/// one per node (the two-layer lip, `1 / (m_l w_i)`).
#[derive(Clone, Copy)]
enum Scale<'a> {
    Uniform(f64),
    PerNode(&'a [f64]),
}

impl Scale<'_> {
    fn eval(self, forces: &ArcForces, theta: f64, out: &mut [f64]) {
        match self {
            Scale::Uniform(s) => forces.eval_into(theta, s, out),
            Scale::PerNode(s) => forces.eval_per_node(theta, s, out),
        }
    }
}

/// The paper's chain on a fixed body.
struct ChainRun<'a, M> {
    law: &'a M,
    isa: Isa,
    nc: NodeConsts,
    x: NodeBuf,
    v: NodeBuf,
    b: rk4::Buffers,
    n: usize,
}

impl<M: Mu> Model for ChainRun<'_, M> {
    fn step(&mut self, h: f64, omega: [f64; 3], nm: [&[f64]; 3], t1: f64) -> Result<()> {
        let (x, v) = (self.x.all_mut(), self.v.all_mut());
        let finite = rk4::step::<M, false>(
            self.isa,
            self.law,
            &self.nc,
            h,
            omega,
            nm,
            x,
            v,
            &mut self.b,
        );
        if finite {
            Ok(())
        } else {
            Err(non_finite_error(
                t1,
                self.x.nodes(self.n),
                self.v.nodes(self.n),
            ))
        }
    }

    fn record(&mut self, nodes: &[usize], out: &mut WipeChunk) {
        let (xn, vn) = (self.x.nodes(self.n), self.v.nodes(self.n));
        for &i in nodes {
            out.x.push(xn[i]);
            out.v.push(vn[i]);
        }
    }

    fn commit(&self, state: &mut WipeState) {
        state.x.copy_from_slice(self.x.nodes(self.n));
        state.v.copy_from_slice(self.v.nodes(self.n));
    }
}

/// The lip tip on the body, the body in its kept modes.
struct TwoLayerRun<'a, M> {
    law: &'a M,
    isa: Isa,
    tl: &'a TwoLayer,
    state: rk4_two_layer::State,
    b: rk4_two_layer::Buffers,
    /// The recorded nodes' body values of one sample.
    row: Vec<f64>,
}

impl<M: Mu> Model for TwoLayerRun<'_, M> {
    fn step(&mut self, h: f64, omega: [f64; 3], nm: [&[f64]; 3], t1: f64) -> Result<()> {
        let (law, tl) = (self.law, self.tl);
        let st = &mut self.state;
        if rk4_two_layer::step::<M, false>(self.isa, law, tl, h, omega, nm, st, &mut self.b) {
            Ok(())
        } else {
            Err(self.state.non_finite_error(t1, self.tl.n))
        }
    }

    fn record(&mut self, nodes: &[usize], out: &mut WipeChunk) {
        let n = self.tl.n;
        let (xn, vn) = (self.state.x.nodes(n), self.state.v.nodes(n));
        for &i in nodes {
            out.x.push(xn[i]);
            out.v.push(vn[i]);
        }
        self.row.resize(nodes.len(), 0.0);
        self.tl.body.nodal_at(&self.state.q, nodes, &mut self.row);
        out.body_x.extend_from_slice(&self.row);
        self.tl.body.nodal_at(&self.state.p, nodes, &mut self.row);
        out.body_v.extend_from_slice(&self.row);
    }

    fn commit(&self, state: &mut WipeState) {
        let n = self.tl.n;
        state.x.copy_from_slice(self.state.x.nodes(n));
        state.v.copy_from_slice(self.state.v.nodes(n));
        state.q.copy_from_slice(&self.state.q);
        state.p.copy_from_slice(&self.state.p);
    }
}

impl WipeIntegrator {
    /// Node-steps of the chain one step of this model costs (about): the two-layer step adds
    /// the body's pull and force per node and mode (3x a chain node-step with 12 modes). It
    /// sizes the blocks between cancel polls.
    pub(crate) fn node_cost(&self) -> usize {
        let n = self.problem.radius.len();
        n.saturating_mul(1 + self.body_modes() / 6)
    }

    /// Append the body's nodal displacement and velocity of `state` at the recorded nodes
    /// (nothing without a body).
    pub(crate) fn push_body(&self, state: &WipeState, out: &mut WipeChunk) {
        if let Some(tl) = &self.two_layer {
            let mut row = vec![0.0; self.record.len()];
            tl.body.nodal_at(&state.q, &self.record, &mut row);
            out.body_x.extend_from_slice(&row);
            tl.body.nodal_at(&state.p, &self.record, &mut row);
            out.body_v.extend_from_slice(&row);
        }
    }

    /// Advance a checked state (see [`WipeIntegrator::advance_with`]) with the model's kernels.
    pub(super) fn advance_checked(
        &self,
        state: &mut WipeState,
        samples: usize,
        cancel: Option<&Cancel>,
    ) -> Result<WipeChunk> {
        let prob = &self.problem;
        with_kernel!(prob.friction, law => match &self.two_layer {
            Some(tl) => {
                let mut run = TwoLayerRun {
                    law,
                    isa: self.isa,
                    tl,
                    state: rk4_two_layer::State::from_modal(&state.x, &state.v, &state.q, &state.p),
                    b: rk4_two_layer::Buffers::new(tl.n, tl.modes()),
                    row: Vec::new(),
                };
                self.drive(&mut run, Scale::PerNode(&tl.inv_mass), state, samples, cancel)
            }
            None => {
                let n = prob.radius.len();
                let mut run = ChainRun {
                    law,
                    isa: self.isa,
                    nc: NodeConsts::new(&self.chain, &prob.radius),
                    x: NodeBuf::from_nodes(&state.x),
                    v: NodeBuf::from_nodes(&state.v),
                    b: rk4::Buffers::new(n),
                    n,
                };
                self.drive(&mut run, Scale::Uniform(1.0 / self.chain.m), state, samples, cancel)
            }
        })
    }

    /// The step loop: `samples * steps_per_sample` steps of `model` from `state.step`, a sample
    /// after every `steps_per_sample`; `state` is written only when every step succeeded.
    fn drive<D: Model>(
        &self,
        model: &mut D,
        scale: Scale<'_>,
        state: &mut WipeState,
        samples: usize,
        cancel: Option<&Cancel>,
    ) -> Result<WipeChunk> {
        let prob = &self.problem;
        let n = prob.radius.len();
        let h = self.dt;
        let cols = self.record.len();
        let body_cols = if self.two_layer.is_some() { cols } else { 0 };
        let mut out = WipeChunk {
            t: Vec::with_capacity(samples),
            theta: Vec::with_capacity(samples),
            omega: Vec::with_capacity(samples),
            x: Vec::with_capacity(samples * cols),
            v: Vec::with_capacity(samples * cols),
            body_x: Vec::with_capacity(samples * body_cols),
            body_v: Vec::with_capacity(samples * body_cols),
        };
        // Forces per unit mass at the step's start, middle and end.
        let mut nm = [NodeBuf::zeros(n), NodeBuf::zeros(n), NodeBuf::zeros(n)];
        let k0 = state.step;
        let (theta0, mut om0) = prob.motion.at(k0 as f64 * h);
        scale.eval(&prob.forces, theta0, nm[0].nodes_mut(n));
        let total = samples as u64 * self.stride;
        let block = poll_block(self.node_cost());
        let mut until_poll = 0usize;
        for j in 0..samples as u64 {
            for s in 0..self.stride {
                if until_poll == 0 {
                    let done = j * self.stride + s;
                    cancel::poll(cancel, "wipe advance (steps)", done, total)?;
                    until_poll = block;
                }
                until_poll -= 1;
                let k = k0 + j * self.stride + s;
                let t = k as f64 * h;
                let (theta_h, omh) = prob.motion.at(t + 0.5 * h);
                let t1 = (k + 1) as f64 * h;
                let (theta_1, om1) = prob.motion.at(t1);
                scale.eval(&prob.forces, theta_h, nm[1].nodes_mut(n));
                scale.eval(&prob.forces, theta_1, nm[2].nodes_mut(n));
                model.step(
                    h,
                    [om0, omh, om1],
                    [nm[0].all(), nm[1].all(), nm[2].all()],
                    t1,
                )?;
                nm.swap(0, 2);
                om0 = om1;
            }
            let t = (k0 + (j + 1) * self.stride) as f64 * h;
            let (theta, omega) = prob.motion.at(t);
            out.t.push(t);
            out.theta.push(theta);
            out.omega.push(omega);
            model.record(&self.record, &mut out);
        }
        model.commit(state);
        state.step = k0 + total;
        Ok(out)
    }
}
