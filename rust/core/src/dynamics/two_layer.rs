//! The two-layer blade ([`crate::dynamics::body`]) as the integrators see it: the lip tip
//! `x` at every node, the body in its kept undamped modes `y = Phi q` ([`ModalBody`]), and
//! the right-hand side one SIMD vector of lip nodes at a time, beside the chain's
//! ([`crate::dynamics::chain::node_accel`]).
//!
//! Per lip node (per unit lip mass `m_l w_i`), with `g_i = (Phi u)_i`, `u = (k_l q + c_l q') / m_l`
//! (the body's pull through the tie):
//! `x_i'' = mu(V_i - x_i') N_i / (m_l w_i) - (k0 x_i - kn_i (x_{i-1} + x_{i+1}))
//!          - (c0 x_i' - cn_i (x'_{i-1} + x'_{i+1})) + g_i`,
//! `kn = (k_c / ds) / (m_l ds)`, `k0_i = k_l / m_l + deg_i kn` (`deg_i` = 2 inside, 1 at a
//! free end: every lip node is `ds` long, as the chain's), and the same for damping.
//! Per mode: `q'' = Phi^T h - K_q q - D_q q'` with `h_i = ds (k_l x_i + c_l x_i')`,
//! `K_q = diag(omega^2) + Phi^T diag(k_l ds) Phi`, `D_q = Phi^T diag(c_b w + C_a a + c_l ds) Phi`
//! (`w_i` the body's node weights).
//!
//! The lip nodes' arrays are padded as the chain's ([`crate::dynamics::chain::PAD`]), every
//! per-node coefficient zero on the ghosts and phantoms, so those slots stay exactly zero and
//! the ends need no special case. The projection `Phi^T h` is summed in eight stripes by node
//! index mod 8 ([`crate::kernels::lanes::Stripes`]' rule), so every instruction set gives the
//! same bits.
use crate::dynamics::body::modal::{Keep, Modes};
use crate::dynamics::body::{Body, TwoLayerModel};
use crate::dynamics::chain::{padded_len, LipParams, NodeBuf, PAD};
use crate::dynamics::friction::{FrictionLaw, Mu};
use crate::dynamics::stability::StabilityLimit;
use crate::error::Result;
use crate::kernels::lanes::Lanes;

/// The body in its kept modes, with the reduced tie and damping matrices.
#[derive(Debug, Clone)]
pub struct ModalBody {
    /// The kept modes (mass-normalised shapes, unpadded).
    pub modes: Modes,
    /// The shapes as padded node arrays end to end (mode `k` at `k * padded_len(n)`; zero on
    /// ghosts and phantoms).
    pub(crate) phi: NodeBuf,
    /// The padded length of one shape.
    pub(crate) stride: usize,
    /// `K_q` row-major (count x count), 1/s^2.
    pub kq: Vec<f64>,
    /// `D_q` row-major, 1/s.
    pub dq: Vec<f64>,
    /// Largest |shape| of each mode (m per unit modal coordinate): the nodal size of a modal
    /// error, for dopri5's norm.
    pub peak: Vec<f64>,
}

impl ModalBody {
    /// Modes of `model`'s body up to `cutoff` Hz, and the reduced matrices.
    pub fn new(model: &TwoLayerModel, cutoff: f64) -> Result<ModalBody> {
        let w_cut = 2.0 * std::f64::consts::PI * cutoff;
        let keep = if cutoff.is_finite() {
            Keep::Below(w_cut * w_cut)
        } else {
            Keep::Below(f64::INFINITY)
        };
        let modes = model.body_modes(&model.body_mass, keep)?;
        let nb = modes.count();
        let n = model.n;
        let project = |diag: &dyn Fn(usize) -> f64| -> Vec<f64> {
            let mut out = vec![0.0; nb * nb];
            for k in 0..nb {
                for l in k..nb {
                    let (a, b) = (modes.shape(k), modes.shape(l));
                    let v: f64 = (0..n).map(|i| a[i] * diag(i) * b[i]).sum();
                    out[k * nb + l] = v;
                    out[l * nb + k] = v;
                }
            }
            out
        };
        let mut kq = project(&|i| model.tie_k[i]);
        for (k, w2) in modes.omega2.iter().enumerate() {
            kq[k * nb + k] += w2;
        }
        let dq = project(&|i| model.body_c[i] + model.tie_c[i]);
        let stride = padded_len(n);
        let mut phi = NodeBuf::zeros_len(nb * stride);
        for k in 0..nb {
            phi.all_mut()[k * stride + PAD..k * stride + PAD + n].copy_from_slice(modes.shape(k));
        }
        let peak = (0..nb)
            .map(|k| modes.shape(k).iter().fold(0.0_f64, |m, v| m.max(v.abs())))
            .collect();
        Ok(ModalBody {
            modes,
            phi,
            stride,
            kq,
            dq,
            peak,
        })
    }

    /// Number of kept modes.
    pub fn count(&self) -> usize {
        self.modes.count()
    }

    /// Modal coordinates of a nodal body state `y` (mass-weighted projection
    /// `q = Phi^T M y`; exact for a state in the kept modes).
    pub fn project(&self, body_mass: &[f64], y: &[f64]) -> Vec<f64> {
        (0..self.count())
            .map(|k| {
                let s = self.modes.shape(k);
                (0..y.len()).map(|i| s[i] * body_mass[i] * y[i]).sum()
            })
            .collect()
    }

    /// The nodal values `Phi q` at the nodes `nodes` into `out`.
    pub fn nodal_at(&self, q: &[f64], nodes: &[usize], out: &mut [f64]) {
        for (o, &i) in out.iter_mut().zip(nodes) {
            let mut s = 0.0;
            for (k, &qk) in q.iter().enumerate() {
                s += self.modes.shape(k)[i] * qk;
            }
            *o = s;
        }
    }

    /// The modal accelerations `Q - K_q q - D_q p` into `out` (the same order on every path).
    pub fn accel(&self, force: &[f64], q: &[f64], p: &[f64], out: &mut [f64]) {
        let nb = self.count();
        for k in 0..nb {
            let (kr, dr) = (
                &self.kq[k * nb..(k + 1) * nb],
                &self.dq[k * nb..(k + 1) * nb],
            );
            let mut s = 0.0;
            for l in 0..nb {
                s += kr[l] * q[l] + dr[l] * p[l];
            }
            out[k] = force[k] - s;
        }
    }

    /// The power of the body's dampers and the tie's body side `p^T D_q p` (W).
    pub fn damping_power(&self, p: &[f64]) -> f64 {
        let nb = self.count();
        let mut s = 0.0;
        for k in 0..nb {
            let mut r = 0.0;
            for l in 0..nb {
                r += self.dq[k * nb + l] * p[l];
            }
            s += p[k] * r;
        }
        s
    }
}

/// Everything the two-layer kernels read: padded per-node lip coefficients (per unit lip
/// mass), the modal body, and the model they come from.
#[derive(Debug, Clone)]
pub struct TwoLayer {
    /// The discretised model.
    pub model: TwoLayerModel,
    /// The body in its kept modes.
    pub body: ModalBody,
    pub(crate) n: usize,
    pub(crate) r: NodeBuf,
    /// `1 / (m_l w_i)`.
    pub(crate) inv_mass: Vec<f64>,
    /// `m_l w_i` (kg), padded.
    pub(crate) lip_mass: NodeBuf,
    pub(crate) kn: NodeBuf,
    pub(crate) cn: NodeBuf,
    /// The lip's own stiffness and damping per unit mass (1/s^2, 1/s), padded: the tie plus
    /// one neighbour spring per neighbour (zero on ghosts and phantoms).
    pub(crate) k0: NodeBuf,
    pub(crate) c0: NodeBuf,
    /// `k_l / m_l`, `c_l / m_l` (1/s^2, 1/s).
    pub(crate) kl: f64,
    pub(crate) cl: f64,
    /// `k_l`, `c_l`: the tie's pull on the body per unit length (`h = w (k_l x + c_l x')`).
    pub(crate) kl_force: f64,
    pub(crate) cl_force: f64,
    /// The lip's node lengths (m, `ds` on every node), padded: the tie's pull on the body is
    /// `h_i = ds (k_l x_i + c_l x_i')`.
    pub(crate) weight: NodeBuf,
}

impl TwoLayer {
    /// The lip `lip` on `body` at nodes of radius `radius` spaced `ds`.
    pub fn new(lip: &LipParams, body: &Body, radius: &[f64], ds: f64) -> Result<TwoLayer> {
        let n = radius.len();
        let model = TwoLayerModel::new(lip, body, n, ds)?;
        let modal = ModalBody::new(&model, body.mode_cutoff)?;
        let inv_mass: Vec<f64> = model.lip_mass.iter().map(|m| 1.0 / m).collect();
        let per_node =
            |f: &dyn Fn(usize) -> f64| NodeBuf::from_nodes(&(0..n).map(f).collect::<Vec<f64>>());
        let (kl, cl) = (lip.stiffness / lip.mass, lip.damping / lip.mass);
        // Neighbours of node i on the free-ended lip.
        let degree = |i: usize| -> f64 {
            match n {
                1 => 0.0,
                _ if i == 0 || i == n - 1 => 1.0,
                _ => 2.0,
            }
        };
        Ok(TwoLayer {
            kn: per_node(&|i| if n > 1 { model.kc * inv_mass[i] } else { 0.0 }),
            cn: per_node(&|i| if n > 1 { model.cc * inv_mass[i] } else { 0.0 }),
            k0: per_node(&|i| kl + degree(i) * model.kc * inv_mass[i]),
            c0: per_node(&|i| cl + degree(i) * model.cc * inv_mass[i]),
            r: NodeBuf::from_nodes(radius),
            n,
            inv_mass,
            kl,
            cl,
            weight: NodeBuf::from_nodes(&vec![model.lip_weight; n]),
            lip_mass: NodeBuf::from_nodes(&model.lip_mass),
            kl_force: lip.stiffness,
            cl_force: lip.damping,
            body: modal,
            model,
        })
    }

    /// Number of kept body modes.
    pub fn modes(&self) -> usize {
        self.body.count()
    }

    /// `u = (k_l q + c_l p) / m_l` (the tie's pull on the lip, in modal coordinates).
    pub(crate) fn pull(&self, q: &[f64], p: &[f64], u: &mut [f64]) {
        for ((u, &q), &p) in u.iter_mut().zip(q).zip(p) {
            *u = self.kl * q + self.cl * p;
        }
    }

    /// The kinetic plus elastic energy (J) of lip state `(x, v)` (node values) and modal body
    /// state `(q, p)`.
    pub fn stored_energy(&self, x: &[f64], v: &[f64], q: &[f64], p: &[f64]) -> f64 {
        let all: Vec<usize> = (0..self.n).collect();
        let (mut y, mut vy) = (vec![0.0; self.n], vec![0.0; self.n]);
        self.body.nodal_at(q, &all, &mut y);
        self.body.nodal_at(p, &all, &mut vy);
        self.model.stored_energy(x, v, &y, &vy)
    }

    /// The RK4 stability estimate for normal forces up to `n_max[i]` on node `i` (N).
    pub fn rk4_limit(&self, law: &FrictionLaw, n_max: &[f64]) -> StabilityLimit {
        let g = self.gershgorin(law, n_max);
        let omega_max = g.kappa_hi.max(0.0).sqrt();
        let rate = g.delta_lo.abs().max(g.delta_hi.abs());
        let zeta_max = if g.kappa_lo > 0.0 {
            g.delta_hi / (2.0 * g.kappa_lo.sqrt())
        } else {
            f64::INFINITY
        };
        StabilityLimit::from_bounds(omega_max, rate, zeta_max)
    }

    /// Gershgorin bounds of the mass-scaled stiffness and damping (with the friction slope's
    /// range on the lip) of the reduced system: lip nodes (mass `m_l w_i`) and modes (mass 1).
    /// As for the chain ([`crate::dynamics::stability`]), every eigenvalue solves
    /// `lambda^2 + delta lambda + kappa = 0` with `kappa`, `delta` in these ranges.
    fn gershgorin(&self, law: &FrictionLaw, n_max: &[f64]) -> Bounds {
        let (m, nb, n) = (&self.model, self.modes(), self.n);
        let (s_lo, s_hi) = law.slope_bounds();
        let mut b = Bounds::default();
        let sqm: Vec<f64> = m.lip_mass.iter().map(|v| v.sqrt()).collect();
        // Row sums of |tie x mode| couplings, per lip node and per mode.
        let mut tie_k_mode = vec![0.0; nb];
        let mut tie_c_mode = vec![0.0; nb];
        for i in 0..n {
            let (mut rk, mut rc) = (0.0, 0.0);
            for k in 0..nb {
                let phi = self.body.modes.shape(k)[i].abs() / sqm[i];
                rk += m.tie_k[i] * phi;
                rc += m.tie_c[i] * phi;
                tie_k_mode[k] += m.tie_k[i] * phi;
                tie_c_mode[k] += m.tie_c[i] * phi;
            }
            let nbr = |c: f64| -> f64 {
                [i.checked_sub(1), (i + 1 < n).then_some(i + 1)]
                    .into_iter()
                    .flatten()
                    .map(|j| c / (sqm[i] * sqm[j]))
                    .sum()
            };
            let kd = (m.tie_k[i] + m.degree(i) * m.kc) / m.lip_mass[i];
            let cd = (m.tie_c[i] + m.degree(i) * m.cc) / m.lip_mass[i];
            let fr = n_max[i] / m.lip_mass[i];
            let (ko, co) = (nbr(m.kc) + rk, nbr(m.cc) + rc);
            b.include(
                kd - ko,
                kd + ko,
                cd + (s_lo * fr).min(0.0) - co,
                cd + (s_hi * fr).max(0.0) + co,
            );
        }
        for k in 0..nb {
            let row = |a: &[f64]| -> (f64, f64) {
                let off: f64 = (0..nb)
                    .filter(|&l| l != k)
                    .map(|l| a[k * nb + l].abs())
                    .sum();
                (a[k * nb + k], off)
            };
            let (kd, ko) = row(&self.body.kq);
            let (cd, co) = row(&self.body.dq);
            let (ko, co) = (ko + tie_k_mode[k], co + tie_c_mode[k]);
            b.include(kd - ko, kd + ko, cd - co, cd + co);
        }
        b
    }
}

/// Ranges of `kappa` and `delta` (see [`TwoLayer::gershgorin`]).
#[derive(Debug, Clone, Copy)]
struct Bounds {
    kappa_lo: f64,
    kappa_hi: f64,
    delta_lo: f64,
    delta_hi: f64,
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            kappa_lo: f64::INFINITY,
            kappa_hi: 0.0,
            delta_lo: 0.0,
            delta_hi: 0.0,
        }
    }
}

impl Bounds {
    fn include(&mut self, k_lo: f64, k_hi: f64, d_lo: f64, d_hi: f64) {
        self.kappa_lo = self.kappa_lo.min(k_lo);
        self.kappa_hi = self.kappa_hi.max(k_hi);
        self.delta_lo = self.delta_lo.min(d_lo);
        self.delta_hi = self.delta_hi.max(d_hi);
    }
}

/// The stage inputs the lip-vector evaluation reads, cut to the padded length.
pub(crate) struct StageView<'a> {
    pub tl: &'a TwoLayer,
    pub omega: f64,
    /// `N_i / (m_l w_i)`, padded.
    pub nm: &'a [f64],
    /// Lip stage state, padded.
    pub x: &'a [f64],
    pub v: &'a [f64],
}

/// What one vector of lip nodes gives: the acceleration, the tie's pull on the body `h`
/// (before `Phi^T`), the friction power and the damping power (both per unit lip mass; the
/// damping one with the tie's cross term, see [`lip_vector`]).
pub(crate) struct LipVector<V> {
    pub a: V,
    pub h: V,
    pub power_friction: V,
    pub power_damping: V,
}

/// The lip acceleration at vector `j` of the stage `s`, given the body's pull `g = (Phi u)_j`
/// there (and, for the energy, the body's velocity `gv = (Phi p)_j`), and
/// `h = w (k_l x + c_l x')`. With `E` also the powers: friction `f x'` and damping
/// `x' (d - 2 c_l y')` per unit lip mass (`d` the lip's own damping force: with `p^T D_q p` this
/// is every damper's power).
///
/// # Safety
/// Every array of `s` is cut to the padded length of `s.tl.n` nodes and `j` is a vector
/// start of [`crate::dynamics::chain::for_vectors`].
#[inline(always)]
pub(crate) unsafe fn lip_vector<V: Lanes, M: Mu, const E: bool>(
    law: &M,
    s: &StageView<'_>,
    j: usize,
    g: V,
    gv: V,
) -> LipVector<V> {
    use crate::dynamics::chain::ld;
    let tl = s.tl;
    let (x, v) = (ld!(V, s.x, j), ld!(V, s.v, j));
    let nx = ld!(V, s.x, j - 1).add(ld!(V, s.x, j + 1));
    let nv = ld!(V, s.v, j - 1).add(ld!(V, s.v, j + 1));
    let w = ld!(V, tl.weight.all(), j);
    let h = w.mul(V::splat(tl.cl_force).fma(v, V::splat(tl.kl_force).mul(x)));
    let u = V::splat(s.omega).fma(ld!(V, tl.r.all(), j), v.neg());
    let f = law.mu_v(u).mul(ld!(V, s.nm, j));
    let d = ld!(V, tl.c0.all(), j).fma(v, ld!(V, tl.cn.all(), j).mul(nv).neg());
    let k = ld!(V, tl.k0.all(), j).fma(x, ld!(V, tl.kn.all(), j).mul(nx).neg());
    let a = f.sub(k.add(d)).add(g);
    let zero = V::splat(0.0);
    let (pf, pd) = if E {
        (f.mul(v), v.mul(V::splat(-2.0 * tl.cl).fma(gv, d)))
    } else {
        (zero, zero)
    };
    LipVector {
        a,
        h,
        power_friction: pf,
        power_damping: pd,
    }
}

/// Nodes per block of a two-layer pass: each block computes the body's pull on its nodes,
/// their lip accelerations and their share of the body force while the block's rows of the
/// mode shapes are in L1 (the shapes themselves, a few dozen KB, are not).
pub(crate) const BLOCK_NODES: usize = 64;

/// The body's side of one pass over the lip: the modal coefficients of the pull (`u`, and
/// `p` for the energy), the nodal pull `g = Phi u` and `gv = Phi p` and the tie's nodal pull
/// `h` (padded), and the running stripes of `Phi^T h` (eight per mode).
pub(crate) struct Pull<'a> {
    pub u: &'a [f64],
    pub p: &'a [f64],
    pub g: &'a mut [f64],
    pub gv: &'a mut [f64],
    pub h: &'a mut [f64],
    pub stripes: &'a mut [f64],
}

/// Visit the lip vectors of a two-layer pass block by block ([`BLOCK_NODES`]): before each
/// block the pull `g` (and with `$E` `gv`) on it ([`nodal_sum`]), then `$body!(j, g_j, gv_j)`
/// for each vector of it (the body must store its `h` into `$pull.h`), then the block's share
/// of the body force ([`add_body_force`]). The same vectors, in the same order, as
/// [`crate::dynamics::chain::for_vectors`].
macro_rules! for_blocks {
    ($V:ty, $E:expr, $tl:expr, $pull:expr, $body:ident) => {{
        use $crate::dynamics::chain::{MAX_LANES, PAD};
        use $crate::dynamics::two_layer::{add_body_force, nodal_sum, BLOCK_NODES};
        let tl: &$crate::dynamics::two_layer::TwoLayer = $tl;
        let end = PAD + tl.n;
        let end8 = PAD + tl.n.div_ceil(MAX_LANES) * MAX_LANES;
        let mut b0 = PAD;
        while b0 < end {
            let b1 = (b0 + BLOCK_NODES).min(end8);
            nodal_sum::<$V>(tl, $pull.u, $pull.g, (b0, b1));
            if $E {
                nodal_sum::<$V>(tl, $pull.p, $pull.gv, (b0, b1));
            }
            let mut j = b0;
            while j < b1.min(end) {
                // SAFETY: j < end8 <= the padded length; g, gv hold it (cut by the caller).
                let (gj, gvj) =
                    unsafe { (<$V>::load_at(&*$pull.g, j), <$V>::load_at(&*$pull.gv, j)) };
                $body!(j, gj, gvj);
                j += <$V>::LANES;
            }
            add_body_force::<$V>(tl, &*$pull.h, (b0, b1), $pull.stripes);
            b0 = b1;
        }
    }};
}
pub(crate) use for_blocks;

/// `out = Phi c` on the vectors of nodes in `[lo, hi)` (padded indices, `lo` a vector start):
/// each node sums its modes in order by fused multiply-adds from zero (the same bits on every
/// instruction set), four modes per sweep of the range, the nodes side by side.
#[inline(always)]
pub(crate) fn nodal_sum<V: Lanes>(
    tl: &TwoLayer,
    c: &[f64],
    out: &mut [f64],
    (lo, hi): (usize, usize),
) {
    let (phi, stride) = (tl.body.phi.all(), tl.body.stride);
    let modes = c.len().min(tl.body.count());
    let hi = hi.min(PAD + tl.n.div_ceil(8) * 8).min(out.len());
    let mut j = lo;
    while j < hi {
        // SAFETY: j + LANES <= hi <= out.len(); mode m's rows end at (m + 1) stride >= its
        // offset + hi.
        unsafe { V::splat(0.0).store_at(out, j) };
        j += V::LANES;
    }
    let mut m = 0;
    while m < modes {
        let block = (modes - m).min(4);
        let row = |k: usize| &phi[(m + k.min(block - 1)) * stride..][..stride];
        let (f0, f1, f2, f3) = (row(0), row(1), row(2), row(3));
        let cs: [V; 4] = std::array::from_fn(|k| V::splat(if k < block { c[m + k] } else { 0.0 }));
        let mut j = lo;
        while j < hi {
            // SAFETY: as above; every row has `stride >= hi` values.
            unsafe {
                let mut acc = V::load_at(out, j);
                acc = V::load_at(f0, j).fma(cs[0], acc);
                if block > 1 {
                    acc = V::load_at(f1, j).fma(cs[1], acc);
                }
                if block > 2 {
                    acc = V::load_at(f2, j).fma(cs[2], acc);
                }
                if block > 3 {
                    acc = V::load_at(f3, j).fma(cs[3], acc);
                }
                acc.store_at(out, j);
            }
            j += V::LANES;
        }
        m += block;
    }
}

/// Add the nodes `[lo, hi)` (padded indices, whole groups of eight from `PAD`) to the running
/// stripes of the body force `Phi^T h`: per mode, eight stripes (node index mod 8) summed node
/// by node with fused multiply-adds (phantoms add zero); eight, four, then one mode at a time
/// so that their sums run side by side. The same bits on every instruction set.
#[inline(always)]
pub(crate) fn add_body_force<V: Lanes>(
    tl: &TwoLayer,
    h: &[f64],
    (lo, hi): (usize, usize),
    stripes: &mut [f64],
) {
    let (phi, stride, count) = (tl.body.phi.all(), tl.body.stride, tl.body.count());
    let row = |k: usize| &phi[k * stride..(k + 1) * stride];
    let mut k = 0;
    while k + 8 <= count {
        let rows: [&[f64]; 8] = std::array::from_fn(|b| row(k + b));
        stripe_dots::<V, 8>(rows, h, (lo, hi), &mut stripes[8 * k..8 * (k + 8)]);
        k += 8;
    }
    while k + 4 <= count {
        let rows = [0, 1, 2, 3].map(|b| row(k + b));
        stripe_dots::<V, 4>(rows, h, (lo, hi), &mut stripes[8 * k..8 * (k + 4)]);
        k += 4;
    }
    for k in k..count {
        stripe_dots::<V, 1>([row(k)], h, (lo, hi), &mut stripes[8 * k..8 * (k + 1)]);
    }
}

/// Add `a_b[i] h[i]` over `i` in `[lo, hi)` to the eight stripes (`i mod 8`) of each of `B`
/// rows, held in `stripes` (`8 B` values) between calls and in registers during one.
#[inline(always)]
fn stripe_dots<V: Lanes, const B: usize>(
    a: [&[f64]; B],
    h: &[f64],
    (lo, hi): (usize, usize),
    stripes: &mut [f64],
) {
    use crate::dynamics::chain::MAX_LANES;
    let per = MAX_LANES / V::LANES;
    let mut acc = [[V::splat(0.0); MAX_LANES]; B];
    for b in 0..B {
        for s in 0..per {
            acc[b][s] = V::load(&stripes[8 * b + s * V::LANES..]);
        }
    }
    let hi = hi.min(h.len());
    let mut j = lo;
    while j + MAX_LANES <= hi {
        for s in 0..per {
            let i = j + s * V::LANES;
            // SAFETY: i + LANES <= j + 8 <= hi <= h.len(), and every row is as long as h's
            // padded length.
            let x = unsafe { V::load_at(h, i) };
            for b in 0..B {
                let f = unsafe { V::load_at(a[b], i) };
                acc[b][s] = f.fma(x, acc[b][s]);
            }
        }
        j += MAX_LANES;
    }
    for b in 0..B {
        for s in 0..per {
            acc[b][s].store(&mut stripes[8 * b + s * V::LANES..]);
        }
    }
}

/// The body force of a pass from its stripes (each mode's eight, in order), which are reset
/// to zero for the next pass.
pub(crate) fn take_force(stripes: &mut [f64], force: &mut [f64]) {
    for (f, st) in force.iter_mut().zip(stripes.chunks_exact_mut(8)) {
        *f = st.iter().fold(0.0, |t, &x| t + x);
        st.fill(0.0);
    }
}
