//! Linear stability of steady sliding of the lip chain (physics notes §5): the eigenvalues,
//! mode shapes and growth rates behind `wiperrs.chatter`.
//!
//! Node equations (the chain of [`crate::dynamics::chain`], `V_i = omega r_i`):
//! `m x_i'' + c x_i' + k x_i + k_c (2x_i - x_{i-1} - x_{i+1}) + c_c (2x_i' - x_{i-1}' - x_{i+1}')
//!  = mu(V_i - x_i') N_i`.
//! Steady sliding `x' = 0` holds `K x* = mu(V) N` (`K = k I + k_c L`, L the free–free chain
//! Laplacian). Linearised about it, `M y'' + C' y' + K y = 0` with `M = m I` and
//! `C' = c I + c_c L + diag(mu'(V_i) N_i)`: `d/dx'` of `mu(V - x') N` is `-mu'(V) N`, so the
//! friction adds `mu'(V) N` to a node's damping (negative on the falling branch).
//!
//! Eigenvalues `lambda = sigma +- i 2 pi f` of `det(m lambda^2 + lambda C' + K) = 0` (the 2n
//! eigenvalues of the first-order matrix `[[0, I], [-K/m, -C'/m]]`). Reported convention:
//! each complex-conjugate pair once, with `f > 0`; a real eigenvalue with `f = 0`; sorted by
//! growth rate `sigma` (1/s) descending, ties by frequency ascending. The damping ratio is
//! `-sigma / |lambda|`. Mode shapes are the displacement part of the eigenvector, scaled so
//! that the largest component is exactly 1 (real, positive; of components equal in modulus
//! to 1e-9, as at mirrored nodes of a symmetric mode, the first one).
//!
//! Solver: every eigenvalue by the Ehrlich–Aberth iteration on `det T` (O(n^2), see
//! [`aberth`]), certified by disjoint inclusion disks (each disk holds exactly one
//! eigenvalue, so none is missed: the rightmost ones are the true rightmost). Where disks
//! overlap (clusters, or ill-conditioned eigenvalues of the non-normal chain at several
//! hundred nodes), Weierstrass–Gerschgorin disks ([`certify`]) still prove the set complete
//! and bound each cluster, which certifies the rightmost eigenvalues when they stand apart
//! from the clusters. When the rightmost ones cannot be certified, the dense Schur solver
//! runs instead and [`Stability::solver`] says so. Mode shapes by inverse iteration on the
//! tridiagonal `T(lambda)`, O(n) each.
mod aberth;
mod batch;
mod certify;
mod dense;
mod onset;
mod qep;
mod sensitivity;
mod two_layer;

pub use batch::{analyse_each, analyse_each_on_bodies, analyse_many, SlidingCase};
pub use onset::{find_onset, Onset};
pub use sensitivity::{sensitivity, Sensitivity};
pub use two_layer::{analyse_two_layer, DENSE_MAX_NODES as TWO_LAYER_DENSE_MAX_NODES};

use aberth::Approximations;
use qep::{Qep, C64};

use crate::alloc;
use crate::cancel::Cancel;
use crate::dynamics::chain::{Chain, LipParams};
use crate::dynamics::friction::FrictionLaw;
use crate::dynamics::integrate::chain_on_radius;
use crate::error::{check_finite_slice, Error, Result};
use crate::kernels::isa::Isa;

/// The largest chain the dense fallback runs on (2n = 1200: about 3 s with nalgebra's Schur
/// here; 800 nodes take 30 s, 1232 nodes over 2 minutes). Beyond it an uncertified Aberth
/// result is returned instead, flagged (`certified = false`, `error_bound` NaN). At that
/// size what defeats the certificate is the chain's non-normality: its heavily damped high
/// modes have eigenvalue condition numbers up to 1e14 at 600 nodes (numpy/LAPACK), so no
/// solver places them, dense included; the well-conditioned rightmost ones agree.
pub const DENSE_FALLBACK_MAX_NODES: usize = 600;

/// Which eigenvalues to report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// Every eigenvalue (n complex pairs or reals: pairs counted once).
    All,
    /// The `k` with the largest growth rates (pairs counted once), `k >= 1`.
    Rightmost(usize),
}

/// Steady sliding of the chain: what [`analyse`] linearises about.
#[derive(Debug, Clone, Copy)]
pub struct Sliding<'a> {
    /// Lip properties per unit length.
    pub lip: LipParams,
    /// Node length ds (m), > 0.
    pub node_length: f64,
    /// The friction law.
    pub law: FrictionLaw,
    /// Radius of each node from the spindle (m), finite, >= 0; its length is the node count.
    pub radius: &'a [f64],
    /// Conveyor angular speed (rad/s), finite.
    pub omega: f64,
    /// Normal force on each node (N), finite, >= 0.
    pub normal_force: &'a [f64],
}

/// What [`analyse`] reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModesOptions {
    /// Which eigenvalues.
    pub which: Which,
    /// Whether to compute the mode shapes (O(n) each).
    pub shapes: bool,
}

impl Default for ModesOptions {
    fn default() -> Self {
        ModesOptions {
            which: Which::Rightmost(6),
            shapes: true,
        }
    }
}

/// One eigenvalue (a conjugate pair reported once) and its mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Growth rate sigma = Re lambda (1/s); > 0 is unstable.
    pub growth_rate: f64,
    /// Frequency |Im lambda| / 2 pi (Hz), 0 for a real eigenvalue.
    pub frequency: f64,
    /// Damping ratio -sigma / |lambda| (negative when unstable).
    pub damping_ratio: f64,
    /// A true eigenvalue lies within this distance of lambda (1/s; up to the rounding of
    /// evaluating det T): its inclusion disk, or its cluster's extent. NaN from the dense
    /// solver.
    pub error_bound: f64,
    /// Real part of the mode shape (displacement per node), largest component 1; empty
    /// unless shapes were asked for.
    pub shape_re: Vec<f64>,
    /// Imaginary part of the mode shape.
    pub shape_im: Vec<f64>,
    /// The two-layer blade's body part of the mode (displacement per node, scaled with the
    /// lip's shape: the same factor makes the lip's largest component 1); empty for the
    /// chain or without shapes.
    pub body_shape_re: Vec<f64>,
    /// Imaginary part of the body's shape.
    pub body_shape_im: Vec<f64>,
}

/// Which solver produced the eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// The certified O(n^2) Aberth iteration.
    Aberth,
    /// The dense O(n^3) Schur fallback (the Aberth result could not be certified; up to
    /// [`DENSE_FALLBACK_MAX_NODES`] nodes; for the two-layer blade, every eigenvalue, or the
    /// fallback up to [`TWO_LAYER_DENSE_MAX_NODES`]).
    Dense,
    /// The two-layer blade's shift-invert Arnoldi on its banded factorisation, certified by
    /// an argument-principle count ([`analyse_two_layer`]).
    ShiftInvert,
}

/// The linear stability of steady sliding.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// The requested modes, growth rate descending.
    pub modes: Vec<Mode>,
    /// Steady-sliding displacement x* of each node (m), `K x* = mu(V) N`.
    pub steady_state: Vec<f64>,
    /// Friction slope mu'(V_i) at each node's conveyor speed (1/(m/s)).
    pub friction_slope: Vec<f64>,
    /// Each node's own damping with friction, `c + mu'(V_i) N_i` (N s/m, c = damping ds).
    pub node_damping: Vec<f64>,
    /// Nodes whose own damping with friction is negative (`c + mu'(V_i) N_i < 0`).
    pub negative_damping: Vec<bool>,
    /// Nodes whose slip speed is in the law's regularised regime
    /// ([`FrictionLaw::is_regularised`]): their slope is set by the regularisation.
    pub regularised: Vec<bool>,
    /// The slip speed below which the law is regularised (m/s).
    pub regularised_below: f64,
    /// Which solver found the eigenvalues.
    pub solver: Solver,
    /// Whether the reported eigenvalues are certified: the inclusion disks prove the set of
    /// 2n eigenvalues complete, each reported one isolated within its `error_bound`, and (for
    /// [`Which::Rightmost`]) no unreported eigenvalue with a larger growth rate. False when
    /// the dense fallback ran, or for [`Which::All`] when some eigenvalues are bounded only as
    /// a cluster (their `error_bound` is the cluster's extent).
    pub certified: bool,
    /// Aberth sweeps made (also when the dense fallback then ran).
    pub sweeps: usize,
}

impl Stability {
    /// The largest growth rate (1/s), of the first mode (NaN if no mode was asked for).
    pub fn growth_rate_max(&self) -> f64 {
        self.modes.first().map_or(f64::NAN, |m| m.growth_rate)
    }
}

/// The linearisation of one steady sliding state: the QEP and the per-node data.
pub(crate) struct Linearised {
    pub chain: Chain,
    pub qep: Qep,
    pub speed: Vec<f64>,
    pub slope: Vec<f64>,
}

/// Check the input and build the linearisation.
pub(crate) fn linearise(p: &Sliding) -> Result<Linearised> {
    let chain = chain_on_radius(&p.lip, p.radius, p.node_length)?;
    let n = chain.n;
    check_finite_slice("normal_force", p.normal_force, n)?;
    if let Some(&bad) = p.normal_force.iter().find(|&&f| f < 0.0) {
        return Err(Error::InvalidParameter {
            name: "normal_force",
            value: bad,
            allowed: "values >= 0 (N; a node off the screen carries 0)",
        });
    }
    if !p.omega.is_finite() {
        return Err(Error::InvalidParameter {
            name: "omega",
            value: p.omega,
            allowed: "a finite number (rad/s)",
        });
    }
    let hint = "use fewer nodes";
    let mut speed = alloc::zeroed::<f64>("node speeds", n, hint)?;
    let mut slope = alloc::zeroed::<f64>("friction slopes", n, hint)?;
    let mut kd = alloc::zeroed::<f64>("chain stiffness", n, hint)?;
    let mut cd = alloc::zeroed::<f64>("chain damping", n, hint)?;
    for i in 0..n {
        speed[i] = p.omega * p.radius[i];
    }
    p.law.slope_into(&speed, &mut slope)?;
    for i in 0..n {
        let deg = degree(n, i);
        kd[i] = chain.k + chain.kc * deg;
        cd[i] = chain.c + chain.cc * deg + slope[i] * p.normal_force[i];
    }
    let qep = Qep::new(chain.m, kd, cd, -chain.kc, -chain.cc);
    Ok(Linearised {
        chain,
        qep,
        speed,
        slope,
    })
}

/// Neighbours of node i in a free–free chain of n.
fn degree(n: usize, i: usize) -> f64 {
    if n == 1 {
        0.0
    } else if i == 0 || i == n - 1 {
        1.0
    } else {
        2.0
    }
}

/// Every eigenvalue, pairs once: `(approximations, inclusion radii, solver, certified, sweeps)`.
pub(crate) struct Eigenvalues {
    pub values: Approximations,
    pub radius: Vec<f64>,
    pub solver: Solver,
    pub certified: bool,
    pub sweeps: usize,
}

/// All eigenvalues: Aberth, certified by its Newton disks or, for clusters, by the
/// Weierstrass disks ([`certify`]); the dense solver when neither certifies what `which`
/// asks (for [`Which::All`], converged clusters are reported with their cluster bounds, and
/// the dense solver runs only if Aberth did not converge).
pub(crate) fn eigenvalues(
    q: &Qep,
    which: Which,
    isa: Isa,
    cancel: Option<&Cancel>,
) -> Result<Eigenvalues> {
    let start = aberth::modal_start(q)?;
    let spectrum = aberth::solve(q, start, isa, cancel)?;
    let sweeps = spectrum.sweeps;
    if spectrum.certified {
        return Ok(Eigenvalues {
            values: spectrum.roots,
            radius: spectrum.radius,
            solver: Solver::Aberth,
            certified: true,
            sweeps,
        });
    }
    crate::cancel::poll(cancel, "eigenvalues (cluster bounds)", 0, 1)?;
    if let Some(w) = certify::corrections(q, &spectrum.roots) {
        let order = reporting_order(&spectrum.roots);
        let mut best = None;
        for alpha in [0.0, 0.5] {
            let cl = certify::clusters(&spectrum.roots, &w, alpha, &spectrum.radius);
            let certified = match which {
                Which::All => cl.isolated.iter().all(|&i| i),
                Which::Rightmost(k) => {
                    let k = k.min(order.len());
                    cl.separates(&order[..k], spectrum.roots.len)
                        && order[..k].iter().all(|&i| cl.isolated[i])
                }
            };
            if certified {
                best = Some((cl, true));
                break;
            }
            if best.is_none() && which == Which::All && spectrum.converged {
                best = Some((cl, false));
            }
        }
        if let Some((cl, certified)) = best {
            return Ok(Eigenvalues {
                values: spectrum.roots,
                radius: cl.error,
                solver: Solver::Aberth,
                certified,
                sweeps,
            });
        }
    }
    if q.n > DENSE_FALLBACK_MAX_NODES && spectrum.roots.roots() == 2 * q.n {
        // Uncertified, flagged: what defeats the certificate at this size are eigenvalues
        // too ill-conditioned for any solver (see the constant), and the dense one would
        // take minutes.
        return Ok(Eigenvalues {
            values: spectrum.roots,
            radius: vec![f64::NAN; spectrum.radius.len()],
            solver: Solver::Aberth,
            certified: false,
            sweeps,
        });
    }
    crate::cancel::poll(cancel, "eigenvalues (dense fallback)", 0, 1)?;
    let values = dense::eigenvalues(q)?;
    let radius = vec![f64::NAN; values.len];
    Ok(Eigenvalues {
        values,
        radius,
        solver: Solver::Dense,
        certified: false,
        sweeps,
    })
}

/// Slots of `a` in reporting order: growth rate descending, then frequency ascending.
pub(crate) fn reporting_order(a: &Approximations) -> Vec<usize> {
    let mut order: Vec<usize> = (0..a.len).collect();
    order.sort_by(|&i, &j| a.x[j].total_cmp(&a.x[i]).then(a.y[i].total_cmp(&a.y[j])));
    order
}

/// How many modes `which` asks for out of `available`.
pub(crate) fn wanted(which: Which, available: usize) -> Result<usize> {
    match which {
        Which::All => Ok(available),
        Which::Rightmost(0) => Err(Error::InvalidParameter {
            name: "rightmost",
            value: 0.0,
            allowed: "at least 1 mode",
        }),
        Which::Rightmost(k) => Ok(k.min(available)),
    }
}

/// The linear stability of steady sliding (see the module notes).
pub fn analyse(
    problem: &Sliding,
    options: &ModesOptions,
    cancel: Option<&Cancel>,
) -> Result<Stability> {
    analyse_with(problem, options, Isa::detect(), cancel)
}

/// As [`analyse`] on a chosen instruction set (falls back to the detected one if this CPU
/// lacks it); every instruction set gives the same bits.
pub fn analyse_with(
    problem: &Sliding,
    options: &ModesOptions,
    isa: Isa,
    cancel: Option<&Cancel>,
) -> Result<Stability> {
    let lin = linearise(problem)?;
    let n = lin.chain.n;
    wanted(options.which, 1)?;
    let steady_state = steady_state(&lin, problem)?;
    let eig = eigenvalues(&lin.qep, options.which, isa, cancel)?;
    let order = reporting_order(&eig.values);
    let count = wanted(options.which, order.len())?;
    if options.shapes {
        alloc::check(
            "mode shapes",
            2 * count * n,
            8,
            "ask for fewer modes (Which::Rightmost) or no shapes",
        )?;
    }
    let mut modes = Vec::with_capacity(count);
    for (done, &i) in order[..count].iter().enumerate() {
        if done % 64 == 63 {
            crate::cancel::poll(cancel, "mode shapes", done as u64, count as u64)?;
        }
        let z = eig.values.z(i);
        let (shape_re, shape_im) = if options.shapes {
            let x = lin.qep.eigenvector(z);
            (
                x.iter().map(|c| c.re).collect(),
                x.iter().map(|c| c.im).collect(),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        modes.push(Mode {
            growth_rate: z.re,
            frequency: z.im / (2.0 * std::f64::consts::PI),
            damping_ratio: -z.re / z.norm(),
            error_bound: eig.radius[i],
            shape_re,
            shape_im,
            body_shape_re: Vec::new(),
            body_shape_im: Vec::new(),
        });
    }
    let c = lin.chain.c;
    let node_damping: Vec<f64> = (0..n)
        .map(|i| c + lin.slope[i] * problem.normal_force[i])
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
        friction_slope: lin.slope,
        regularised_below,
        solver: eig.solver,
        certified: eig.certified,
        sweeps: eig.sweeps,
    })
}

/// Steady sliding `K x* = mu(V) N` by the Thomas algorithm (K is symmetric, strictly
/// diagonally dominant: `k > 0`).
fn steady_state(lin: &Linearised, p: &Sliding) -> Result<Vec<f64>> {
    let n = lin.chain.n;
    let q = &lin.qep;
    let mut mu = alloc::zeroed::<f64>("steady state", n, "use fewer nodes")?;
    p.law.mu_into(&lin.speed, &mut mu)?;
    let mut rhs: Vec<f64> = (0..n).map(|i| mu[i] * p.normal_force[i]).collect();
    let mut diag = q.kd.clone();
    let off = q.k_off;
    for i in 1..n {
        let f = off / diag[i - 1];
        diag[i] -= f * off;
        rhs[i] -= f * rhs[i - 1];
    }
    for i in (0..n).rev() {
        let next = if i + 1 < n { off * rhs[i + 1] } else { 0.0 };
        rhs[i] = (rhs[i] - next) / diag[i];
    }
    Ok(rhs)
}

/// The eigenvector (displacement part, largest component 1) of eigenvalue `z` of `lin`.
pub(crate) fn mode_vector(lin: &Linearised, z: C64) -> Vec<C64> {
    lin.qep.eigenvector(z)
}
