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
//! The right-hand side works on structure-of-arrays slices and per-mass coefficients, one SIMD
//! vector of nodes at a time ([`crate::kernels::lanes`]), over arrays padded with zero ghost
//! nodes so that the free ends need no special case ([`PAD`]); see
//! [`crate::dynamics::integrate`] for the fused RK4 passes.
use crate::dynamics::friction::Mu;
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::kernels::lanes::Lanes;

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
        let (k, c, kc, cc) = (
            self.k * inv_m,
            self.c * inv_m,
            self.kc * inv_m,
            self.cc * inv_m,
        );
        Coef {
            k,
            c,
            kc,
            cc,
            k_int: k + 2.0 * kc,
            c_int: c + 2.0 * cc,
            k_end: k + kc,
            c_end: c + cc,
        }
    }
}

/// Per-mass coefficients used by the kernels (1/s^2 and 1/s). A node's own coefficient
/// includes its neighbour springs/dampers: `k + 2 k_c` inside the chain, `k + k_c` at a free
/// end, `k` for a single node (so that `k x + k_c (2x - x_l - x_r) = (k + 2k_c) x - k_c (x_l + x_r)`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coef {
    pub k: f64,
    pub c: f64,
    pub kc: f64,
    pub cc: f64,
    pub k_int: f64,
    pub c_int: f64,
    pub k_end: f64,
    pub c_end: f64,
}

/// The acceleration of one vector of nodes and its two parts that do work, all per unit mass:
/// returns `(a, f, d)` with `f = mu(omega r - v) N/m` (friction), `d = c v + c_c Lv`
/// (damping) and `a = f - (k x + k_c Lx) - d`, from the sums of the neighbours' `x` and `v`
/// (`nb.0`, `nb.1`) and the nodes' own coefficients `k0`, `c0` (`nb.2`, `nb.3`, see
/// [`Coef`] and [`NodeConsts`]). Written once for every [`Lanes`] type, so that every
/// instruction set computes the same bits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn node_accel<L: Lanes, M: Mu>(
    law: &M,
    co: &Coef,
    omega: f64,
    r: L,
    nm: L,
    x: L,
    v: L,
    nb: (L, L, L, L),
) -> (L, L, L) {
    let (nx, nv, k0, c0) = nb;
    let u = L::splat(omega).fma(r, v.neg());
    let f = law.mu_v(u).mul(nm);
    let d = c0.fma(v, L::splat(co.cc).mul(nv).neg());
    let s = k0.fma(x, L::splat(co.kc).mul(nx).neg());
    (f.sub(s.add(d)), f, d)
}

/// Node arrays of the kernels are padded: node `i` sits at index `PAD + i`. The slots around
/// the chain are zero nodes: index `PAD - 1` and `PAD + n` are the ghosts beside the free
/// ends (always zero, so an end node's neighbour sum is its one real neighbour and its own
/// coefficients `k0`, `c0` hold the free-end values), and the phantom nodes after them (zero
/// coefficients, zero force) fill whole vectors. So one uniform vector loop covers the chain,
/// with no scalar ends, and computes exactly the free-end formulas: `0 + x_1 = x_1`.
pub(crate) const PAD: usize = 8;

/// The widest lane type (AVX-512: 8 doubles); padded lengths are whole multiples of it.
pub(crate) const MAX_LANES: usize = 8;

/// Length of a padded node array for `n` nodes: the left pad, whole vectors of the widest
/// lane type over the nodes, and one more vector (the right ghost and the last neighbour load).
pub(crate) fn padded_len(n: usize) -> usize {
    PAD + n.div_ceil(MAX_LANES) * MAX_LANES + MAX_LANES
}

/// A zeroed padded node array whose node 0 starts on a 64-byte boundary (whole-vector loads
/// and stores of the nodes do not straddle cache lines). Safe code: a `Vec` with up to 7
/// extra values in front and an offset.
#[derive(Debug, Clone)]
pub(crate) struct NodeBuf {
    data: Vec<f64>,
    offset: usize,
    len: usize,
}

impl NodeBuf {
    /// Zeros for `n` nodes (ghosts and phantoms included).
    pub(crate) fn zeros(n: usize) -> NodeBuf {
        NodeBuf::zeros_len(padded_len(n))
    }

    /// `len` zeros whose element `PAD` starts on a 64-byte boundary (with `len` a multiple of
    /// 8, so is every `PAD + 8 k`: a run of padded node arrays, end to end).
    pub(crate) fn zeros_len(len: usize) -> NodeBuf {
        let data = vec![0.0; len + MAX_LANES - 1];
        // Node 0 at PAD is 64-byte aligned when the slice start is (PAD * 8 = 64 bytes).
        let misalign = (data.as_ptr() as usize / std::mem::size_of::<f64>()) % MAX_LANES;
        let offset = (MAX_LANES - misalign) % MAX_LANES;
        NodeBuf { data, offset, len }
    }

    /// The node values `vals` (length n) padded with zeros.
    pub(crate) fn from_nodes(vals: &[f64]) -> NodeBuf {
        let mut b = NodeBuf::zeros(vals.len());
        b.nodes_mut(vals.len()).copy_from_slice(vals);
        b
    }

    /// The whole padded array.
    #[inline(always)]
    pub(crate) fn all(&self) -> &[f64] {
        &self.data[self.offset..self.offset + self.len]
    }

    /// The whole padded array, mutable.
    #[inline(always)]
    pub(crate) fn all_mut(&mut self) -> &mut [f64] {
        &mut self.data[self.offset..self.offset + self.len]
    }

    /// The `n` node values.
    #[inline(always)]
    pub(crate) fn nodes(&self, n: usize) -> &[f64] {
        &self.all()[PAD..PAD + n]
    }

    /// The `n` node values, mutable.
    #[inline(always)]
    pub(crate) fn nodes_mut(&mut self, n: usize) -> &mut [f64] {
        &mut self.all_mut()[PAD..PAD + n]
    }
}

/// The per-node constants of the kernels, padded: radius, and the own per-mass stiffness and
/// damping `k0`, `c0` (`k + 2 k_c` inside the chain, `k + k_c` at a free end, `k` for a
/// single node; zero on ghosts and phantoms).
#[derive(Debug, Clone)]
pub(crate) struct NodeConsts {
    pub n: usize,
    pub co: Coef,
    pub r: NodeBuf,
    pub k0: NodeBuf,
    pub c0: NodeBuf,
    /// 1 on the nodes, 0 on ghosts and phantoms (masks per-node quantities in reductions).
    pub live: NodeBuf,
}

impl NodeConsts {
    pub(crate) fn new(chain: &Chain, radius: &[f64]) -> NodeConsts {
        let n = radius.len();
        let co = chain.coef();
        let mut k0 = NodeBuf::zeros(n);
        let mut c0 = NodeBuf::zeros(n);
        {
            let (k0, c0) = (k0.nodes_mut(n), c0.nodes_mut(n));
            if n == 1 {
                k0[0] = co.k;
                c0[0] = co.c;
            } else {
                k0.fill(co.k_int);
                c0.fill(co.c_int);
                for end in [0, n - 1] {
                    k0[end] = co.k_end;
                    c0[end] = co.c_end;
                }
            }
        }
        let mut live = NodeBuf::zeros(n);
        live.nodes_mut(n).fill(1.0);
        NodeConsts {
            n,
            co,
            r: NodeBuf::from_nodes(radius),
            k0,
            c0,
            live,
        }
    }
}

/// Cut padded node arrays to [`padded_len`]`(n)`: `cut!(n => a, b; c, d)` rebinds `a`, `b`
/// (read) and `c`, `d` (written). A shorter array is a bug and panics here. Kernels cut every
/// array they touch before their loop body, which is what makes the unchecked loads and
/// stores of [`ld`] and [`st`] in a [`for_vectors`] body safe.
macro_rules! cut {
    ($n:expr => $($a:ident),* ; $($w:ident),* $(,)?) => {
        let len = $crate::dynamics::chain::padded_len($n);
        $(let $a: &[f64] = &$a[..len];)*
        $(let $w: &mut [f64] = &mut $w[..len];)*
    };
}
pub(crate) use cut;

/// Visit the chain one vector of `$V` at a time: `$body!(j)` for `j = PAD, PAD + W, ...`
/// while `j < PAD + n` (the last vector may run into the right ghost and the phantoms; the
/// caller zeroes the ghost slot of what it wrote afterwards, see [`zero_ghost`]). With every
/// array cut to `padded_len(n)` ([`cut`]), each access of the body at `j - 1`, `j`, `j + 1` is
/// in bounds: `j - 1 >= PAD - 1` and `j + 1 + W <= PAD + n.div_ceil(8) * 8 + 1 <=
/// padded_len(n)` (W divides 8).
macro_rules! for_vectors {
    ($V:ty, $n:expr, $body:ident) => {{
        let end = $crate::dynamics::chain::PAD + $n;
        let mut j = $crate::dynamics::chain::PAD;
        while j < end {
            $body!(j);
            j += <$V>::LANES;
        }
    }};
}
pub(crate) use for_vectors;

/// Load the vector of padded node array `$a` at index `$j`, inside a [`for_vectors`] body.
macro_rules! ld {
    ($V:ty, $a:expr, $j:expr) => {
        // SAFETY: in bounds by the loop bounds and the cut of `for_vectors` (see there).
        unsafe { <$V>::load_at($a, $j) }
    };
}
pub(crate) use ld;

/// Store `$val` into padded node array `$a` at index `$j`, inside a [`for_vectors`] body.
macro_rules! st {
    ($V:ty, $val:expr, $a:expr, $j:expr) => {{
        let val = $val;
        // SAFETY: in bounds by the loop bounds and the cut of `for_vectors` (see there).
        unsafe { <$V>::store_at(val, $a, $j) }
    }};
}
pub(crate) use st;

/// The neighbour sums and own coefficients `(nx, nv, k0, c0)` of the vector of nodes at
/// padded index `$j`, for [`node_accel`], inside a [`for_vectors`] body.
macro_rules! neighbours {
    ($V:ty, $k0:expr, $c0:expr, $x:expr, $v:expr, $j:expr) => {{
        let j: usize = $j;
        let nx = ld!($V, $x, j - 1).add(ld!($V, $x, j + 1));
        let nv = ld!($V, $v, j - 1).add(ld!($V, $v, j + 1));
        (nx, nv, ld!($V, $k0, j), ld!($V, $c0, j))
    }};
}
pub(crate) use neighbours;

/// Reset the right ghost slot (`PAD + n`) of arrays a sweep wrote (the last vector covers it
/// when `n` is not a whole number of vectors): the next sweep reads it as node n-1's
/// neighbour, which must be zero.
#[inline(always)]
pub(crate) fn zero_ghost(n: usize, arrays: &mut [&mut [f64]]) {
    for a in arrays.iter_mut() {
        a[PAD + n] = 0.0;
    }
}
