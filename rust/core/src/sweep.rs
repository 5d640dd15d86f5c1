//! Many designs at once: for each, the static contact and then the lip dynamics driven by
//! it, and optionally its metrics ([`DesignMetrics`]), in parallel with rayon. Designs are independent and each runs start to finish on one
//! thread, so every result is bit-identical to running that design alone, whatever the
//! thread count. A design that fails reports its error in its own slot; the others complete.
use rayon::prelude::*;

use crate::analysis;
use crate::cancel::{self, Cancel};
use crate::contact::batch::ScreenKind;
use crate::contact::profile::ScreenShape;
use crate::contact::{BladeSpec, ContactSolution, ContactSolver};
use crate::dynamics::body::Body;
use crate::dynamics::chain::LipParams;
use crate::dynamics::friction::FrictionLaw;
use crate::dynamics::integrate::{
    check_samples, output_layout, simulate, simulate_into, NormalForce, Options, Output, Problem,
    Schedule, Trajectory,
};
use crate::error::{check_non_negative, Error, Result};
use crate::parallel::with_threads;

/// One study point: blade and screen for the contact, lip and friction for the dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// The blade (length, EI, connector, foundation, nodes).
    pub blade: BladeSpec,
    /// Unloaded blade curvature per node (1/m).
    pub precurvature: Vec<f64>,
    /// Whether `screen` holds curvatures or heights.
    pub screen_kind: ScreenKind,
    /// Screen curvature (1/m) or heights (m) per node.
    pub screen: Vec<f64>,
    /// Arm load (N) and attachment point (fraction of the length from the heel).
    pub load: f64,
    /// Attachment point (fraction of the length from the heel).
    pub attachment: f64,
    /// Spindle to heel (m); node i is at `heel_radius + s_i`.
    pub heel_radius: f64,
    /// The lip's per-length mass, stiffness and damping.
    pub lip: LipParams,
    /// The friction law.
    pub friction: FrictionLaw,
    /// Wiper angular velocity (rad/s).
    pub omega: Schedule,
    /// Integration options (method, t_end, dt, sample rate, recorded nodes).
    pub options: Options,
    /// The body that carries the lip, held over the connector (`None`: the paper's chain);
    /// with one, `lip` is the lip tip and the metrics are of the lip tip's displacement.
    pub body: Option<Body>,
}

/// Per-design metrics computed in the core right after the run, with the definitions of
/// `wiperrs.sweep` / `wiperrs.analysis` (SI units). The heel is node 0, the centre node
/// `(n - 1) / 2` (the node nearest mid-length; the Python side records it as the centre) and
/// the tip node `n - 1`; "the second half" is the samples with `t >= t_last / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignMetrics {
    /// The heel, centre and tip node indices.
    pub nodes: [usize; 3],
    /// Peak-to-peak displacement over the second half at the heel, centre, tip (m).
    pub p2p: [f64; 3],
    /// RMS displacement over the second half (time-weighted trapezoid, mean not removed) at
    /// the heel, centre, tip (m).
    pub rms: [f64; 3],
    /// The blade's dominant frequency (Hz): the highest interpolated peak at or above 1 Hz of
    /// the mean amplitude spectrum of the heel, centre and tip displacements over the whole
    /// record (linear detrend, Hann window), as `wiperrs.sweep` computes it; NaN without a
    /// peak.
    pub dominant_frequency: f64,
    /// Heel settling time (s): when the heel displacement last leaves the band of 5 % of its
    /// peak deviation from its mean over the last tenth of the samples (linearly
    /// interpolated); the first sample time if it never leaves, NaN if it has not settled by
    /// the end.
    pub settling_time: f64,
}

/// The lower edge of the band searched for the dominant frequency (Hz), as `wiperrs.sweep`.
pub const DOMINANT_F_MIN: f64 = 1.0;

/// Settling band (fraction of the peak deviation), as `wiperrs.sweep.SETTLING_BAND`.
pub const SETTLING_BAND: f64 = 0.05;

impl DesignMetrics {
    /// The heel, centre and tip of a chain of `n` nodes.
    pub fn nodes_of(n: usize) -> [usize; 3] {
        [0, (n.max(1) - 1) / 2, n.max(1) - 1]
    }

    /// The metrics of sample times `t` (s, increasing), sampled at `sample_rate` (Hz), from
    /// the heel, centre and tip displacement histories `x[k]` (m, one value per sample).
    pub fn compute(
        nodes: [usize; 3],
        t: &[f64],
        x: [&[f64]; 3],
        sample_rate: f64,
    ) -> Result<DesignMetrics> {
        let half = t.last().copied().unwrap_or(0.0) / 2.0;
        let mut p2p = [0.0; 3];
        let mut rms = [0.0; 3];
        for k in 0..3 {
            p2p[k] = analysis::peak_to_peak(t, x[k], half)?;
            rms[k] = analysis::rms(t, x[k], half)?;
        }
        let spec = analysis::spectrum(&x, sample_rate)?;
        let heel = x[0];
        let tail = (0.9 * t.len() as f64) as usize;
        let reference = analysis::mean(&heel[tail..]);
        Ok(DesignMetrics {
            nodes,
            p2p,
            rms,
            dominant_frequency: analysis::dominant_frequency(&spec, DOMINANT_F_MIN),
            settling_time: analysis::settling_time(t, heel, SETTLING_BAND, reference),
        })
    }
}

/// How to run designs.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Compute [`DesignMetrics`] for each design (in the core, right after its run).
    pub metrics: bool,
    /// Keep each design's trajectory ([`DesignOutcome::trajectory`]); without it a design
    /// records only the heel, centre and tip displacements its metrics need, and holds them
    /// only while it computes them.
    pub keep_trajectory: bool,
    /// Stop once raised: no new design starts, running ones stop within milliseconds, and
    /// [`run_designs_with`] returns [`Error::Cancelled`] (progress in designs).
    pub cancel: Option<Cancel>,
}

impl Default for SweepOptions {
    /// Trajectories kept, no metrics, no cancellation (what [`run_designs`] does).
    fn default() -> Self {
        SweepOptions {
            metrics: false,
            keep_trajectory: true,
            cancel: None,
        }
    }
}

/// What one design gives: its contact solution, its trajectory (when kept) and its metrics
/// (when asked for).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOutcome {
    /// The static contact solution.
    pub contact: ContactSolution,
    /// The lip trajectory driven by it (`None` without [`SweepOptions::keep_trajectory`]).
    pub trajectory: Option<Trajectory>,
    /// The metrics (with [`SweepOptions::metrics`]).
    pub metrics: Option<DesignMetrics>,
}

/// Contact then dynamics for one design (trajectory kept, no metrics).
pub fn run_design(design: &DesignPoint) -> Result<DesignOutcome> {
    run_design_with(design, &SweepOptions::default())
}

/// Contact then dynamics for one design, then its metrics, as `options` asks.
pub fn run_design_with(design: &DesignPoint, options: &SweepOptions) -> Result<DesignOutcome> {
    let blade = &design.blade;
    let mut solver = ContactSolver::new(blade, design.attachment)?;
    check_non_negative("heel_radius", design.heel_radius)?;
    let shape = match design.screen_kind {
        ScreenKind::Curvature => ScreenShape::Curvature(&design.screen),
        ScreenKind::Heights => ScreenShape::Heights(&design.screen),
    };
    let mut contact = ContactSolution::default();
    solver.solve_screen(&design.precurvature, shape, design.load, &mut contact)?;
    let ds = blade.spacing();
    let n = blade.n_nodes;
    let problem = Problem {
        lip: design.lip,
        node_length: ds,
        friction: design.friction,
        radius: (0..n).map(|i| design.heel_radius + i as f64 * ds).collect(),
        normal_force: NormalForce::Constant(contact.force.clone()),
        omega: design.omega.clone(),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: design.body,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    };
    let mut run = design.options.clone();
    if run.cancel.is_none() {
        run.cancel = options.cancel.clone();
    }
    let nodes = DesignMetrics::nodes_of(n);
    let (trajectory, metrics) = match (options.keep_trajectory, options.metrics) {
        (true, false) => (Some(simulate(&problem, &run)?), None),
        (true, true) => {
            let (tr, m) = trajectory_and_metrics(&problem, &mut run, nodes)?;
            (Some(tr), Some(m))
        }
        (false, true) => (None, Some(metrics_only(&problem, &mut run, nodes)?)),
        // Nothing to keep: the run still validates and integrates the design (errors show).
        (false, false) => {
            run.record = Some(Vec::new());
            simulate(&problem, &run)?;
            (None, None)
        }
    };
    Ok(DesignOutcome {
        contact,
        trajectory,
        metrics,
    })
}

/// Run recording only the heel, centre and tip displacements (straight into three columns:
/// no velocities), and compute the metrics from them.
fn metrics_only(problem: &Problem, run: &mut Options, nodes: [usize; 3]) -> Result<DesignMetrics> {
    run.record = Some(nodes.to_vec());
    let layout = output_layout(problem, run)?;
    let rows = layout.samples;
    check_samples("metrics samples (t, heel/centre/tip x)", rows, 3, 1, 1)?;
    let mut t = vec![0.0; rows];
    let mut x = vec![0.0; rows * 3];
    let out = Output {
        t: Some(&mut t),
        x: Some(&mut x),
        ..Output::default()
    };
    simulate_into(problem, run, out)?;
    let cols: [Vec<f64>; 3] =
        std::array::from_fn(|c| x.iter().skip(c).step_by(3).copied().collect());
    DesignMetrics::compute(nodes, &t, [&cols[0], &cols[1], &cols[2]], run.sample_rate)
}

/// Run with the design's record plus any of the heel, centre and tip it lacks, compute the
/// metrics, and return the trajectory with the design's own record.
fn trajectory_and_metrics(
    problem: &Problem,
    run: &mut Options,
    nodes: [usize; 3],
) -> Result<(Trajectory, DesignMetrics)> {
    let n = problem.radius.len();
    let own: Vec<usize> = run.record.clone().unwrap_or_else(|| (0..n).collect());
    let mut record = own.clone();
    for node in nodes {
        if !record.contains(&node) {
            record.push(node);
        }
    }
    let extra = record.len() - own.len();
    run.record = Some(record.clone());
    let mut tr = simulate(problem, run)?;
    let cols = record.len();
    let column = |c: usize| -> Vec<f64> { tr.x.iter().skip(c).step_by(cols).copied().collect() };
    let position = |node: usize| record.iter().position(|&r| r == node).unwrap_or(0);
    let hist: [Vec<f64>; 3] = std::array::from_fn(|k| column(position(nodes[k])));
    let metrics = DesignMetrics::compute(
        nodes,
        &tr.t,
        [&hist[0], &hist[1], &hist[2]],
        run.sample_rate,
    )?;
    if extra > 0 {
        let keep = own.len();
        for buf in [&mut tr.x, &mut tr.v, &mut tr.body_x, &mut tr.body_v] {
            if buf.is_empty() {
                continue; // no body
            }
            let mut w = 0;
            for r in 0..tr.t.len() {
                for c in 0..keep {
                    buf[w] = buf[r * cols + c];
                    w += 1;
                }
            }
            buf.truncate(w);
        }
        tr.record = own;
    }
    Ok((tr, metrics))
}

/// Run every design, in parallel on `threads` threads (`None`: rayon's global pool). The
/// outcomes are in the order of `designs` (trajectories kept, no metrics).
pub fn run_designs(
    designs: &[DesignPoint],
    threads: Option<usize>,
) -> Result<Vec<Result<DesignOutcome>>> {
    run_designs_with(designs, threads, &SweepOptions::default())
}

/// The bytes the kept trajectories of `designs` take at once (t, x and v of every sample).
fn trajectory_bytes(designs: &[DesignPoint]) -> f64 {
    designs
        .iter()
        .map(|d| {
            let o = &d.options;
            let rows = (o.t_end * o.sample_rate).floor().max(0.0) + 1.0;
            let cols = o.record.as_ref().map_or(d.blade.n_nodes, Vec::len) as f64;
            let per_node = if d.body.is_some() { 4.0 } else { 2.0 };
            rows * (per_node * cols + 1.0) * 8.0
        })
        .sum()
}

/// Run every design as `options` asks, in parallel on `threads` threads (`None`: rayon's
/// global pool); the outcomes are in the order of `designs`, a failed design's error in its
/// slot. Kept trajectories are checked against the memory limit together first
/// ([`Error::TooLarge`]). Once `options.cancel` is raised no new design starts, running ones
/// stop, and the call returns [`Error::Cancelled`] (designs done of designs asked for).
pub fn run_designs_with(
    designs: &[DesignPoint],
    threads: Option<usize>,
    options: &SweepOptions,
) -> Result<Vec<Result<DesignOutcome>>> {
    if options.keep_trajectory {
        let bytes = trajectory_bytes(designs);
        let limit = crate::alloc::limit() as f64;
        if bytes > limit {
            return Err(Error::TooLarge {
                what: "the designs' trajectories",
                bytes,
                limit,
                hint: "record fewer nodes, lower sample_rate, run fewer designs at once, or \
                       keep only the metrics (keep_trajectory = false)",
            });
        }
    }
    let total = designs.len() as u64;
    let cancel = options.cancel.as_ref();
    let outcomes: Vec<Result<DesignOutcome>> = with_threads(threads, || {
        designs
            .par_iter()
            .with_max_len(1)
            .map(|d| {
                cancel::poll(cancel, "run_designs (designs)", 0, total)?;
                run_design_with(d, options)
            })
            .collect()
    })?;
    if cancel.is_some_and(Cancel::is_raised) {
        let done = outcomes
            .iter()
            .filter(|o| !matches!(o, Err(Error::Cancelled { .. })))
            .count() as u64;
        return Err(Error::Cancelled {
            what: "run_designs (designs)",
            done,
            total,
        });
    }
    Ok(outcomes)
}
