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
    // Each task solves CHUNK consecutive profiles on its own copy of the assembled solver,
    // into flat rows of its own; the rows are then laid end to end in profile order.
    let solve_chunk = |c: usize| -> Result<ContactBatch> {
        let mut solver = template.clone();
        let mut out = ContactSolution::default();
        let profiles = c * CHUNK..((c + 1) * CHUNK).min(m);
        let rows = profiles.len() * n;
        let mut part = ContactBatch {
            n_profiles: profiles.len(),
            n_nodes: n,
            force: Vec::with_capacity(rows),
            pressure: Vec::with_capacity(rows),
            deflection: Vec::with_capacity(rows),
            initial_gap: Vec::with_capacity(rows),
            in_contact: Vec::with_capacity(rows),
            iterations: Vec::with_capacity(profiles.len()),
        };
        for p in profiles {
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
            solver.solve_into(&gap, load, &mut out).map_err(wrap)?;
            part.force.extend_from_slice(&out.force);
            part.pressure.extend_from_slice(&out.pressure);
            part.deflection.extend_from_slice(&out.deflection);
            part.in_contact.extend_from_slice(&out.in_contact);
            part.initial_gap.extend_from_slice(&gap);
            part.iterations.push(out.iterations);
        }
        Ok(part)
    };
    let run = || -> Vec<Result<ContactBatch>> {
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
    for part in chunks {
        let part = part?;
        batch.force.extend_from_slice(&part.force);
        batch.pressure.extend_from_slice(&part.pressure);
        batch.deflection.extend_from_slice(&part.deflection);
        batch.in_contact.extend_from_slice(&part.in_contact);
        batch.initial_gap.extend_from_slice(&part.initial_gap);
        batch.iterations.extend_from_slice(&part.iterations);
    }
    Ok(batch)
}
