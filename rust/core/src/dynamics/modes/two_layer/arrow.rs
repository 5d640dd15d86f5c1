//! The two-layer blade's linearisation with the body in its kept modes, as the integrators
//! run it ([`crate::dynamics::two_layer`]): unknowns `z = (x_0 .. x_{n-1}, q_0 .. q_{m-1})`,
//! the lip's nodes then the body's modal coordinates (mass-normalised shapes `Phi`, so the
//! modal masses are 1):
//! `M = diag(m_l ds, 1)`, `K = [[K_l, -T_k Phi], [-Phi^T T_k, K_q]]`,
//! `C = [[C_l + F, -T_c Phi], [-Phi^T T_c, D_q]]`, with `K_l`, `C_l` the lip's tridiagonal
//! springs and dampers (tie plus neighbours), `T_k`, `T_c` the tie per node, `F` the friction
//! slope `mu'(V_i) N_i`, and `K_q`, `D_q` the reduced matrices of [`ModalBody`].
//!
//! `P(s)` is an arrow matrix: tridiagonal lip block `A`, `m` dense coupling columns `B`,
//! modal block `D`. It is factorised by blocks: `A = L U` by Gaussian elimination with
//! partial pivoting (LAPACK's gttrf), `Y = A^-1 B` (m solves), and the Schur complement
//! `S = D - B^T Y` by dense LU with partial pivoting; `det P = det A det S`. O(n m^2) per
//! point instead of the dense `O((n + m)^3)`.
use std::sync::Arc;

use nalgebra::DMatrix;

use super::super::qep::C64;
use super::ops::{Factor, Linear};
use crate::alloc;
use crate::dynamics::body::TwoLayerModel;
use crate::dynamics::two_layer::ModalBody;
use crate::error::Result;

/// `M`, `C`, `K` of the lip on the body's kept modes (SI; modal rows per unit modal mass).
#[derive(Debug, Clone)]
pub(crate) struct Arrow {
    /// Lip nodes.
    n: usize,
    /// Kept body modes.
    m: usize,
    /// Diagonal of `M`: the lip's node masses, then 1 per mode.
    mass: Vec<f64>,
    /// Diagonals of `C_l + F` and `K_l`, and their (uniform) neighbour entries.
    lip_c: Vec<f64>,
    lip_k: Vec<f64>,
    cc: f64,
    kc: f64,
    /// The tie per lip node (N s/m, N/m).
    tie_c: Vec<f64>,
    tie_k: Vec<f64>,
    /// Mass-normalised shapes, mode-major (`m x n`), shared with each factorisation.
    phi: Arc<[f64]>,
    /// `D_q`, `K_q` row-major (`m x m`).
    dq: Vec<f64>,
    kq: Vec<f64>,
}

impl Arrow {
    /// The matrices of `model` on `body`'s modes with `friction[i] = mu'(V_i) N_i` added to
    /// lip node `i`'s damping.
    pub fn new(model: &TwoLayerModel, body: &ModalBody, friction: &[f64]) -> Result<Arrow> {
        let (n, m) = (model.n, body.count());
        alloc::check(
            "two-layer modal matrices",
            (m + 8) * n + 2 * m * m,
            8,
            "use fewer nodes or a lower body mode_cutoff",
        )?;
        let mut mass = model.lip_mass.clone();
        mass.extend(std::iter::repeat_n(1.0, m));
        let deg = |i: usize| model.degree(i);
        Ok(Arrow {
            n,
            m,
            mass,
            lip_c: (0..n)
                .map(|i| model.tie_c[i] + model.cc * deg(i) + friction[i])
                .collect(),
            lip_k: (0..n).map(|i| model.tie_k[i] + model.kc * deg(i)).collect(),
            cc: model.cc,
            kc: model.kc,
            tie_c: model.tie_c.clone(),
            tie_k: model.tie_k.clone(),
            phi: Arc::from(body.modes.shapes.as_slice()),
            dq: body.dq.clone(),
            kq: body.kq.clone(),
        })
    }

    fn shape(&self, k: usize) -> &[f64] {
        &self.phi[k * self.n..(k + 1) * self.n]
    }

    /// `out = [[L, -T Phi], [-Phi^T T, Q]] u` for the lip diagonal `diag`, neighbour entry
    /// `-off`, tie `tie` and modal block `q`.
    fn apply(
        &self,
        (diag, off, tie, q): (&[f64], f64, &[f64], &[f64]),
        u: &[C64],
        out: &mut [C64],
    ) {
        let (n, m) = (self.n, self.m);
        let (ux, uq) = u.split_at(n);
        let (ox, oq) = out.split_at_mut(n);
        for i in 0..n {
            let mut s = ux[i] * diag[i];
            if i > 0 {
                s -= ux[i - 1] * off;
            }
            if i + 1 < n {
                s -= ux[i + 1] * off;
            }
            ox[i] = s;
        }
        for k in 0..m {
            let phi = self.shape(k);
            let mut s = C64::new(0.0, 0.0);
            for i in 0..n {
                let t = tie[i] * phi[i];
                ox[i] -= uq[k] * t;
                s += ux[i] * t;
            }
            let row = &q[k * m..(k + 1) * m];
            oq[k] = -s + row.iter().zip(uq).map(|(&a, b)| b * a).sum::<C64>();
        }
    }

    fn c_parts(&self) -> (&[f64], f64, &[f64], &[f64]) {
        (&self.lip_c, self.cc, &self.tie_c, &self.dq)
    }

    fn k_parts(&self) -> (&[f64], f64, &[f64], &[f64]) {
        (&self.lip_k, self.kc, &self.tie_k, &self.kq)
    }

    fn form(&self, parts: (&[f64], f64, &[f64], &[f64]), z: &[C64]) -> C64 {
        let mut out = vec![C64::new(0.0, 0.0); z.len()];
        self.apply(parts, z, &mut out);
        z.iter().zip(&out).map(|(a, b)| a * b).sum()
    }
}

impl Linear for Arrow {
    type Lu = ArrowLu;

    fn dim(&self) -> usize {
        self.n + self.m
    }

    fn nodes(&self) -> usize {
        self.n
    }

    fn mass(&self) -> &[f64] {
        &self.mass
    }

    fn apply_c(&self, u: &[C64], out: &mut [C64]) {
        self.apply(self.c_parts(), u, out);
    }

    fn apply_k(&self, u: &[C64], out: &mut [C64]) {
        self.apply(self.k_parts(), u, out);
    }

    fn form_c(&self, z: &[C64]) -> C64 {
        self.form(self.c_parts(), z)
    }

    fn form_k(&self, z: &[C64]) -> C64 {
        self.form(self.k_parts(), z)
    }

    fn diagonal(&self) -> (Vec<f64>, Vec<f64>) {
        let m = self.m;
        let (mut c, mut k) = (self.lip_c.clone(), self.lip_k.clone());
        c.extend((0..m).map(|j| self.dq[j * m + j]));
        k.extend((0..m).map(|j| self.kq[j * m + j]));
        (c, k)
    }

    fn row_scale(&self, l: C64, u: &[C64], out: &mut [f64]) {
        let (n, m) = (self.n, self.m);
        let (a, b) = (l.norm_sqr(), l.norm());
        let abs: Vec<f64> = u.iter().map(|c| c.norm()).collect();
        let (ux, uq) = abs.split_at(n);
        let (ox, oq) = out.split_at_mut(n);
        let off = b * self.cc.abs() + self.kc.abs();
        for i in 0..n {
            let mut s = (a * self.mass[i] + b * self.lip_c[i].abs() + self.lip_k[i].abs()) * ux[i];
            if i > 0 {
                s += off * ux[i - 1];
            }
            if i + 1 < n {
                s += off * ux[i + 1];
            }
            ox[i] = s;
        }
        for k in 0..m {
            let phi = self.shape(k);
            let mut s = 0.0;
            for i in 0..n {
                let t = (b * self.tie_c[i] + self.tie_k[i]) * phi[i].abs();
                ox[i] += t * uq[k];
                s += t * ux[i];
            }
            let (dr, kr) = (&self.dq[k * m..(k + 1) * m], &self.kq[k * m..(k + 1) * m]);
            for l in 0..m {
                let diag = if l == k { a } else { 0.0 };
                s += (diag + b * dr[l].abs() + kr[l].abs()) * uq[l];
            }
            oq[k] = s;
        }
    }

    fn factor(&self, s: C64, tiny: f64) -> Result<ArrowLu> {
        ArrowLu::new(self, s, tiny)
    }

    fn frequency_bound(&self) -> f64 {
        let (n, m) = (self.n, self.m);
        let sq: Vec<f64> = self.mass.iter().map(|v| v.sqrt()).collect();
        let mut mode_rows: Vec<f64> = (0..m)
            .map(|k| (0..m).map(|l| self.kq[k * m + l].abs()).sum())
            .collect();
        let mut bound = 0.0_f64;
        for i in 0..n {
            let mut row = self.lip_k[i].abs() / self.mass[i];
            for j in [i.wrapping_sub(1), i + 1] {
                if j < n {
                    row += self.kc.abs() / (sq[i] * sq[j]);
                }
            }
            for (k, r) in mode_rows.iter_mut().enumerate() {
                let t = (self.tie_k[i] * self.shape(k)[i]).abs() / sq[i];
                row += t;
                *r += t;
            }
            bound = bound.max(row);
        }
        mode_rows.into_iter().fold(bound, f64::max)
    }

    fn dense_c_k(&self) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
        let d = self.dim();
        alloc::check("dense two-layer matrices", 2 * d * d, 8, "use fewer nodes")?;
        let fill = |(diag, off, tie, q): (&[f64], f64, &[f64], &[f64])| {
            let (n, m) = (self.n, self.m);
            let mut a = DMatrix::zeros(d, d);
            for i in 0..n {
                a[(i, i)] = diag[i];
                if i + 1 < n {
                    a[(i, i + 1)] = -off;
                    a[(i + 1, i)] = -off;
                }
                for k in 0..m {
                    let t = -tie[i] * self.shape(k)[i];
                    a[(i, n + k)] = t;
                    a[(n + k, i)] = t;
                }
            }
            for k in 0..m {
                for l in 0..m {
                    a[(n + k, n + l)] = q[k * m + l];
                }
            }
            a
        };
        Ok((fill(self.c_parts()), fill(self.k_parts())))
    }

    fn lip_load(&self, f: &[f64]) -> Vec<C64> {
        let mut rhs = vec![C64::new(0.0, 0.0); self.dim()];
        for (r, &v) in rhs.iter_mut().zip(f) {
            *r = C64::new(v, 0.0);
        }
        rhs
    }

    fn split(&self, z: &[C64]) -> (Vec<C64>, Vec<C64>) {
        let (x, q) = z.split_at(self.n);
        let mut y = vec![C64::new(0.0, 0.0); self.n];
        for (k, &qk) in q.iter().enumerate() {
            for (yi, &p) in y.iter_mut().zip(self.shape(k)) {
                *yi += qk * p;
            }
        }
        (x.to_vec(), y)
    }
}

/// The tridiagonal lip block factorised with partial pivoting (LAPACK's gttrf): `dl` the
/// multipliers, `d`, `du`, `du2` the three diagonals of `U`, `swap[i]` whether rows `i`
/// and `i + 1` were interchanged.
struct Tridiagonal {
    dl: Vec<C64>,
    d: Vec<C64>,
    /// `1 / d` (the solves multiply: a complex division costs several multiplications).
    inv: Vec<C64>,
    du: Vec<C64>,
    du2: Vec<C64>,
    swap: Vec<bool>,
}

impl Tridiagonal {
    /// Factorise the symmetric tridiagonal matrix of diagonal `d` and neighbour entry `e`.
    fn new(mut d: Vec<C64>, e: C64, tiny: f64) -> Tridiagonal {
        let n = d.len();
        let mut dl = vec![e; n.saturating_sub(1)];
        let mut du = dl.clone();
        let mut du2 = vec![C64::new(0.0, 0.0); n.saturating_sub(2)];
        let mut swap = vec![false; n.saturating_sub(1)];
        for i in 0..n.saturating_sub(1) {
            if d[i].norm() >= dl[i].norm() {
                if d[i].norm() > 0.0 {
                    let fact = dl[i] / d[i];
                    dl[i] = fact;
                    d[i + 1] -= fact * du[i];
                }
            } else {
                let fact = d[i] / dl[i];
                d[i] = dl[i];
                dl[i] = fact;
                let temp = du[i];
                du[i] = d[i + 1];
                d[i + 1] = temp - fact * d[i + 1];
                if i + 2 < n {
                    du2[i] = du[i + 1];
                    du[i + 1] = -fact * du[i + 1];
                }
                swap[i] = true;
            }
        }
        for v in d.iter_mut().filter(|v| v.norm() == 0.0) {
            *v = C64::new(tiny, 0.0);
        }
        let inv = d.iter().map(|v| v.inv()).collect();
        Tridiagonal {
            dl,
            d,
            inv,
            du,
            du2,
            swap,
        }
    }

    fn solve(&self, b: &mut [C64]) {
        let n = self.d.len();
        for i in 0..n.saturating_sub(1) {
            if self.swap[i] {
                let temp = b[i];
                b[i] = b[i + 1];
                b[i + 1] = temp - self.dl[i] * b[i];
            } else {
                b[i + 1] -= self.dl[i] * b[i];
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            if i + 1 < n {
                s -= self.du[i] * b[i + 1];
            }
            if i + 2 < n {
                s -= self.du2[i] * b[i + 2];
            }
            b[i] = s * self.inv[i];
        }
    }

    fn ln_det(&self) -> C64 {
        let swaps = self.swap.iter().filter(|&&s| s).count();
        let phase = C64::new(0.0, std::f64::consts::PI * (swaps % 2) as f64);
        self.d.iter().map(|v| v.ln()).sum::<C64>() + phase
    }
}

/// A small dense matrix factorised by Gaussian elimination with partial pivoting.
struct DenseLu {
    m: usize,
    a: Vec<C64>,
    perm: Vec<usize>,
    swaps: usize,
}

impl DenseLu {
    fn new(mut a: Vec<C64>, m: usize, tiny: f64) -> DenseLu {
        let mut perm: Vec<usize> = (0..m).collect();
        let mut swaps = 0;
        for k in 0..m {
            let p = (k..m)
                .max_by(|&i, &j| a[i * m + k].norm().total_cmp(&a[j * m + k].norm()))
                .unwrap_or(k);
            if p != k {
                for c in 0..m {
                    a.swap(k * m + c, p * m + c);
                }
                perm.swap(k, p);
                swaps += 1;
            }
            if a[k * m + k].norm() == 0.0 {
                a[k * m + k] = C64::new(tiny, 0.0);
            }
            let piv = a[k * m + k];
            for r in k + 1..m {
                let f = a[r * m + k] / piv;
                a[r * m + k] = f;
                for c in k + 1..m {
                    let v = a[k * m + c];
                    a[r * m + c] -= f * v;
                }
            }
        }
        DenseLu { m, a, perm, swaps }
    }

    fn solve(&self, b: &mut [C64]) {
        let m = self.m;
        let mut x: Vec<C64> = self.perm.iter().map(|&p| b[p]).collect();
        for r in 0..m {
            for c in 0..r {
                let v = x[c];
                x[r] -= self.a[r * m + c] * v;
            }
        }
        for r in (0..m).rev() {
            let mut s = x[r];
            for c in r + 1..m {
                s -= self.a[r * m + c] * x[c];
            }
            x[r] = s / self.a[r * m + r];
        }
        b.copy_from_slice(&x);
    }

    fn ln_det(&self) -> C64 {
        let phase = C64::new(0.0, std::f64::consts::PI * (self.swaps % 2) as f64);
        (0..self.m)
            .map(|k| self.a[k * self.m + k].ln())
            .sum::<C64>()
            + phase
    }

    fn smallest_pivot(&self) -> f64 {
        (0..self.m)
            .map(|k| self.a[k * self.m + k].norm())
            .fold(f64::INFINITY, f64::min)
    }
}

/// `P(s)` of an [`Arrow`] factorised by blocks (module notes). `B = diag(beta) Phi^T` (the
/// tie at `s` times the shapes) is kept as its two factors: the products with it are real
/// dots of the shapes, half the work of complex ones.
pub(crate) struct ArrowLu {
    a: Tridiagonal,
    beta: Vec<C64>,
    phi: Arc<[f64]>,
    /// `Y = A^-1 B`, mode-major (`m x n`).
    y: Vec<C64>,
    s: DenseLu,
    /// Largest entry moduli of `A(s)` and of `D(s)` (the blocks' scales).
    scale: (f64, f64),
}

/// `sum_i phi_i z_i`: a real row against a complex one.
fn real_dot(phi: &[f64], z: &[C64]) -> C64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (&f, c) in phi.iter().zip(z) {
        re += f * c.re;
        im += f * c.im;
    }
    C64::new(re, im)
}

impl ArrowLu {
    fn new(p: &Arrow, s: C64, tiny: f64) -> Result<ArrowLu> {
        let (n, m) = (p.n, p.m);
        alloc::check(
            "modal factorisation",
            m * n + m * m + 6 * n,
            16,
            "use fewer nodes",
        )?;
        let diag: Vec<C64> = (0..n)
            .map(|i| s * s * p.mass[i] + s * p.lip_c[i] + p.lip_k[i])
            .collect();
        let e = -(s * p.cc + p.kc);
        let scale_a = diag.iter().fold(e.norm(), |a, v| a.max(v.norm()));
        let a = Tridiagonal::new(diag, e, tiny);
        let beta: Vec<C64> = (0..n).map(|i| -(s * p.tie_c[i] + p.tie_k[i])).collect();
        let mut y = Vec::with_capacity(m * n);
        for k in 0..m {
            y.extend(p.shape(k).iter().zip(&beta).map(|(&f, &t)| t * f));
        }
        // z_l = diag(beta) Y_l, so that (B^T Y)_kl = Phi_k . z_l.
        let mut z = vec![C64::new(0.0, 0.0); m * n];
        for (col, out) in y
            .chunks_exact_mut(n.max(1))
            .zip(z.chunks_exact_mut(n.max(1)))
        {
            a.solve(col);
            for ((o, v), b) in out.iter_mut().zip(col.iter()).zip(&beta) {
                *o = v * b;
            }
        }
        let mut schur = vec![C64::new(0.0, 0.0); m * m];
        let mut scale_d = 0.0_f64;
        for k in 0..m {
            for l in k..m {
                let mut d = s * p.dq[k * m + l] + p.kq[k * m + l];
                if k == l {
                    d += s * s;
                }
                scale_d = scale_d.max(d.norm());
                // B^T A^-1 B is symmetric (A is): one triangle, mirrored.
                let dot = real_dot(p.shape(k), &z[l * n..(l + 1) * n]);
                schur[k * m + l] = d - dot;
                schur[l * m + k] = d - dot;
            }
        }
        Ok(ArrowLu {
            a,
            beta,
            phi: Arc::clone(&p.phi),
            y,
            s: DenseLu::new(schur, m, tiny),
            scale: (scale_a, scale_d),
        })
    }
}

impl Factor for ArrowLu {
    fn solve(&self, rhs: &mut [C64]) {
        let n = self.a.d.len();
        let (f, g) = rhs.split_at_mut(n);
        self.a.solve(f);
        let w: Vec<C64> = f.iter().zip(&self.beta).map(|(u, b)| u * b).collect();
        for (k, gk) in g.iter_mut().enumerate() {
            *gk -= real_dot(&self.phi[k * n..(k + 1) * n], &w);
        }
        self.s.solve(g);
        for (k, &qk) in g.iter().enumerate() {
            let yk = &self.y[k * n..(k + 1) * n];
            for (fi, &v) in f.iter_mut().zip(yk) {
                *fi -= v * qk;
            }
        }
    }

    fn ln_det(&self) -> C64 {
        self.a.ln_det() + self.s.ln_det()
    }

    fn ln_det_schur(&self) -> Option<C64> {
        Some(self.s.ln_det())
    }

    fn singular(&self) -> bool {
        let lip = self.a.d.iter().fold(f64::INFINITY, |a, v| a.min(v.norm()));
        let modal = self.s.smallest_pivot();
        lip.is_nan()
            || modal.is_nan()
            || lip <= 1e-13 * self.scale.0
            || (self.s.m > 0 && modal <= 1e-13 * self.scale.1)
    }
}
