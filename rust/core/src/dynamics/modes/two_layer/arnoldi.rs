//! Eigenvalues near a shift by shift-invert Arnoldi on the first-order form, and their
//! refinement on `P(lambda)` (banded or modal: [`super::ops::Linear`]).
//!
//! With `A = [[0, I], [-M^-1 K, -M^-1 C]]`, `(A - s I)^-1 (u1, u2) = (w1, u1 + s w1)` where
//! `P(s) w1 = -(M u2 + (C + s M) u1)`: one solve of the factorised `P(s)` per Arnoldi step. An eigenvalue
//! `theta` of the Hessenberg matrix is `lambda = s + 1 / theta`; the Ritz vector's first
//! half is the start of the refinement: inverse iteration on `P(lambda)` with the two-sided
//! Rayleigh quotient (`z^T P(lambda) z = 0`, `P` complex symmetric), cubic near convergence.
use nalgebra::DMatrix;

use super::super::qep::C64;
use super::ops::{Factor, Linear};
use crate::cancel::Cancel;
use crate::error::Result;

/// A Ritz pair as an eigenpair of `P`: `lambda`, the `z` part of its vector, and its
/// Arnoldi residual relative to its shift-inverted value.
pub(crate) struct Ritz {
    pub lambda: C64,
    pub z: Vec<C64>,
    pub residual: f64,
}

/// Ritz pairs whose Arnoldi residual exceeds this fraction of their value are dropped.
const UNCONVERGED: f64 = 1e-3;

/// A converged eigenpair: `lambda`, its vector `z` (of `P`, unit 2-norm) and the backward
/// error `|P(lambda) z| / |(|lambda|^2 |M| + |lambda| |C| + |K|) |z||` ([`backward_error`]).
pub(crate) struct Pair {
    pub lambda: C64,
    pub z: Vec<C64>,
    pub backward: f64,
}

/// The Ritz values (as `lambda`), the `z` part of their Ritz vectors and their relative
/// Arnoldi residuals of `steps` shift-invert Arnoldi steps about `s`.
pub(crate) fn ritz<P: Linear>(
    p: &P,
    s: C64,
    steps: usize,
    cancel: Option<&Cancel>,
) -> Result<Vec<Ritz>> {
    let dim = p.dim();
    let lu = p.factor(s, f64::MIN_POSITIVE)?;
    let steps = steps.min(2 * dim);
    let mut basis: Vec<Vec<C64>> = Vec::with_capacity(steps + 1);
    // A fixed, generic start (no randomness: results are reproducible).
    let v0: Vec<C64> = (0..2 * dim)
        .map(|i| C64::new(1.0 + (0.37 * i as f64).sin(), (0.91 * i as f64).cos()))
        .collect();
    basis.push(normalised(v0));
    let mut h = DMatrix::<C64>::zeros(steps + 1, steps);
    let mut used = steps;
    for j in 0..steps {
        crate::cancel::poll(cancel, "two-layer Arnoldi", j as u64, steps as u64)?;
        let mut w = apply(p, &lu, s, &basis[j]);
        // Classical Gram–Schmidt twice (enough for orthogonality to rounding).
        for _ in 0..2 {
            for (i, v) in basis.iter().enumerate() {
                let c: C64 = v.iter().zip(&w).map(|(a, b)| a.conj() * b).sum();
                h[(i, j)] += c;
                w.iter_mut().zip(v).for_each(|(b, a)| *b -= c * a);
            }
        }
        let norm = w.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        h[(j + 1, j)] = C64::new(norm, 0.0);
        if norm <= 1e-14 * h[(j, j)].norm().max(1e-300) {
            used = j + 1; // an invariant subspace: its Ritz values are exact
            break;
        }
        basis.push(w.into_iter().map(|c| c / norm).collect());
    }
    Ok(ritz_pairs(&h, &basis, used, s, dim))
}

/// `(A - s I)^-1 u` (see the module notes).
fn apply<P: Linear>(p: &P, lu: &P::Lu, s: C64, u: &[C64]) -> Vec<C64> {
    let dim = p.dim();
    let (u1, u2) = u.split_at(dim);
    let mut cu = vec![C64::new(0.0, 0.0); dim];
    p.apply_c(u1, &mut cu);
    let m = p.mass();
    let mut w1: Vec<C64> = (0..dim)
        .map(|i| -(u2[i] * m[i] + cu[i] + s * m[i] * u1[i]))
        .collect();
    lu.solve(&mut w1);
    let w2: Vec<C64> = (0..dim).map(|i| u1[i] + s * w1[i]).collect();
    w1.extend(w2);
    w1
}

/// Eigenvalues of the leading `used x used` Hessenberg block and the `z` parts of the Ritz
/// vectors (eigenvectors of its Schur form by back substitution).
fn ritz_pairs(h: &DMatrix<C64>, basis: &[Vec<C64>], used: usize, s: C64, dim: usize) -> Vec<Ritz> {
    let hm = h.view((0, 0), (used, used)).into_owned();
    let Some(schur) = nalgebra::Schur::try_new(hm, f64::EPSILON, 100 * used.max(10)) else {
        return Vec::new();
    };
    let (q, t) = schur.unpack();
    let mut out = Vec::with_capacity(used);
    for j in 0..used {
        let theta = t[(j, j)];
        if theta.norm() == 0.0 {
            continue; // an eigenvalue at infinity of the inverse: none of A
        }
        // Upper triangular T: solve (T - theta) s = 0 with s_j = 1.
        let mut sv = vec![C64::new(0.0, 0.0); used];
        sv[j] = C64::new(1.0, 0.0);
        for i in (0..j).rev() {
            let mut acc = C64::new(0.0, 0.0);
            for k in i + 1..=j {
                acc += t[(i, k)] * sv[k];
            }
            let mut d = t[(i, i)] - theta;
            if d.norm() < 1e-14 * theta.norm() {
                d = C64::new(1e-14 * theta.norm(), 0.0);
            }
            sv[i] = -acc / d;
        }
        let y: Vec<C64> = (0..used)
            .map(|r| (0..=j).map(|k| q[(r, k)] * sv[k]).sum())
            .collect();
        // Arnoldi's residual of the Ritz pair, `|h_{m+1,m} y_m| / |y|`, relative to theta:
        // an unconverged one is no start worth polishing.
        let size = y.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        let tail = if used < h.nrows() {
            h[(used, used - 1)].norm()
        } else {
            0.0
        };
        let residual = tail * y[used - 1].norm() / (size * theta.norm());
        if residual.is_nan() || residual > UNCONVERGED {
            continue;
        }
        let z: Vec<C64> = (0..dim)
            .map(|r| (0..used).map(|k| basis[k][r] * y[k]).sum())
            .collect();
        out.push(Ritz {
            lambda: s + C64::new(1.0, 0.0) / theta,
            z,
            residual,
        });
    }
    out
}

fn normalised(v: Vec<C64>) -> Vec<C64> {
    let norm = v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    v.into_iter().map(|c| c / norm).collect()
}

/// Refine `(lambda, z)` by inverse iteration on `P(lambda)` and the two-sided Rayleigh
/// quotient until the backward error is below `tol` (at most `iterations` steps).
pub(crate) fn refine<P: Linear>(
    p: &P,
    lambda: C64,
    z: Vec<C64>,
    tol: f64,
    iterations: usize,
) -> Result<Pair> {
    let mut pair = Pair {
        lambda,
        backward: backward_error(p, lambda, &z),
        z: normalised(z),
    };
    for _ in 0..iterations {
        if pair.backward <= tol {
            break;
        }
        let lu = p.factor(pair.lambda, f64::MIN_POSITIVE * 1e10)?;
        let mut z = pair.z.clone();
        lu.solve(&mut z);
        if !z.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
            break;
        }
        let z = normalised(z);
        let lambda = rayleigh(p, &z, pair.lambda);
        let backward = backward_error(p, lambda, &z);
        if backward.is_nan() || backward >= pair.backward {
            break;
        }
        pair = Pair {
            lambda,
            z,
            backward,
        };
    }
    Ok(pair)
}

/// The root of `a l^2 + b l + c = 0` (`a = z^T M z`, ...) nearest `near`.
fn rayleigh<P: Linear>(p: &P, z: &[C64], near: C64) -> C64 {
    let a = p.mass_form(z);
    let b = p.form_c(z);
    let c = p.form_k(z);
    if a.norm() == 0.0 {
        return near;
    }
    let disc = (b * b - a * c * 4.0).sqrt();
    let r1 = (-b + disc) / (a * 2.0);
    let r2 = (-b - disc) / (a * 2.0);
    if (r1 - near).norm() <= (r2 - near).norm() {
        r1
    } else {
        r2
    }
}

/// The backward error of `(lambda, z)` (see [`Pair`]): the residual over the row scales
/// `|P|(|lambda|) |z|` ([`Linear::row_scale`]), both in the 2-norm, so that a pencil whose
/// modal rows span a dozen orders of magnitude is measured row by row, not by its largest.
pub(crate) fn backward_error<P: Linear>(p: &P, lambda: C64, z: &[C64]) -> f64 {
    let dim = p.dim();
    let mut r = vec![C64::new(0.0, 0.0); dim];
    let mut t = vec![C64::new(0.0, 0.0); dim];
    p.apply_k(z, &mut r);
    p.apply_c(z, &mut t);
    let m = p.mass();
    for i in 0..dim {
        r[i] += lambda * t[i] + lambda * lambda * m[i] * z[i];
    }
    let mut scale = vec![0.0; dim];
    p.row_scale(lambda, z, &mut scale);
    let rn = r.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    let sn = scale.iter().map(|v| v * v).sum::<f64>().sqrt();
    rn / sn
}
