//! The reference and fallback: every eigenvalue of the `4n x 4n` first-order matrix by
//! nalgebra's real Schur decomposition, O(n^3), as the chain's [`super::super::dense`].
//!
//! With the state `(z, p)`, `p = z' / w0` (`w0 = sqrt(max K_ii / M_ii)`, so both blocks have
//! norms of the order of the frequencies): `[[0, w0 I], [-M^-1 K / w0, -M^-1 C]]`.
use nalgebra::DMatrix;

use super::super::qep::C64;
use super::ops::Linear;
use crate::alloc;
use crate::error::{Error, Result};

/// The largest two-layer blade the dense solver runs on: 308 nodes are a `1232 x 1232`
/// real Schur (2-3 s on this 2-core machine); the cost grows as `n^3`.
pub const DENSE_MAX_NODES: usize = 320;

/// The scaled first-order matrix.
pub(crate) fn first_order_matrix<P: Linear>(p: &P) -> Result<DMatrix<f64>> {
    let dim = p.dim();
    alloc::check(
        "dense two-layer first-order matrix",
        4 * dim * dim,
        8,
        "ask for the rightmost eigenvalues only, or use fewer nodes",
    )?;
    let (c, k) = p.dense_c_k()?;
    let m = p.mass();
    let w0 = (0..dim)
        .map(|i| k[(i, i)] / m[i])
        .fold(0.0_f64, f64::max)
        .sqrt()
        .max(1.0);
    let mut a = DMatrix::<f64>::zeros(2 * dim, 2 * dim);
    for i in 0..dim {
        a[(i, dim + i)] = w0;
        for j in 0..dim {
            if k[(i, j)] != 0.0 {
                a[(dim + i, j)] = -k[(i, j)] / m[i] / w0;
            }
            if c[(i, j)] != 0.0 {
                a[(dim + i, dim + j)] = -c[(i, j)] / m[i];
            }
        }
    }
    Ok(a)
}

/// Every eigenvalue, each conjugate pair once (`Im > 0`) and the reals.
pub(crate) fn eigenvalues<P: Linear>(p: &P) -> Result<Vec<C64>> {
    let nodes = p.nodes();
    let a = first_order_matrix(p)?;
    let total = 2 * p.dim();
    let schur = nalgebra::Schur::try_new(a, f64::EPSILON, 200 * total.max(10)).ok_or(
        Error::EigenSolveFailed {
            nodes,
            reason: "the dense Schur iteration of the two-layer blade did not converge",
            found: 0,
            expected: total,
        },
    )?;
    let values = schur.complex_eigenvalues();
    let upper = values.iter().filter(|z| z.im > 0.0).count();
    let lower = values.iter().filter(|z| z.im < 0.0).count();
    if upper != lower {
        return Err(Error::EigenSolveFailed {
            nodes,
            reason: "the dense two-layer eigenvalues are not closed under conjugation",
            found: values.len(),
            expected: total,
        });
    }
    Ok(values
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| C64::new(z.re, z.im))
        .collect())
}
