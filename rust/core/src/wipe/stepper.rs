//! A wipe run kept between chunks: the validated integrator and the exact state, built once
//! per run, advanced chunk by chunk (cancellable, its buffers checked before they are
//! allocated), and the streamed reductions fed with each chunk's samples.
//!
//! A chunk is integrated in blocks of a few milliseconds with the cancel token polled between
//! them; the state is committed only when the whole chunk is done, so a cancelled chunk
//! leaves the stepper where the last completed one left it (and the caller can save it).
//! Blocks, like chunks, never change the numbers (see the module notes of [`super`]).
use crate::alloc;
use crate::cancel::{self, Cancel};
use crate::error::{Error, Result};

use super::strokes::{FinishedStrokes, StrokeAccumulator, StrokeClock};
use super::welch::WelchAccumulator;
use super::{WipeChunk, WipeIntegrator, WipeMotion, WipeState};

/// Node-steps per cancellable block: about 20 ms of RK4 at 10 ns per node-step.
const BLOCK_NODE_STEPS: u64 = 1 << 21;

const CHUNK_HINT: &str = "use a smaller chunk (simulate_wipe(chunk=...)), record fewer nodes \
     (record=...), a lower sample_rate, or stream to a store (store=...)";

/// A run's integrator and its state between chunks.
#[derive(Debug, Clone)]
pub struct WipeStepper {
    integrator: WipeIntegrator,
    state: WipeState,
}

impl WipeStepper {
    /// A stepper at `state` (`WipeState::at_rest` for a new run, a checkpoint's to resume).
    pub fn new(integrator: WipeIntegrator, state: WipeState) -> Result<WipeStepper> {
        let n = integrator.problem.radius.len();
        let modes = integrator.body_modes();
        let lengths = [
            ("x", &state.x, n),
            ("v", &state.v, n),
            ("q", &state.q, modes),
            ("p", &state.p, modes),
        ];
        for (name, v, expected) in lengths {
            if v.len() != expected {
                return Err(Error::LengthMismatch {
                    name,
                    got: v.len(),
                    expected,
                });
            }
        }
        Ok(WipeStepper { integrator, state })
    }

    /// The integrator.
    pub fn integrator(&self) -> &WipeIntegrator {
        &self.integrator
    }

    /// The exact state after the last completed chunk.
    pub fn state(&self) -> &WipeState {
        &self.state
    }

    fn start_angle(&self) -> f64 {
        match &self.integrator.problem.motion {
            WipeMotion::Sinusoidal { start, .. } | WipeMotion::Table { start, .. } => *start,
        }
    }

    /// Rows the next `samples` produce: one more from `t = 0`, whose sample (at rest, at the
    /// inner reversal) leads the first chunk.
    pub fn rows_for(&self, samples: usize) -> usize {
        samples + usize::from(self.state.step == 0)
    }

    /// Check that a chunk of `samples` fits in memory before anything is allocated.
    pub fn check_chunk(&self, samples: usize) -> Result<()> {
        let rows = self.rows_for(samples);
        let cols = self.integrator.record().len();
        // t, theta, omega, and x, v (and the body's, with one) of every recorded node.
        let per_node = if self.integrator.two_layer().is_some() {
            4
        } else {
            2
        };
        let per_row = cols.saturating_mul(per_node).saturating_add(3);
        alloc::check(
            "the wipe chunk's samples",
            rows,
            per_row.saturating_mul(8),
            CHUNK_HINT,
        )
    }

    /// Advance by `samples` output samples; the returned chunk starts with the `t = 0`
    /// sample when the stepper is at `t = 0`. On any error (cancelled, non-finite) the
    /// stepper stays at the last completed chunk.
    pub fn advance(&mut self, samples: usize, cancel: Option<&Cancel>) -> Result<WipeChunk> {
        self.check_chunk(samples)?;
        let rows = self.rows_for(samples);
        let cols = self.integrator.record().len();
        let body_cols = if self.integrator.two_layer().is_some() {
            cols
        } else {
            0
        };
        let mut out = WipeChunk {
            t: reserve(rows)?,
            theta: reserve(rows)?,
            omega: reserve(rows)?,
            x: reserve(rows * cols)?,
            v: reserve(rows * cols)?,
            body_x: reserve(rows * body_cols)?,
            body_v: reserve(rows * body_cols)?,
        };
        let mut state = self.state.clone();
        if state.step == 0 {
            out.t.push(0.0);
            out.theta.push(self.start_angle());
            out.omega.push(0.0);
            for &i in self.integrator.record() {
                out.x.push(state.x[i]);
                out.v.push(state.v[i]);
            }
            self.integrator.push_body(&state, &mut out);
        }
        let cost = self.integrator.node_cost() as u64;
        let per_sample = self
            .integrator
            .steps_per_sample()
            .saturating_mul(cost.max(1));
        let block = (BLOCK_NODE_STEPS / per_sample.max(1)).max(1) as usize;
        let mut done = 0;
        while done < samples {
            cancel::poll(
                cancel,
                "simulate_wipe (samples)",
                done as u64,
                samples as u64,
            )?;
            let m = block.min(samples - done);
            let part = self.integrator.advance(&mut state, m)?;
            out.t.extend_from_slice(&part.t);
            out.theta.extend_from_slice(&part.theta);
            out.omega.extend_from_slice(&part.omega);
            out.x.extend_from_slice(&part.x);
            out.v.extend_from_slice(&part.v);
            out.body_x.extend_from_slice(&part.body_x);
            out.body_v.extend_from_slice(&part.body_v);
            done += m;
        }
        self.state = state;
        Ok(out)
    }
}

fn reserve(len: usize) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| Error::TooLarge {
        what: "the wipe chunk's samples",
        bytes: len as f64 * 8.0,
        limit: alloc::limit() as f64,
        hint: CHUNK_HINT,
    })?;
    Ok(v)
}

/// The streamed reductions of a run: per-stroke statistics and the running spectrum, each
/// optional.
#[derive(Debug, Clone)]
pub struct WipeReducer {
    /// Per-stroke statistics, if kept.
    pub strokes: Option<StrokeAccumulator>,
    /// The running Welch spectrum, if kept.
    pub welch: Option<WelchAccumulator>,
    columns: usize,
}

impl WipeReducer {
    /// Reductions of `columns` recorded nodes: strokes counted on `clock` (None: none), a
    /// spectrum of `nperseg`-sample segments (0: none) at `sample_rate`.
    pub fn new(
        columns: usize,
        clock: Option<StrokeClock>,
        nperseg: usize,
        sample_rate: f64,
    ) -> Result<WipeReducer> {
        let strokes = clock
            .map(|c| StrokeAccumulator::new(c, columns))
            .transpose()?;
        let welch = if nperseg == 0 {
            None
        } else {
            Some(WelchAccumulator::new(nperseg, columns, sample_rate)?)
        };
        Ok(WipeReducer {
            strokes,
            welch,
            columns,
        })
    }

    /// Recorded columns.
    pub fn columns(&self) -> usize {
        self.columns
    }

    /// Feed a chunk's samples (`x` row-major `[t.len(), columns]`); returns the strokes it
    /// finished.
    pub fn update(&mut self, t: &[f64], x: &[f64]) -> Result<FinishedStrokes> {
        if x.len() != t.len() * self.columns {
            return Err(Error::LengthMismatch {
                name: "chunk x",
                got: x.len(),
                expected: t.len() * self.columns,
            });
        }
        let mut done = FinishedStrokes::default();
        if let Some(acc) = self.strokes.as_mut() {
            acc.update(t, x, &mut done);
        }
        if let Some(w) = self.welch.as_mut() {
            w.update(x);
        }
        Ok(done)
    }
}
