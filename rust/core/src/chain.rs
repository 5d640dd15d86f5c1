//! The lip as a chain of mass–spring–damper nodes on conveyors (physics notes §2):
//!
//! `m x_i'' + c x_i' + k x_i + k_c (2x_i - x_{i-1} - x_{i+1}) + c_c (2x_i' - x_{i-1}' - x_{i+1}')
//!     = mu(V_i - x_i') N_i`, free ends (end nodes have one neighbour), `V_i = omega(t) r_i`.
//!
//! Parameters are given per unit length of blade ([`LipParams`]) and turned into per-node
//! values with the node length `ds`: `m = mass ds`, `k = stiffness ds`, `c = damping ds`,
//! `k_c = coupling_stiffness / ds`, `c_c = coupling_damping / ds` (the coupling terms are the
//! continuum coefficients of x'' along the blade).
//!
//! The right-hand side works on structure-of-arrays slices and per-mass coefficients, so that
//! its loops vectorise; see [`crate::integrate`] for the fused RK4 passes.
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::friction::Mu;
use crate::simd_math::fma;

/// Lip properties per unit length of blade (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LipParams {
    /// kg/m, > 0.
    pub mass: f64,
    /// N/m^2, > 0.
    pub stiffness: f64,
    /// N s/m^2, >= 0.
    pub damping: f64,
    /// N (coefficient of x'' along the blade), >= 0.
    pub coupling_stiffness: f64,
    /// N s, >= 0.
    pub coupling_damping: f64,
}

impl LipParams {
    /// Check every field (finite; mass and stiffness > 0, the rest >= 0).
    pub fn validate(&self) -> Result<()> {
        check_positive("mass", self.mass)?;
        check_positive("stiffness", self.stiffness)?;
        check_non_negative("damping", self.damping)?;
        check_non_negative("coupling_stiffness", self.coupling_stiffness)?;
        check_non_negative("coupling_damping", self.coupling_damping)?;
        Ok(())
    }
}

/// Per-node chain values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// Number of nodes (>= 1).
    pub n: usize,
    /// Node length ds (m).
    pub ds: f64,
    /// Node mass (kg).
    pub m: f64,
    /// Node stiffness to ground (N/m).
    pub k: f64,
    /// Node damping to ground (N s/m).
    pub c: f64,
    /// Neighbour spring (N/m).
    pub kc: f64,
    /// Neighbour damper (N s/m).
    pub cc: f64,
}

impl Chain {
    /// A chain of `n` nodes of length `ds`.
    pub fn new(lip: &LipParams, n: usize, ds: f64) -> Result<Chain> {
        lip.validate()?;
        check_positive("node_length", ds)?;
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "number of nodes",
                value: 0.0,
                allowed: "at least 1",
            });
        }
        Ok(Chain {
            n,
            ds,
            m: lip.mass * ds,
            k: lip.stiffness * ds,
            c: lip.damping * ds,
            kc: lip.coupling_stiffness / ds,
            cc: lip.coupling_damping / ds,
        })
    }

    /// Largest eigenvalue of the free–free chain Laplacian (2x_i - x_{i-1} - x_{i+1} with one
    /// neighbour at the ends): `2 + 2 cos(pi/n)` (0 for a single node).
    pub fn laplacian_max(&self) -> f64 {
        if self.n == 1 {
            0.0
        } else {
            2.0 + 2.0 * (std::f64::consts::PI / self.n as f64).cos()
        }
    }

    /// Undamped angular frequency of free mode `j` (0 <= j < n):
    /// `omega_j^2 = (k + 2 k_c (1 - cos(j pi / n))) / m`.
    pub fn mode_angular_frequency(&self, j: usize) -> f64 {
        let lam = 2.0 * (1.0 - (std::f64::consts::PI * j as f64 / self.n as f64).cos());
        ((self.k + self.kc * lam) / self.m).sqrt()
    }

    /// The highest undamped angular frequency (mode n-1).
    pub fn omega_max(&self) -> f64 {
        ((self.k + self.kc * self.laplacian_max()) / self.m).sqrt()
    }

    /// Stored energy `sum m v^2/2 + k x^2/2 + k_c/2 sum (x_{i+1} - x_i)^2` (J).
    pub fn stored_energy(&self, x: &[f64], v: &[f64]) -> f64 {
        let mut kin = 0.0;
        let mut pot = 0.0;
        for (&xi, &vi) in x.iter().zip(v) {
            kin += vi * vi;
            pot += xi * xi;
        }
        let mut cpl = 0.0;
        for w in x.windows(2) {
            let d = w[1] - w[0];
            cpl += d * d;
        }
        0.5 * (self.m * kin + self.k * pot + self.kc * cpl)
    }

    pub(crate) fn coef(&self) -> Coef {
        let inv_m = 1.0 / self.m;
        Coef {
            k: self.k * inv_m,
            c: self.c * inv_m,
            kc: self.kc * inv_m,
            cc: self.cc * inv_m,
        }
    }
}

/// Per-mass coefficients used by the kernels (1/s^2 and 1/s).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coef {
    pub k: f64,
    pub c: f64,
    pub kc: f64,
    pub cc: f64,
}

/// The acceleration of one node and its two parts that do work, all per unit mass:
/// returns `(a, f, d)` with `f = mu(omega r - v) N/m` (friction) and `d = c v + c_c Lv`
/// (damping), `a = f - (k x + k_c Lx) - d`. `lx`, `lv` are the node's Laplacian terms.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn node_accel<M: Mu>(
    law: &M,
    co: &Coef,
    omega: f64,
    r: f64,
    nm: f64,
    x: f64,
    v: f64,
    lx: f64,
    lv: f64,
) -> (f64, f64, f64) {
    let u = fma(omega, r, -v);
    let f = law.mu(u) * nm;
    let d = fma(co.cc, lv, co.c * v);
    let s = fma(co.kc, lx, co.k * x);
    (f - (s + d), f, d)
}

/// Visit every node with its Laplacian terms `lx = (x_i - x_{i-1}) + (x_i - x_{i+1})` (one
/// neighbour at the free ends, none for a single node), as `|i, lx, lv| body`. The interior
/// nodes form one branch-free loop (vectorised); the body is written once.
macro_rules! sweep {
    ($n:expr, $xs:expr, $vs:expr, |$i:ident, $lx:ident, $lv:ident| $body:block) => {{
        let n: usize = $n;
        let xs: &[f64] = &$xs[..n];
        let vs: &[f64] = &$vs[..n];
        if n == 1 {
            let $i = 0usize;
            let $lx = 0.0f64;
            let $lv = 0.0f64;
            $body
        } else {
            {
                let $i = 0usize;
                let $lx = xs[0] - xs[1];
                let $lv = vs[0] - vs[1];
                $body
            }
            for $i in 1..n - 1 {
                let $lx = (xs[$i] - xs[$i - 1]) + (xs[$i] - xs[$i + 1]);
                let $lv = (vs[$i] - vs[$i - 1]) + (vs[$i] - vs[$i + 1]);
                $body
            }
            {
                let $i = n - 1;
                let $lx = xs[n - 1] - xs[n - 2];
                let $lv = vs[n - 1] - vs[n - 2];
                $body
            }
        }
    }};
}
pub(crate) use sweep;

/// Accelerations of every node at the state (`x`, `v`), conveyor speed `omega`, per-mass
/// normal forces `nm`; writes `a`, and the friction and damping parts `f`, `d` (per mass).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rhs_kernel<M: Mu>(
    law: &M,
    co: &Coef,
    omega: f64,
    r: &[f64],
    nm: &[f64],
    x: &[f64],
    v: &[f64],
    a: &mut [f64],
    f: &mut [f64],
    d: &mut [f64],
) {
    let n = x.len();
    let (r, nm, v_own, x_own) = (&r[..n], &nm[..n], &v[..n], &x[..n]);
    let (a, f, d) = (&mut a[..n], &mut f[..n], &mut d[..n]);
    sweep!(n, x, v, |i, lx, lv| {
        let (ai, fi, di) = node_accel(law, co, omega, r[i], nm[i], x_own[i], v_own[i], lx, lv);
        a[i] = ai;
        f[i] = fi;
        d[i] = di;
    });
}

crate::isa::dispatch_kernel! {
    pub(crate) fn rhs<M: Mu>(
        law: &M, co: &Coef, omega: f64, r: &[f64], nm: &[f64], x: &[f64], v: &[f64],
        a: &mut [f64], f: &mut [f64], d: &mut [f64]
    ) => rhs_kernel
}
