//! The two-layer blade's linearised matrices in interleaved order (`z_{2i} = x_i`, the lip,
//! `z_{2i+1} = y_i`, the body): `M` diagonal, `C` and `K` symmetric of half-bandwidth 4 (the
//! tie joins `x_i, y_i`: offset 1; the lip neighbours `x_i, x_{i+1}` and the bending's first
//! neighbours: offset 2; the bending's second neighbours: offset 4). `P(s) = s^2 M + s C + K`
//! is factorised by banded Gaussian elimination with partial pivoting (LAPACK's gbtrf), O(n).
use nalgebra::DMatrix;

use super::super::qep::C64;
use super::ops::{Factor, Linear};
use crate::alloc;
use crate::dynamics::body::TwoLayerModel;
use crate::error::Result;

/// Half-bandwidth of `C` and `K`.
pub(crate) const HALF: usize = 4;
/// Columns a factorised row holds: `r - HALF ..= r + 2 HALF` (pivoting widens the upper band).
const WIDTH: usize = 3 * HALF + 1;

/// `M`, `C`, `K` of the linearisation (SI), `C` with the friction slope on the lip diagonal.
#[derive(Debug, Clone)]
pub(crate) struct Pencil {
    /// Order `2n`.
    pub dim: usize,
    /// Diagonal of `M` (kg).
    pub m: Vec<f64>,
    /// Upper bands of `C` (N s/m): `c[d][i] = C[i][i + d]`, `d = 0..=HALF`.
    pub c: [Vec<f64>; HALF + 1],
    /// Upper bands of `K` (N/m).
    pub k: [Vec<f64>; HALF + 1],
}

impl Pencil {
    /// The matrices of `model` with `friction[i] = mu'(V_i) N_i` added to lip node `i`'s damping.
    pub fn new(model: &TwoLayerModel, friction: &[f64]) -> Result<Pencil> {
        let n = model.n;
        let dim = 2 * n;
        let hint = "use fewer nodes";
        alloc::check("two-layer matrices", (2 * HALF + 3) * dim, 8, hint)?;
        let zero = || vec![0.0; dim];
        let mut c: [Vec<f64>; HALF + 1] = std::array::from_fn(|_| zero());
        let mut k: [Vec<f64>; HALF + 1] = std::array::from_fn(|_| zero());
        let mut m = zero();
        let body = model.body_stiffness_bands();
        for i in 0..n {
            let (x, y) = (2 * i, 2 * i + 1);
            let deg = model.degree(i);
            m[x] = model.lip_mass[i];
            m[y] = model.body_mass[i];
            c[0][x] = model.tie_c[i] + model.cc * deg + friction[i];
            k[0][x] = model.tie_k[i] + model.kc * deg;
            c[0][y] = model.body_c[i] + model.tie_c[i];
            k[0][y] = body[0][i] + model.tie_k[i];
            c[1][x] = -model.tie_c[i];
            k[1][x] = -model.tie_k[i];
            if i + 1 < n {
                c[2][x] = -model.cc;
                k[2][x] = -model.kc;
                k[2][y] = body[1][i];
            }
            if i + 2 < n {
                k[4][y] = body[2][i];
            }
        }
        Ok(Pencil { dim, m, c, k })
    }

    /// `P(s)[i][i + d]` for `d = 0..=HALF`.
    #[inline]
    pub fn entry(&self, s: C64, i: usize, d: usize) -> C64 {
        let mass = if d == 0 { self.m[i] } else { 0.0 };
        s * s * mass + s * self.c[d][i] + self.k[d][i]
    }

    /// `out = B u` for a symmetric band matrix `B` given by its upper bands.
    pub fn apply(bands: &[Vec<f64>; HALF + 1], u: &[C64], out: &mut [C64]) {
        let dim = u.len();
        for i in 0..dim {
            let mut s = u[i] * bands[0][i];
            for d in 1..=HALF {
                if i + d < dim {
                    s += u[i + d] * bands[d][i];
                }
                if i >= d {
                    s += u[i - d] * bands[d][i - d];
                }
            }
            out[i] = s;
        }
    }

    /// `z^T B z` (no conjugate: `P` is complex symmetric, its left eigenvectors are the
    /// transposes of its right ones).
    pub fn form(bands: &[Vec<f64>; HALF + 1], z: &[C64]) -> C64 {
        let dim = z.len();
        let mut s = C64::new(0.0, 0.0);
        for i in 0..dim {
            s += z[i] * z[i] * bands[0][i];
            for d in 1..=HALF.min(dim - 1 - i) {
                s += z[i] * z[i + d] * (2.0 * bands[d][i]);
            }
        }
        s
    }
}

impl Linear for Pencil {
    type Lu = BandLu;

    fn dim(&self) -> usize {
        self.dim
    }

    fn nodes(&self) -> usize {
        self.dim / 2
    }

    fn mass(&self) -> &[f64] {
        &self.m
    }

    fn apply_c(&self, u: &[C64], out: &mut [C64]) {
        Pencil::apply(&self.c, u, out);
    }

    fn apply_k(&self, u: &[C64], out: &mut [C64]) {
        Pencil::apply(&self.k, u, out);
    }

    fn form_c(&self, z: &[C64]) -> C64 {
        Pencil::form(&self.c, z)
    }

    fn form_k(&self, z: &[C64]) -> C64 {
        Pencil::form(&self.k, z)
    }

    fn diagonal(&self) -> (Vec<f64>, Vec<f64>) {
        (self.c[0].clone(), self.k[0].clone())
    }

    fn row_scale(&self, l: C64, u: &[C64], out: &mut [f64]) {
        let dim = u.len();
        let (a, b) = (l.norm_sqr(), l.norm());
        for i in 0..dim {
            let row = |d: usize, j: usize| b * self.c[d][j].abs() + self.k[d][j].abs();
            let mut s = (a * self.m[i] + row(0, i)) * u[i].norm();
            for d in 1..=HALF {
                if i + d < dim {
                    s += row(d, i) * u[i + d].norm();
                }
                if i >= d {
                    s += row(d, i - d) * u[i - d].norm();
                }
            }
            out[i] = s;
        }
    }

    fn factor(&self, s: C64, tiny: f64) -> Result<BandLu> {
        BandLu::new(self, s, tiny)
    }

    fn frequency_bound(&self) -> f64 {
        let dim = self.dim;
        (0..dim)
            .map(|i| {
                let mut row = self.k[0][i].abs() / self.m[i];
                for d in 1..=HALF {
                    if i + d < dim {
                        row += self.k[d][i].abs() / (self.m[i] * self.m[i + d]).sqrt();
                    }
                    if i >= d {
                        row += self.k[d][i - d].abs() / (self.m[i] * self.m[i - d]).sqrt();
                    }
                }
                row
            })
            .fold(0.0, f64::max)
    }

    fn dense_c_k(&self) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
        let dim = self.dim;
        alloc::check(
            "dense two-layer matrices",
            2 * dim * dim,
            8,
            "use fewer nodes",
        )?;
        let (mut c, mut k) = (DMatrix::zeros(dim, dim), DMatrix::zeros(dim, dim));
        for i in 0..dim {
            for j in i.saturating_sub(HALF)..=(i + HALF).min(dim - 1) {
                let (r, d) = if j >= i { (i, j - i) } else { (j, i - j) };
                c[(i, j)] = self.c[d][r];
                k[(i, j)] = self.k[d][r];
            }
        }
        Ok((c, k))
    }

    fn lip_load(&self, f: &[f64]) -> Vec<C64> {
        let mut rhs = vec![C64::new(0.0, 0.0); self.dim];
        for (i, &v) in f.iter().enumerate() {
            rhs[2 * i] = C64::new(v, 0.0);
        }
        rhs
    }

    fn split(&self, z: &[C64]) -> (Vec<C64>, Vec<C64>) {
        (
            z.iter().step_by(2).copied().collect(),
            z.iter().skip(1).step_by(2).copied().collect(),
        )
    }
}

/// `P(s)` factorised, `P = L U` with row interchanges.
pub(crate) struct BandLu {
    rows: Vec<[C64; WIDTH]>,
    pivot: Vec<usize>,
    /// Largest entry modulus of `P(s)`.
    scale: f64,
}

impl BandLu {
    /// Factorise `P(s)` of `pencil`; a zero pivot becomes `tiny` (inverse iteration shifts
    /// onto an eigenvalue on purpose).
    pub fn new(pencil: &Pencil, s: C64, tiny: f64) -> Result<BandLu> {
        let dim = pencil.dim;
        alloc::check(
            "banded factorisation",
            dim * (WIDTH + 1),
            16,
            "use fewer nodes",
        )?;
        let mut rows = vec![[C64::new(0.0, 0.0); WIDTH]; dim];
        for (r, row) in rows.iter_mut().enumerate() {
            for c in r.saturating_sub(HALF)..=(r + HALF).min(dim - 1) {
                let (i, d) = if c >= r { (r, c - r) } else { (c, r - c) };
                row[c + HALF - r] = pencil.entry(s, i, d);
            }
        }
        let scale = rows.iter().flatten().fold(0.0_f64, |m, v| m.max(v.norm()));
        let mut pivot = vec![0; dim];
        for k in 0..dim {
            eliminate(&mut rows, &mut pivot, k, tiny);
        }
        Ok(BandLu { rows, pivot, scale })
    }
}

impl Factor for BandLu {
    fn solve(&self, b: &mut [C64]) {
        let dim = b.len();
        for k in 0..dim {
            b.swap(k, self.pivot[k]);
            let bk = b[k];
            for r in k + 1..=(k + HALF).min(dim - 1) {
                let f = self.rows[r][k + HALF - r];
                b[r] -= f * bk;
            }
        }
        for k in (0..dim).rev() {
            let mut s = b[k];
            for c in k + 1..=(k + 2 * HALF).min(dim - 1) {
                s -= self.rows[k][c + HALF - k] * b[c];
            }
            b[k] = s / self.rows[k][HALF];
        }
    }

    fn ln_det(&self) -> C64 {
        let mut s = C64::new(0.0, 0.0);
        for (k, row) in self.rows.iter().enumerate() {
            s += row[HALF].ln();
            if self.pivot[k] != k {
                s += C64::new(0.0, std::f64::consts::PI);
            }
        }
        s
    }

    fn singular(&self) -> bool {
        let smallest = self
            .rows
            .iter()
            .map(|r| r[HALF].norm())
            .fold(f64::INFINITY, f64::min);
        smallest.is_nan() || smallest <= 1e-13 * self.scale
    }
}

/// Step `k` of the elimination: pivot among rows `k..=k+HALF` of column `k`, store the
/// multipliers in the eliminated slots.
fn eliminate(rows: &mut [[C64; WIDTH]], pivot: &mut [usize], k: usize, tiny: f64) {
    let dim = rows.len();
    let last = (k + HALF).min(dim - 1);
    let at = |rows: &[[C64; WIDTH]], r: usize, c: usize| rows[r][c + HALF - r];
    let p = (k..=last)
        .max_by(|&a, &b| at(rows, a, k).norm().total_cmp(&at(rows, b, k).norm()))
        .unwrap_or(k);
    pivot[k] = p;
    let top = (k + 2 * HALF).min(dim - 1);
    if p != k {
        for c in k..=top {
            // Row p reaches column p + HALF >= c only where c - p <= HALF; beyond is zero.
            let vp = if c <= p + 2 * HALF {
                at(rows, p, c)
            } else {
                C64::new(0.0, 0.0)
            };
            let vk = at(rows, k, c);
            rows[k][c + HALF - k] = vp;
            rows[p][c + HALF - p] = vk;
        }
    }
    if rows[k][HALF] == C64::new(0.0, 0.0) {
        rows[k][HALF] = C64::new(tiny, 0.0);
    }
    let piv = rows[k][HALF];
    for r in k + 1..=last {
        let f = at(rows, r, k) / piv;
        rows[r][k + HALF - r] = f;
        if f == C64::new(0.0, 0.0) {
            continue;
        }
        for c in k + 1..=top {
            let v = at(rows, k, c);
            rows[r][c + HALF - r] -= f * v;
        }
    }
}
