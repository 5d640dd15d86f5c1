//! The blade in motion (physics notes §2b): a body (the rail, bending in the screen's plane,
//! held by the arm over the connector) carrying a light lip on whose tip the friction acts.
//! Lateral displacements along `s` in `[0, L]`, in the wiping direction: body `y`, lip tip `x`:
//!
//! ```text
//! body: m_b y_tt + c_b y_t + (B y_ss)_ss + chi (k_a y + c_a y_t + m_a/l_c y_tt)
//!           = k_l (x - y) + c_l (x_t - y_t),                          y_ss = y_sss = 0 at the ends
//! lip:  m_l x_tt + k_l (x - y) + c_l (x_t - y_t) - (k_c x_s)_s - (c_c x_ts)_s
//!           = mu(V - x_t) q,                                          x_s = 0 at the ends
//! ```
//!
//! `chi` is 1 over the connector `[s_start, s_end]`, which the arm holds with total lateral
//! stiffness `K_a = k_a l_c`, damping `C_a = c_a l_c` and effective mass `m_a`.
//!
//! Discretisation (nodes `s_i = i ds`, `i = 0..n-1`), every term from one rule: node `i`
//! stands for its cell `[s_i - ds/2, s_i + ds/2]` cut to the blade, of length `w_i` (`ds`
//! inside, `ds/2` at the ends; the trapezoid weights of the contact forces `N_i = q_i w_i`),
//! so a uniform line load is uniform on every node. Per-length properties become
//! `m w_i`, `c w_i`, `k w_i`; the arm's share of node `i` is the fraction of the connector its
//! cell covers, `a_i` (`sum a_i = 1`). The lip coupling joins neighbours by `k_c / ds` (free
//! ends: an end node has one neighbour); the bending energy is
//! `B ds / 2 sum_{i=1}^{n-2} kappa_i^2` with `kappa_i = (y_{i-1} - 2 y_i + y_{i+1}) / ds^2`
//! (the free ends carry no moment), whose stiffness is pentadiagonal. Both give frequencies
//! that converge at second order in `ds` (tests: the free-free beam, the rigid body on its
//! support).
//!
//! Time integration keeps the body in its own undamped modes on the support ([`modal`]),
//! those up to [`Body::mode_cutoff`]: the highest bending modes of a 2 mm mesh ring near
//! 4 MHz (`(pi/ds)^2 sqrt(B/m_b)`), far above anything the rail does physically (an
//! Euler–Bernoulli rail stops describing waves shorter than a few widths), and would force
//! a step of 1e-7 s on any explicit integrator. The linear stability analysis uses the full
//! nodal model (the banded matrices of [`TwoLayerModel`]).
pub mod banded;
pub mod modal;

use crate::dynamics::chain::LipParams;
use crate::error::{check_non_negative, check_positive, Error, Result};

/// The body's properties (SI): per unit length, and the arm's at the connector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyParams {
    /// Mass per length of the body (rail, rubber back, spoiler) (kg/m), > 0.
    pub mass: f64,
    /// Bending stiffness in the screen's plane `B` (N m^2), >= 0.
    pub bending_stiffness: f64,
    /// Damping per length to ground (N s/m^2), >= 0.
    pub damping: f64,
    /// The arm's total lateral stiffness at the connector `K_a` (N/m), >= 0.
    pub support_stiffness: f64,
    /// The arm's total lateral damping at the connector `C_a` (N s/m), >= 0.
    pub support_damping: f64,
    /// The arm's effective mass at the connector `m_a` (kg), >= 0.
    pub arm_mass: f64,
}

impl BodyParams {
    /// Check every field (finite; mass > 0, the rest >= 0).
    pub fn validate(&self) -> Result<()> {
        check_positive("body mass", self.mass)?;
        check_non_negative("body bending_stiffness", self.bending_stiffness)?;
        check_non_negative("body damping", self.damping)?;
        check_non_negative("body support_stiffness", self.support_stiffness)?;
        check_non_negative("body support_damping", self.support_damping)?;
        check_non_negative("body arm_mass", self.arm_mass)?;
        Ok(())
    }
}

/// A body, where the arm holds it, and how many of its modes the integrators keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Its properties.
    pub params: BodyParams,
    /// The connector's extent along the blade `(s_start, s_end)` (m from the heel node),
    /// `0 <= s_start < s_end <= L`.
    pub support: (f64, f64),
    /// The body modes the time integrators keep: those up to this frequency (Hz, > 0;
    /// `f64::INFINITY` keeps every one, the full nodal model).
    pub mode_cutoff: f64,
}

impl Body {
    /// Check the parameters and the support against a blade of `n` nodes spaced `ds`.
    pub fn validate(&self, n: usize, ds: f64) -> Result<()> {
        self.params.validate()?;
        if self.mode_cutoff.is_nan() || self.mode_cutoff <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "body mode_cutoff",
                value: self.mode_cutoff,
                allowed: "> 0 Hz (infinity keeps every mode)",
            });
        }
        let (a, b) = self.support;
        let length = ds * n.saturating_sub(1) as f64;
        check_non_negative("support start", a)?;
        if !(b.is_finite() && b > a) {
            return Err(Error::InvalidParameter {
                name: "support end",
                value: b,
                allowed: "finite and > the support start (the connector has a length)",
            });
        }
        // A single node stands for a blade of length ds: the support is on it whatever it is.
        if n > 1 && b > length * (1.0 + 1e-12) {
            return Err(Error::InvalidParameter {
                name: "support end",
                value: b,
                allowed: "<= the blade length (n - 1) * node_length",
            });
        }
        Ok(())
    }
}

/// The undamped modes of `body` on its support for `n` nodes spaced `ds`, with a lip of
/// `lip_mass` (kg/m; 0 for the body alone) riding on it as a rigid added mass: the
/// frequencies an engineer expects from the arm and the rail, lowest first.
pub fn body_modes(
    body: &Body,
    lip_mass: f64,
    n: usize,
    ds: f64,
    keep: modal::Keep,
) -> Result<modal::Modes> {
    check_non_negative("lip mass", lip_mass)?;
    // Any lip will do for the body's matrices; its mass is added below.
    let lip = LipParams {
        mass: 1.0,
        stiffness: 1.0,
        damping: 0.0,
        coupling_stiffness: 0.0,
        coupling_damping: 0.0,
    };
    let model = TwoLayerModel::new(&lip, body, n, ds)?;
    let mass: Vec<f64> = model
        .body_mass
        .iter()
        .map(|m| m + lip_mass * model.lip_weight)
        .collect();
    model.body_modes(&mass, keep)
}

/// The node weights `w_i` (m): `ds` inside, `ds / 2` at the two ends; `ds` for one node.
pub fn node_weights(n: usize, ds: f64) -> Vec<f64> {
    let mut w = vec![ds; n];
    if n > 1 {
        w[0] = 0.5 * ds;
        w[n - 1] = 0.5 * ds;
    }
    w
}

/// The arm's share of each node `a_i`: the fraction of the connector `[start, end]` that
/// node `i`'s cell covers (sums to 1; all on the node for a single node).
pub fn support_shares(n: usize, ds: f64, support: (f64, f64)) -> Vec<f64> {
    if n == 1 {
        return vec![1.0];
    }
    let (a, b) = support;
    let length = ds * (n - 1) as f64;
    let b = b.min(length);
    let span = b - a;
    (0..n)
        .map(|i| {
            let s = i as f64 * ds;
            let lo = (s - 0.5 * ds).max(0.0).max(a);
            let hi = (s + 0.5 * ds).min(length).min(b);
            ((hi - lo).max(0.0)) / span
        })
        .collect()
}

/// The two-layer model on `n` nodes spaced `ds`, per node (SI): every coefficient of the
/// discretised equations, shared by the integrators and the linear stability analysis.
///
/// Unknowns `x` (lip tip) and `y` (body), `n` each. With `L` the free–free chain Laplacian
/// (`2 x_i - x_{i-1} - x_{i+1}`, one neighbour at the ends) and `D` the `(n-2) x n` second
/// difference (`y_{i-1} - 2 y_i + y_{i+1}`):
///
/// ```text
/// M = diag(lip_mass, body_mass)
/// K = [[kc L + diag(tie_k), -diag(tie_k)], [-diag(tie_k), bend D^T D + diag(support_k + tie_k)]]
/// C = [[cc L + diag(tie_c), -diag(tie_c)], [-diag(tie_c), diag(body_c + tie_c)]]
/// ```
///
/// and the friction force `mu(V_i - x_i') N_i` on lip node `i`.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoLayerModel {
    /// Nodes.
    pub n: usize,
    /// Node spacing (m).
    pub ds: f64,
    /// The body's node weights `w_i` (m): `ds`, `ds/2` at the ends (the trapezoid rule that
    /// makes the free–free beam converge at second order).
    pub weights: Vec<f64>,
    /// The lip's node length (m): `ds` on every node, as the paper's chain
    /// ([`crate::dynamics::chain`]) has it, so that the lip on a fixed body is that chain.
    pub lip_weight: f64,
    /// Lip node masses `m_l ds` (kg).
    pub lip_mass: Vec<f64>,
    /// Lip–body tie stiffness per node `k_l ds` (N/m).
    pub tie_k: Vec<f64>,
    /// Lip–body tie damping per node `c_l ds` (N s/m).
    pub tie_c: Vec<f64>,
    /// Lip neighbour spring `k_c / ds` (N/m).
    pub kc: f64,
    /// Lip neighbour damper `c_c / ds` (N s/m).
    pub cc: f64,
    /// Body node masses `m_b w_i + m_a a_i` (kg).
    pub body_mass: Vec<f64>,
    /// Body damping to ground per node `c_b w_i + C_a a_i` (N s/m).
    pub body_c: Vec<f64>,
    /// Support stiffness per node `K_a a_i` (N/m).
    pub support_k: Vec<f64>,
    /// The bending coefficient `B / ds^3` (N/m) of `D^T D`.
    pub bend: f64,
}

impl TwoLayerModel {
    /// The model of `lip` on `body` for `n` nodes spaced `ds` (both validated here).
    pub fn new(lip: &LipParams, body: &Body, n: usize, ds: f64) -> Result<TwoLayerModel> {
        lip.validate()?;
        check_positive("node_length", ds)?;
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "number of nodes",
                value: 0.0,
                allowed: "at least 1",
            });
        }
        body.validate(n, ds)?;
        let p = &body.params;
        let weights = node_weights(n, ds);
        let shares = support_shares(n, ds, body.support);
        // The lip's nodes are the chain's: every one `ds` long (the body's ends are half
        // cells; the lip on a fixed body is then the paper's chain exactly).
        let scaled = |c: f64| vec![c * ds; n];
        let body_mass = weights
            .iter()
            .zip(&shares)
            .map(|(w, a)| p.mass * w + p.arm_mass * a)
            .collect();
        let body_c = weights
            .iter()
            .zip(&shares)
            .map(|(w, a)| p.damping * w + p.support_damping * a)
            .collect();
        Ok(TwoLayerModel {
            n,
            ds,
            lip_mass: scaled(lip.mass),
            tie_k: scaled(lip.stiffness),
            tie_c: scaled(lip.damping),
            kc: lip.coupling_stiffness / ds,
            cc: lip.coupling_damping / ds,
            body_mass,
            body_c,
            support_k: shares.iter().map(|a| p.support_stiffness * a).collect(),
            bend: p.bending_stiffness / (ds * ds * ds),
            weights,
            lip_weight: ds,
        })
    }

    /// Neighbours of node `i` along the lip (1 at a free end, 2 inside, 0 for one node).
    pub fn degree(&self, i: usize) -> f64 {
        match self.n {
            1 => 0.0,
            n if i == 0 || i == n - 1 => 1.0,
            _ => 2.0,
        }
    }

    /// The body's stiffness `bend D^T D + diag(support_k)` as its three upper bands
    /// `(diagonal, first, second)` (N/m), without the lip tie.
    pub fn body_stiffness_bands(&self) -> [Vec<f64>; 3] {
        let n = self.n;
        let mut b = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        // Each interior curvature i contributes bend * (1, -2, 1)^T (1, -2, 1) to rows and
        // columns i-1..i+1.
        const STENCIL: [f64; 3] = [1.0, -2.0, 1.0];
        for i in 1..n.saturating_sub(1) {
            for (r, &sr) in STENCIL.iter().enumerate() {
                for (c, &sc) in STENCIL.iter().enumerate().skip(r) {
                    b[c - r][i - 1 + r] += self.bend * sr * sc;
                }
            }
        }
        for (d, k) in b[0].iter_mut().zip(&self.support_k) {
            *d += k;
        }
        b
    }

    /// `y^T K_body y` (J x 2): bending and support, as a sum of squares.
    pub fn body_stiffness_energy(&self, y: &[f64]) -> f64 {
        let mut e = 0.0;
        for i in 1..self.n.saturating_sub(1) {
            let k = y[i - 1] - 2.0 * y[i] + y[i + 1];
            e += self.bend * k * k;
        }
        for (k, yi) in self.support_k.iter().zip(y) {
            e += k * yi * yi;
        }
        e
    }

    /// The body's undamped modes on its support for node masses `mass` (kg).
    pub fn body_modes(&self, mass: &[f64], keep: modal::Keep) -> Result<modal::Modes> {
        let energy = |y: &[f64]| self.body_stiffness_energy(y);
        modal::modes(&self.body_stiffness_bands(), mass, &energy, keep)
    }

    /// The bending force on the body `-bend D^T D y` (N) into `out`.
    pub fn bending_force(&self, y: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for i in 1..self.n.saturating_sub(1) {
            let m = self.bend * (y[i - 1] - 2.0 * y[i] + y[i + 1]);
            out[i - 1] -= m;
            out[i] += 2.0 * m;
            out[i + 1] -= m;
        }
    }

    /// Kinetic plus elastic energy of the state (J): both layers' kinetic energy, the lip
    /// coupling and tie springs, the bending and the support.
    pub fn stored_energy(&self, x: &[f64], vx: &[f64], y: &[f64], vy: &[f64]) -> f64 {
        let n = self.n;
        let mut e = 0.0;
        for i in 0..n {
            let d = x[i] - y[i];
            e += self.lip_mass[i] * vx[i] * vx[i]
                + self.body_mass[i] * vy[i] * vy[i]
                + self.tie_k[i] * d * d
                + self.support_k[i] * y[i] * y[i];
        }
        for i in 1..n {
            let d = x[i] - x[i - 1];
            e += self.kc * d * d;
        }
        for i in 1..n.saturating_sub(1) {
            let k = y[i - 1] - 2.0 * y[i] + y[i + 1];
            e += self.bend * k * k;
        }
        0.5 * e
    }

    /// The power taken by every damper of the state (W): the lip's coupling and tie, the
    /// body's own and the support's.
    pub fn damping_power(&self, vx: &[f64], vy: &[f64]) -> f64 {
        let mut p = 0.0;
        for i in 0..self.n {
            let d = vx[i] - vy[i];
            p += self.tie_c[i] * d * d + self.body_c[i] * vy[i] * vy[i];
        }
        for i in 1..self.n {
            let d = vx[i] - vx[i - 1];
            p += self.cc * d * d;
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(support: (f64, f64)) -> Body {
        Body {
            params: BodyParams {
                mass: 0.14,
                bending_stiffness: 19.0,
                damping: 1.0,
                support_stiffness: 5000.0,
                support_damping: 2.0,
                arm_mass: 0.05,
            },
            support,
            mode_cutoff: f64::INFINITY,
        }
    }

    fn lip() -> LipParams {
        LipParams {
            mass: 2.6e-3,
            stiffness: 1e4,
            damping: 0.5,
            coupling_stiffness: 0.34,
            coupling_damping: 1e-5,
        }
    }

    #[test]
    fn weights_and_shares_sum_to_the_blade_and_the_connector() {
        let (n, ds) = (11, 0.1);
        let w = node_weights(n, ds);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        for support in [(0.32, 0.41), (0.0, 1.0), (0.05, 0.15), (0.95, 1.0)] {
            let a = support_shares(n, ds, support);
            assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{support:?}");
            assert!(a.iter().all(|&x| (0.0..=1.0).contains(&x)));
        }
        // (0.32, 0.41): node 3's cell [0.25, 0.35] covers 0.03, node 4's [0.35, 0.45] 0.06.
        let a = support_shares(n, ds, (0.32, 0.41));
        assert!((a[3] - 1.0 / 3.0).abs() < 1e-12 && (a[4] - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn model_totals_are_the_per_length_values_times_the_length() {
        let (n, ds) = (101, 0.0065);
        let m = TwoLayerModel::new(&lip(), &body((0.3, 0.36)), n, ds).unwrap();
        let length = ds * 100.0;
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        // The lip's nodes are the chain's, each ds long: n ds = L + ds of lip; the body's
        // trapezoid weights sum to L.
        assert!((sum(&m.lip_mass) - 2.6e-3 * (length + ds)).abs() < 1e-15);
        assert!(m.tie_k.iter().all(|&k| k == m.tie_k[0]));
        assert!((sum(&m.body_mass) - (0.14 * length + 0.05)).abs() < 1e-14);
        assert!((sum(&m.support_k) - 5000.0).abs() < 1e-9);
        assert!((sum(&m.body_c) - (1.0 * length + 2.0)).abs() < 1e-12);
    }

    #[test]
    fn bending_bands_match_the_bending_force_and_vanish_on_rigid_motion() {
        let mut b = body((0.3, 0.36));
        b.params.support_stiffness = 0.0;
        let m = TwoLayerModel::new(&lip(), &b, 40, 0.0165).unwrap();
        let y: Vec<f64> = (0..40).map(|i| (0.3 * i as f64).sin()).collect();
        let mut f = vec![0.0; 40];
        m.bending_force(&y, &mut f);
        let bands = m.body_stiffness_bands();
        for i in 0..40 {
            let mut ky = bands[0][i] * y[i];
            for d in 1..3 {
                if i + d < 40 {
                    ky += bands[d][i] * y[i + d];
                }
                if i >= d {
                    ky += bands[d][i - d] * y[i - d];
                }
            }
            assert!(
                (ky + f[i]).abs() < 1e-9 * m.bend,
                "row {i}: {ky} vs {}",
                -f[i]
            );
        }
        let rigid: Vec<f64> = (0..40).map(|i| 0.2 + 0.01 * i as f64).collect();
        m.bending_force(&rigid, &mut f);
        assert!(f.iter().all(|v| v.abs() < 1e-9 * m.bend));
    }

    #[test]
    fn a_support_outside_the_blade_is_refused() {
        let l = lip();
        for support in [
            (-0.1, 0.1),
            (0.3, 0.3),
            (0.3, 0.2),
            (0.6, 0.7),
            (0.3, f64::NAN),
        ] {
            assert!(TwoLayerModel::new(&l, &body(support), 101, 0.0065).is_err());
        }
        let mut b = body((0.3, 0.36));
        b.mode_cutoff = 0.0;
        assert!(TwoLayerModel::new(&l, &b, 101, 0.0065).is_err());
    }
}
