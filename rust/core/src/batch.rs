//! Many contact solves at once (many screen profiles for one blade), in parallel with rayon.
//! Each solve is independent and runs on its own solver, so the results are bit-identical to
//! solving each profile alone, whatever the thread count.
use rayon::prelude::*;

use crate::contact::{BladeSpec, ContactSolution, ContactSolver};
use crate::error::{check_finite_slice, Error, Result};
use crate::parallel::with_threads;
use crate::profile::{initial_gap, ScreenShape};

/// How each row of a batch of screens is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScreenKind {
    /// Curvature along the blade line (1/m) per node.
    Curvature,
    /// Screen heights (m) per node.
    Heights,
}

/// Results of a batch, row-major (`profiles × n_nodes`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactBatch {
    pub n_profiles: usize,
    pub n_nodes: usize,
    pub force: Vec<f64>,
    pub pressure: Vec<f64>,
    pub deflection: Vec<f64>,
    pub initial_gap: Vec<f64>,
    pub in_contact: Vec<bool>,
    pub iterations: Vec<usize>,
}

/// One solved profile: the solution and its initial gap.
type Solved = (ContactSolution, Vec<f64>);

/// Profiles per rayon task: large enough to amortise the solver set-up, small enough to
/// balance two or more threads.
const CHUNK: usize = 16;

/// Solve the contact of one blade (pre-curvature per node, pushed at `attachment` with
/// `load`) on each of `screens.len() / n_nodes` screen profiles. `threads = None` uses
/// rayon's global pool; `Some(k)` a pool of `k` threads. The first failing profile (lowest
/// index) is reported.
pub fn solve_contact_many(
    blade: &BladeSpec,
    precurvature: &[f64],
    screens: &[f64],
    kind: ScreenKind,
    load: f64,
    attachment: f64,
    threads: Option<usize>,
) -> Result<ContactBatch> {
    let template = ContactSolver::new(blade, attachment)?;
    let n = blade.n_nodes;
    check_finite_slice("precurvature", precurvature, n)?;
    if screens.is_empty() || !screens.len().is_multiple_of(n) {
        return Err(Error::LengthMismatch {
            name: "screens (profiles × n_nodes)",
            got: screens.len(),
            expected: n * (screens.len() / n).max(1),
        });
    }
    let m = screens.len() / n;
    let s_a = attachment * blade.length;
    // Each task solves CHUNK consecutive profiles on its own copy of the assembled solver.
    let solve_chunk = |c: usize| -> Result<Vec<Solved>> {
        let mut solver = template.clone();
        (c * CHUNK..((c + 1) * CHUNK).min(m))
            .map(|p| {
                let row = &screens[p * n..(p + 1) * n];
                let shape = match kind {
                    ScreenKind::Curvature => ScreenShape::Curvature(row),
                    ScreenKind::Heights => ScreenShape::Heights(row),
                };
                let wrap = |e: Error| Error::InProfile {
                    index: p,
                    source: Box::new(e),
                };
                let gap = initial_gap(blade.length, precurvature, shape, s_a).map_err(wrap)?;
                let mut out = ContactSolution::default();
                solver.solve_into(&gap, load, &mut out).map_err(wrap)?;
                Ok((out, gap))
            })
            .collect()
    };
    let run = || -> Vec<Result<Vec<Solved>>> {
        (0..m.div_ceil(CHUNK))
            .into_par_iter()
            .map(solve_chunk)
            .collect()
    };
    let chunks = with_threads(threads, run)?;
    let mut batch = ContactBatch {
        n_profiles: m,
        n_nodes: n,
        ..ContactBatch::default()
    };
    for chunk in chunks {
        for (out, gap) in chunk? {
            batch.force.extend_from_slice(&out.force);
            batch.pressure.extend_from_slice(&out.pressure);
            batch.deflection.extend_from_slice(&out.deflection);
            batch.in_contact.extend_from_slice(&out.in_contact);
            batch.initial_gap.extend_from_slice(&gap);
            batch.iterations.push(out.iterations);
        }
    }
    Ok(batch)
}
