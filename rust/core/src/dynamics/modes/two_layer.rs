//! Linear stability of steady sliding of the two-layer blade ([`crate::dynamics::body`]):
//! the lip on a moving body, linearised as the chain's ([`super`]).
//!
//! Unknowns interleaved per node, `z = (x_0, y_0, x_1, y_1, ...)` (lip, body), so that the
//! matrices of [`TwoLayerModel`] are banded ([`band`]): `M` diagonal, `C` and `K` of
//! half-bandwidth 4. Steady sliding holds `K z* = (mu(V_i) N_i on the lip, 0 on the body)`;
//! linearised about it, the friction adds `mu'(V_i) N_i` to lip node `i`'s damping, and the
//! eigenvalues are those of `det(lambda^2 M + lambda C + K) = 0` (4n of them). Conventions
//! (pairs once, `f > 0`, order, shapes: the lip part, largest component 1) are the chain's.
//!
//! Two forms of the body ([`ops::Linear`]): with a finite [`Body::mode_cutoff`] keeping
//! fewer modes than nodes, the body in those modes, as the integrators run it
//! ([`crate::dynamics::two_layer`]; [`arrow`]: the lip's nodes then the modal coordinates,
//! an arrow matrix factorised by blocks in O(n m^2)); otherwise the nodal body in the
//! interleaved banded order below ([`band`]). The solvers are the same for both.
//!
//! Solvers:
//! - [`Which::All`]: the dense real Schur of the first-order matrix ([`dense`]; order `4n`
//!   nodal, `2(n + m)` modal), each eigenvalue then polished on `P(lambda)`
//!   ([`arnoldi::refine`]); [`Solver::Dense`], not certified (as the chain's dense solver),
//!   up to [`DENSE_MAX_NODES`] nodes (nodal) or 640 nodes plus modes (modal).
//! - [`Which::Rightmost`]: shift-invert Arnoldi ([`arnoldi`]) about first shifts (nodal:
//!   four on the right edge of the spectrum, `Re s` = the bound below, `Im s` across the
//!   lip's band; modal: just right of the rightmost roots of the diagonal pencil, which
//!   include every body mode on its own), then about shifts just right of the k-th found at
//!   the frequencies of the found ones; the converged Ritz pairs (smallest Arnoldi residual
//!   first) polished to a backward error of 1e-12, row by row (kept only if their
//!   first-order error bound is below 1e-7 of their modulus: the lip's band is non-normal).
//!   Then [`count`] shows (up to the rounding of evaluating `det P` and the phase tracking's
//!   step control: strong evidence, not a proof) how many eigenvalues lie to the right of
//!   a line left of the k-th reported one, by the argument principle around the box that
//!   holds every eigenvalue right of that line: every eigenvalue has
//!   `Re lambda <= max_i (-mu'_i N_i)^+ / m_l,i` (`C` less the friction is positive
//!   semi-definite, so the scalar quadratic of any eigenvector has roots no further right)
//!   and a complex one `|lambda|^2 <= max eig M^-1 K` (Gershgorin). The phase tracked is
//!   that of `det P` over a reference whose zeros right of the line are known: on the modal
//!   body the lip on a held body (`det P / det A`, the modal Schur complement's determinant,
//!   with `A`'s eigenvalues from the chain's certified solver), else the diagonal pencil.
//!   When the count equals the number found there, the result is certified
//!   ([`Solver::ShiftInvert`]); otherwise (or when the count takes more than its budget of
//!   determinant evaluations) the dense solver runs ([`Solver::Dense`], not certified). On
//!   the nodal body the count fits its budget only on toy blades (up to
//!   [`COUNT_MAX_NODES`]): beyond, the dense solver runs directly (at 308 nodes the
//!   rightmost of a stable blade are the mesh's bending modes near
//!   `-(c_b + c_l) / (2 m_b)`, up to MHz, which the count's 1e7 rad/s box passes). On the
//!   modal body it is tried at every size: at 308 nodes with the reference's 12 modes it
//!   certifies a stable blade's and a moderately unstable one's 6 rightmost (about 0.3 s,
//!   two thousand evaluations of O(n m^2)); deep on the falling branch the lip's band is
//!   too ill-conditioned to count and the dense solve runs.
mod arnoldi;
mod arrow;
mod band;
mod count;
mod dense;
mod ops;

pub use dense::DENSE_MAX_NODES;

use arrow::Arrow;
use band::Pencil;
use ops::{diagonal_roots, Factor, Linear};

use super::qep::{normalise_max, C64};
use super::{linearise, wanted, Linearised, Mode, ModesOptions, Sliding, Solver, Stability, Which};
use crate::alloc;
use crate::cancel::Cancel;
use crate::dynamics::body::{Body, TwoLayerModel};
use crate::dynamics::two_layer::ModalBody;
use crate::error::{Error, Result};

/// The largest nodal blade on which the count is tried before the dense fallback: beyond
/// it the count does not fit its budget of determinant evaluations, so trying would only
/// add its cost to the dense solve's (measured: 12 nodes fit, 20 do not; the count's left
/// edge passes every eigenvalue's height, the mesh's bending modes up to MHz among them).
const COUNT_MAX_NODES: usize = 16;

/// Backward error the polished eigenpairs reach (rounding allows about `1e-16 * dim`).
const POLISHED: f64 = 1e-12;

/// The linear stability of steady sliding of `problem`'s lip on `body` (see the module
/// notes). `problem.lip` is the lip on the body (its stiffness and damping are the tie).
pub fn analyse_two_layer(
    problem: &Sliding,
    body: &Body,
    options: &ModesOptions,
    cancel: Option<&Cancel>,
) -> Result<Stability> {
    let lin = linearise(problem)?;
    let n = lin.chain.n;
    wanted(options.which, 1)?;
    let model = TwoLayerModel::new(&problem.lip, body, n, problem.node_length)?;
    let friction: Vec<f64> = (0..n)
        .map(|i| lin.slope[i] * problem.normal_force[i])
        .collect();
    let case = Case {
        problem,
        lin: &lin,
        model: &model,
        friction: &friction,
        options,
    };
    if body.mode_cutoff.is_finite() {
        let modal = ModalBody::new(&model, body.mode_cutoff)?;
        if modal.count() < n {
            check_dense_size(n + modal.count(), 2 * DENSE_MAX_NODES, MODAL_LIMIT)?;
            let arrow = Arrow::new(&model, &modal, &friction)?;
            let top = top_frequency(&modal, &model);
            let shifts = diagonal_shifts(&arrow, options.which, modal.count());
            let lip = lip_alone(problem, options.which, cancel)?;
            let start = Start {
                count: lip.is_some(),
                shifts,
                lip,
            };
            return case.solve(&arrow, start, top, cancel);
        }
    }
    check_dense_size(n, DENSE_MAX_NODES, NODAL_LIMIT)?;
    let pencil = Pencil::new(&model, &friction)?;
    let (bound, top) = (growth_bound(&friction, &model), lip_band_top(&model));
    // Shifts on the right edge across the lip's band.
    let ladder = (0..4)
        .map(|j| C64::new(bound + 1.0, top * j as f64 / 3.0))
        .collect();
    let start = Start {
        count: n <= COUNT_MAX_NODES,
        shifts: ladder,
        lip: None,
    };
    case.solve(&pencil, start, top, cancel)
}

/// How the shift-invert search starts (see [`Search`]).
struct Start {
    count: bool,
    shifts: Vec<C64>,
    lip: Option<Vec<(C64, f64)>>,
}

/// What the analysis of one steady sliding reads.
struct Case<'a> {
    problem: &'a Sliding<'a>,
    lin: &'a Linearised,
    model: &'a TwoLayerModel,
    friction: &'a [f64],
    options: &'a ModesOptions,
}

impl Case<'_> {
    /// The analysis on the linearisation `p`: `count` whether the shift-invert result may be
    /// certified by the count, `shifts` where its search starts, `lip` the count's reference
    /// on the modal body, `top` the highest frequency its shifts must reach (rad/s).
    fn solve<P: Linear>(
        &self,
        p: &P,
        Start { count, shifts, lip }: Start,
        top: f64,
        cancel: Option<&Cancel>,
    ) -> Result<Stability> {
        let (problem, lin, n) = (self.problem, self.lin, self.model.n);
        let steady_state = steady_state(p, problem, &lin.speed)?;
        let search = Search {
            bound: growth_bound(self.friction, self.model),
            top,
            count,
            shifts,
            lip,
        };
        let found = eigenpairs(p, &search, self.options.which, cancel)?;
        let wanted = wanted(self.options.which, found.pairs.len())?;
        if self.options.shapes {
            alloc::check(
                "mode shapes",
                4 * wanted * n,
                8,
                "ask for fewer modes or no shapes",
            )?;
        }
        let modes = found.pairs[..wanted]
            .iter()
            .map(|pair| mode(p, pair, self.options.shapes))
            .collect();
        let node_damping: Vec<f64> = (0..n)
            .map(|i| self.model.tie_c[i] + self.friction[i])
            .collect();
        let regularised_below = problem.law.regularised_below();
        Ok(Stability {
            modes,
            steady_state,
            negative_damping: node_damping.iter().map(|&d| d < 0.0).collect(),
            node_damping,
            regularised: lin
                .speed
                .iter()
                .map(|v| v.abs() < regularised_below)
                .collect(),
            friction_slope: lin.slope.clone(),
            regularised_below,
            solver: found.solver,
            certified: found.certified,
            sweeps: found.sweeps,
        })
    }
}

/// One reported mode of a polished pair of `p`.
fn mode<P: Linear>(p: &P, pair: &Polished, shapes: bool) -> Mode {
    let z = pair.lambda;
    let parts = |v: &[C64]| -> (Vec<f64>, Vec<f64>) {
        (
            v.iter().map(|c| c.re).collect(),
            v.iter().map(|c| c.im).collect(),
        )
    };
    let (mut lip, mut body) = (Vec::new(), Vec::new());
    if shapes {
        (lip, body) = p.split(&pair.z);
        let before = lip.iter().copied().find(|c| c.norm() > 0.0);
        normalise_max(&mut lip);
        // The factor normalise_max applied (1 / its pivot), from the first nonzero entry.
        let scale = match (before, lip.iter().copied().find(|c| c.norm() > 0.0)) {
            (Some(b), Some(a)) => a / b,
            _ => C64::new(1.0, 0.0),
        };
        body.iter_mut().for_each(|c| *c *= scale);
    }
    let ((shape_re, shape_im), (body_shape_re, body_shape_im)) = (parts(&lip), parts(&body));
    Mode {
        growth_rate: z.re,
        frequency: z.im / (2.0 * std::f64::consts::PI),
        damping_ratio: -z.re / z.norm(),
        error_bound: pair.bound,
        shape_re,
        shape_im,
        body_shape_re,
        body_shape_im,
    }
}

/// The lip's steady displacement `x*` of `K z* = F` (NaN where `K` is singular: a body on
/// no support has no steady state under a net force).
fn steady_state<P: Linear>(p: &P, problem: &Sliding, speed: &[f64]) -> Result<Vec<f64>> {
    let n = speed.len();
    let mut mu = alloc::zeroed::<f64>("steady state", n, "use fewer nodes")?;
    problem.law.mu_into(speed, &mut mu)?;
    let load: Vec<f64> = (0..n).map(|i| mu[i] * problem.normal_force[i]).collect();
    let mut rhs = p.lip_load(&load);
    let lu = p.factor(C64::new(0.0, 0.0), 0.0)?;
    if lu.singular() {
        // K singular to rounding (no support: the blade is free to translate and rotate).
        return Ok(vec![f64::NAN; n]);
    }
    lu.solve(&mut rhs);
    let (x, _) = p.split(&rhs);
    Ok(x.iter()
        .map(|c| if c.re.is_finite() { c.re } else { f64::NAN })
        .collect())
}

/// Polished pairs in reporting order, and how they were found.
struct Found {
    pairs: Vec<Polished>,
    solver: Solver,
    certified: bool,
    sweeps: usize,
}

/// A polished eigenpair and its error bound (1/s).
pub(crate) struct Polished {
    pub lambda: C64,
    pub z: Vec<C64>,
    pub bound: f64,
}

/// Where the shift-invert search looks: no eigenvalue right of `bound` (1/s), frequencies
/// up to `top` (rad/s), whether its result may be certified by the count, and its first
/// shifts.
struct Search {
    bound: f64,
    top: f64,
    count: bool,
    shifts: Vec<C64>,
    /// The lip on a held body's eigenvalues and inclusion radii (the count's reference on
    /// the modal body).
    lip: Option<Vec<(C64, f64)>>,
}

/// The eigenpairs `which` asks for (see the module notes).
fn eigenpairs<P: Linear>(
    p: &P,
    search: &Search,
    which: Which,
    cancel: Option<&Cancel>,
) -> Result<Found> {
    if let Which::Rightmost(k) = which {
        if search.count {
            let right = rightmost(p, search, k, cancel)?;
            if right.certified {
                return Ok(right);
            }
        }
        crate::cancel::poll(cancel, "two-layer eigenvalues (dense fallback)", 0, 1)?;
    }
    Ok(Found {
        pairs: all_pairs(p, cancel)?,
        solver: Solver::Dense,
        certified: false,
        sweeps: 0,
    })
}

const NODAL_LIMIT: &str = "<= 320 nodes for the two-layer blade's stability with every body \
                           mode kept (its dense solver; the shift-invert path is not reliable \
                           beyond without it): a finite body mode_cutoff analyses the kept modes";
const MODAL_LIMIT: &str = "nodes plus kept body modes <= 640 for the two-layer blade's \
                           stability (its dense fallback)";

/// Refuse a linearisation of order `dim` beyond `max` (the dense solver's size: beyond
/// it there is nothing to check the shift-invert result with).
fn check_dense_size(dim: usize, max: usize, allowed: &'static str) -> Result<()> {
    if dim > max {
        return Err(Error::InvalidParameter {
            name: "number of nodes",
            value: dim as f64,
            allowed,
        });
    }
    Ok(())
}

/// Every eigenpair by the dense solver, each polished, in reporting order.
fn all_pairs<P: Linear>(p: &P, cancel: Option<&Cancel>) -> Result<Vec<Polished>> {
    let values = dense::eigenvalues(p)?;
    let mut pairs = Vec::with_capacity(values.len());
    for (done, &l) in values.iter().enumerate() {
        if done % 64 == 63 {
            crate::cancel::poll(
                cancel,
                "two-layer eigenvectors",
                done as u64,
                values.len() as u64,
            )?;
        }
        let start = start_vector(p, l)?;
        let mut pair = arnoldi::refine(p, l, start, POLISHED, 3)?;
        if l.im == 0.0 || pair.lambda.im.abs() < 1e-12 * pair.lambda.norm() {
            pair.lambda.im = 0.0;
        }
        // Keep the dense value where polishing moved it to another eigenvalue.
        let lambda = if (pair.lambda - l).norm() <= 1e-6 * l.norm().max(1.0) {
            pair.lambda
        } else {
            l
        };
        // What rounding alone allows: the first-order bound at a backward error of eps dim.
        let eta = pair.backward.max(f64::EPSILON * p.dim() as f64);
        let bound = count::error_estimate(p, lambda, &pair.z, eta);
        pairs.push(Polished {
            lambda: conj_up(lambda),
            z: pair.z,
            bound,
        });
    }
    sort(&mut pairs);
    Ok(pairs)
}

/// The eigenvalue of a pair with `Im >= 0`.
fn conj_up(l: C64) -> C64 {
    if l.im < 0.0 {
        l.conj()
    } else {
        l
    }
}

/// An approximate eigenvector of `P(l)` by two steps of inverse iteration from a generic
/// start.
fn start_vector<P: Linear>(p: &P, l: C64) -> Result<Vec<C64>> {
    let lu = p.factor(l, f64::MIN_POSITIVE * 1e10)?;
    let mut z: Vec<C64> = (0..p.dim())
        .map(|i| {
            C64::new(
                1.0 + 0.5 * (0.7 * i as f64).sin(),
                0.3 * (1.3 * i as f64).cos(),
            )
        })
        .collect();
    for _ in 0..2 {
        lu.solve(&mut z);
        let norm = z.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            break;
        }
        z.iter_mut().for_each(|c| *c /= norm);
    }
    Ok(z)
}

/// Growth rate descending, then frequency ascending.
fn sort(pairs: &mut [Polished]) {
    pairs.sort_by(|a, b| {
        b.lambda
            .re
            .total_cmp(&a.lambda.re)
            .then(a.lambda.im.total_cmp(&b.lambda.im))
    });
}

/// The rightmost `k` by shift-invert Arnoldi, certified by the count (module notes).
fn rightmost<P: Linear>(
    p: &P,
    search: &Search,
    k: usize,
    cancel: Option<&Cancel>,
) -> Result<Found> {
    let (bound, top) = (search.bound, search.top);
    let steps = (2 * k + 24).min(2 * p.dim());
    let mut pairs = Vec::new();
    harvest(p, &search.shifts, steps, k, &mut pairs, cancel)?;
    // Pass 2: shifts just right of the k-th found, at the frequencies of the found ones:
    // what decides the k-th place lies near that line.
    if let Some(kth) = pairs.get(k.min(pairs.len()).saturating_sub(1)) {
        let re = kth.lambda.re + 0.05 * (bound - kth.lambda.re).abs() + 1.0;
        let mut shifts: Vec<C64> = Vec::new();
        for q in pairs.iter().take(k) {
            // Apart by 5 % of the band (of the frequency itself for low ones).
            let apart = 0.05 * top.min(10.0 * q.lambda.im.abs() + 1.0);
            if shifts.iter().all(|s| (s.im - q.lambda.im).abs() > apart) {
                shifts.push(C64::new(re, q.lambda.im));
            }
        }
        harvest(p, &shifts, steps, k, &mut pairs, cancel)?;
    }
    let k = k.min(pairs.len());
    let mut certified = false;
    if k > 0 {
        let line = count::line_left_of(&pairs, k);
        let right = pairs
            .iter()
            .filter(|q| q.lambda.re > line)
            .map(weight)
            .sum::<usize>();
        let reference = match &search.lip {
            Some(values) => count::Reference::Lip(values.clone()),
            None => count::Reference::diagonal(p),
        };
        let counted = count::right_of(p, &reference, line, bound, cancel)?;
        certified = counted == Some(right);
    }
    Ok(Found {
        pairs,
        solver: Solver::ShiftInvert,
        certified,
        sweeps: 0,
    })
}

/// Run Arnoldi about each shift and polish the best converged Ritz pairs into `pairs`
/// (kept in reporting order): of those not yet known, `k + 8` and one per shift, the
/// smallest Arnoldi residuals first (the converged ones near each shift, not the rightmost
/// unconverged ones, which crowd out the body's modes).
fn harvest<P: Linear>(
    p: &P,
    shifts: &[C64],
    steps: usize,
    k: usize,
    pairs: &mut Vec<Polished>,
    cancel: Option<&Cancel>,
) -> Result<()> {
    let mut raw: Vec<arnoldi::Ritz> = Vec::new();
    for &s in shifts {
        raw.extend(arnoldi::ritz(p, s, steps, cancel)?);
    }
    raw.retain(|r| {
        let l = r.lambda;
        l.re.is_finite() && l.im.is_finite() && l.im >= -1e-9 * l.norm()
    });
    raw.sort_by(|a, b| a.residual.total_cmp(&b.residual));
    let mut tried = 0;
    for r in raw {
        if tried >= k + 8 + shifts.len() {
            break;
        }
        let l = r.lambda;
        let known = pairs
            .iter()
            .any(|q| (q.lambda - l).norm() <= 1e-6 * l.norm());
        if !known {
            tried += 1;
            add_pair(p, pairs, l, r.z)?;
        }
    }
    sort(pairs);
    Ok(())
}

/// Eigenvalues a reported pair stands for (2 for a conjugate pair, 1 for a real one).
fn weight(p: &Polished) -> usize {
    if p.lambda.im == 0.0 {
        1
    } else {
        2
    }
}

/// Polish a Ritz pair and keep it if it converged and is new.
fn add_pair<P: Linear>(p: &P, pairs: &mut Vec<Polished>, l: C64, z: Vec<C64>) -> Result<()> {
    let pair = arnoldi::refine(p, l, z, POLISHED, 10)?;
    if pair.backward > POLISHED {
        return Ok(());
    }
    let mut lambda = conj_up(pair.lambda);
    if lambda.im.abs() <= 1e-10 * lambda.norm() {
        lambda.im = 0.0;
    }
    // A first-order bound: backward error times the pencil's scale over |dP/dlambda|.
    let bound = count::error_estimate(p, lambda, &pair.z, pair.backward);
    // The same eigenvalue found twice (from two shifts, or polished from two Ritz values).
    if bound.is_nan() || bound > 1e-7 * lambda.norm().max(1.0) {
        return Ok(()); // too ill-conditioned to place from here: the dense solver will
    }
    let same = |q: &Polished| (q.lambda - lambda).norm() <= 1e-7 * lambda.norm();
    if pairs.iter().any(same) {
        return Ok(());
    }
    pairs.push(Polished {
        lambda,
        z: pair.z,
        bound,
    });
    Ok(())
}

/// No eigenvalue has a larger real part (module notes): `max_i (-mu'_i N_i)^+ / m_l,i`.
fn growth_bound(friction: &[f64], model: &TwoLayerModel) -> f64 {
    friction
        .iter()
        .zip(&model.lip_mass)
        .fold(0.0_f64, |b, (&f, &m)| b.max(-f / m))
}

/// The top of the lip's band (rad/s): its largest diagonal stiffness over its mass.
fn lip_band_top(model: &TwoLayerModel) -> f64 {
    (0..model.n)
        .map(|i| (model.tie_k[i] + 2.0 * model.kc * model.degree(i)) / model.lip_mass[i])
        .fold(0.0_f64, f64::max)
        .sqrt()
}

/// The highest frequency the modal analysis's shifts must reach (rad/s): the lip's band or
/// the highest kept body mode with the tie's stiffness, whichever is higher.
fn top_frequency(modal: &ModalBody, model: &TwoLayerModel) -> f64 {
    let nb = modal.count();
    (0..nb)
        .map(|k| modal.kq[k * nb + k].max(0.0).sqrt())
        .fold(lip_band_top(model), f64::max)
}

/// First shifts of the modal search: just right of the rightmost roots of the diagonal
/// pencil ([`diagonal_roots`]: each lip node on its tie, each body mode on its own), one per
/// neighbourhood, `k + 2 + modes` of them for the `k` rightmost (every body mode may be
/// among them; the lip's band, its roots side by side, takes few).
fn diagonal_shifts<P: Linear>(p: &P, which: Which, modes: usize) -> Vec<C64> {
    let k = match which {
        Which::Rightmost(k) => k,
        Which::All => return Vec::new(),
    };
    let mut roots: Vec<C64> = diagonal_roots(p).into_iter().map(|r| r[0]).collect();
    roots.sort_by(|a, b| b.re.total_cmp(&a.re));
    let mut shifts: Vec<C64> = Vec::new();
    for z in roots {
        if shifts.len() >= k + 2 + modes {
            break;
        }
        let s = z + C64::new(0.1 * z.re.abs() + 1.0, 0.0);
        if shifts
            .iter()
            .all(|t| (t - s).norm() > 0.1 * (s.norm() + 1.0))
        {
            shifts.push(s);
        }
    }
    shifts
}

/// The lip on a held body (the chain on its tie: [`super::analyse`]): every eigenvalue with
/// its inclusion radius, when the chain's solver certifies them (None otherwise, or when
/// every eigenvalue is asked for: there is no count then).
fn lip_alone(
    problem: &Sliding,
    which: Which,
    cancel: Option<&Cancel>,
) -> Result<Option<Vec<(C64, f64)>>> {
    if which == Which::All {
        return Ok(None);
    }
    let options = ModesOptions {
        which: Which::All,
        shapes: false,
    };
    let chain = super::analyse(problem, &options, cancel)?;
    if !chain.certified {
        return Ok(None);
    }
    let tau = 2.0 * std::f64::consts::PI;
    Ok(Some(
        chain
            .modes
            .iter()
            .map(|m| (C64::new(m.growth_rate, tau * m.frequency), m.error_bound))
            .collect(),
    ))
}
