//! What the two-layer solvers ([`super::arnoldi`], [`super::count`], [`super::dense`]) need of
//! a linearisation `P(s) = s^2 M + s C + K` (real symmetric `C`, `K`, diagonal `M`), so that
//! they run unchanged on both forms of it: the nodal body in banded order ([`super::band`])
//! and the body in its kept modes ([`super::arrow`]).
use nalgebra::DMatrix;

use super::super::qep::C64;
use crate::error::Result;

/// A linearised two-layer pencil.
pub(crate) trait Linear {
    /// Its factorisation at a point.
    type Lu: Factor;

    /// Order of `M`, `C`, `K`.
    fn dim(&self) -> usize;

    /// Lip nodes.
    fn nodes(&self) -> usize;

    /// Diagonal of `M`.
    fn mass(&self) -> &[f64];

    /// `out = C u`.
    fn apply_c(&self, u: &[C64], out: &mut [C64]);

    /// `out = K u`.
    fn apply_k(&self, u: &[C64], out: &mut [C64]);

    /// `out = |M| |u| |l|^2 + |C| |u| |l| + |K| |u|` (entrywise moduli): the scale of each
    /// row of `P(l) u` against which its residual is measured.
    fn row_scale(&self, l: C64, u: &[C64], out: &mut [f64]);

    /// `z^T C z` (no conjugate: `P` is complex symmetric, its left eigenvectors are the
    /// transposes of its right ones).
    fn form_c(&self, z: &[C64]) -> C64;

    /// `z^T K z`.
    fn form_k(&self, z: &[C64]) -> C64;

    /// `z^T M z`.
    fn mass_form(&self, z: &[C64]) -> C64 {
        z.iter().zip(self.mass()).map(|(a, &m)| a * a * m).sum()
    }

    /// The diagonals of `C` and `K`.
    fn diagonal(&self) -> (Vec<f64>, Vec<f64>);

    /// `P(s)` factorised; a zero pivot becomes `tiny` (inverse iteration shifts onto an
    /// eigenvalue on purpose).
    fn factor(&self, s: C64, tiny: f64) -> Result<Self::Lu>;

    /// Gershgorin's bound on the largest eigenvalue of `M^-1/2 K M^-1/2` (1/s^2).
    fn frequency_bound(&self) -> f64;

    /// `C` and `K` as dense matrices (the dense solver's input).
    fn dense_c_k(&self) -> Result<(DMatrix<f64>, DMatrix<f64>)>;

    /// The right-hand side with `f[i]` on lip node `i`'s unknown and zero elsewhere.
    fn lip_load(&self, f: &[f64]) -> Vec<C64>;

    /// The lip's node values and the body's node values of a vector of unknowns.
    fn split(&self, z: &[C64]) -> (Vec<C64>, Vec<C64>);
}

/// A factorised `P(s)`.
pub(crate) trait Factor {
    /// Solve `P x = b` in place.
    fn solve(&self, b: &mut [C64]);

    /// `ln det P` (any branch: the imaginary part is the phase up to multiples of 2 pi).
    fn ln_det(&self) -> C64;

    /// `ln det` of the modal Schur complement `S = D - B^T A^-1 B` where `P` is the lip
    /// block `A` bordered by the body's modes ([`super::arrow`]): `det P / det A`.
    fn ln_det_schur(&self) -> Option<C64> {
        None
    }

    /// Whether a pivot is at rounding level of its block's scale (or not a number): `P`
    /// singular to rounding.
    fn singular(&self) -> bool;
}

/// The roots of the diagonal pencil's scalar quadratics `m_i s^2 + c_i s + k_i` with
/// `Im >= 0` (the larger real root of a real pair first): a cheap map of where `P`'s
/// eigenvalues lie, and the count's reference ([`super::count`]).
pub(crate) fn diagonal_roots<P: Linear>(p: &P) -> Vec<[C64; 2]> {
    let (c, k) = p.diagonal();
    p.mass()
        .iter()
        .zip(c.iter().zip(&k))
        .map(|(&m, (&c, &k))| {
            let (re, disc) = (-0.5 * c / m, 0.25 * c * c / (m * m) - k / m);
            if disc >= 0.0 {
                let r = disc.sqrt();
                [C64::new(re + r, 0.0), C64::new(re - r, 0.0)]
            } else {
                let im = (-disc).sqrt();
                [C64::new(re, im), C64::new(re, -im)]
            }
        })
        .collect()
}
