//! How many eigenvalues lie right of a vertical line: the argument principle on
//! `det P(lambda)` (a polynomial of degree 4n with real coefficients), its phase tracked
//! along the boundary of a box that holds every eigenvalue right of the line, `ln det P`
//! from the factorisation's pivots (O(n) per point banded, O(n m^2) modal).
//!
//! The box: left edge the line `Re = alpha`, right edge `Re = R` beyond the growth bound,
//! top and bottom `|Im| = W` beyond every complex eigenvalue (`|lambda|^2 <= max eig
//! M^-1 K`, bounded by Gershgorin on `M^-1/2 K M^-1/2`). By conjugate symmetry the upper
//! half's path `R -> R + iW -> alpha + iW -> alpha` carries half the phase change, so the
//! count is its change over `pi`. Step control: a step is taken when `ln det` changes by at
//! most 0.5 in modulus over it and its two halves agree with it (a zero within a step of the
//! path changes `ln det` by about step/distance), so a zero is passed only in steps smaller
//! than its distance to the path.
use super::super::qep::C64;
use super::ops::{diagonal_roots, Factor, Linear};
use super::Polished;
use crate::cancel::Cancel;
use crate::error::Result;

/// Most determinant evaluations one count may take before it gives up (uncertified).
const MAX_EVALUATIONS: usize = 4_000;

/// A vertical line between the k-th reported eigenvalue and the next one found.
pub(crate) fn line_left_of(pairs: &[Polished], k: usize) -> f64 {
    let last = pairs[k - 1].lambda.re;
    let gap = 1e-3 * last.abs().max(1.0);
    match pairs.get(k) {
        Some(next) if last - next.lambda.re > 2.0 * gap => 0.5 * (last + next.lambda.re),
        Some(next) => next.lambda.re - gap,
        None => last - 0.1 * last.abs() - 1.0,
    }
}

/// What `det P` is divided by along the path, so that its phase turns slowly far from the
/// spectrum: a determinant whose zeros right of the line are known.
pub(crate) enum Reference {
    /// The diagonal pencil `prod (m_i l^2 + c_i l + k_i)`: its roots in closed form.
    Diagonal {
        coefficients: Vec<[f64; 3]>,
        roots: Vec<[C64; 2]>,
    },
    /// The lip on a held body (the lip block `A` of an arrow pencil: the paper's chain on
    /// its tie), whose eigenvalues (pairs once) and inclusion radii come from the chain's
    /// certified solver; the quotient is the modal Schur complement's determinant.
    Lip(Vec<(C64, f64)>),
}

impl Reference {
    /// The diagonal reference of `p`.
    pub(crate) fn diagonal<P: Linear>(p: &P) -> Reference {
        let (c, k) = p.diagonal();
        Reference::Diagonal {
            coefficients: (0..p.dim()).map(|i| [p.mass()[i], c[i], k[i]]).collect(),
            roots: diagonal_roots(p),
        }
    }

    /// `ln det P(l)` less the reference's.
    fn ln_quotient<P: Linear>(&self, p: &P, l: C64) -> Result<C64> {
        let lu = p.factor(l, 0.0)?;
        Ok(match self {
            Reference::Diagonal { coefficients, .. } => {
                let diagonal: C64 = coefficients
                    .iter()
                    .map(|&[m, c, k]| (l * l * m + l * c + k).ln())
                    .sum();
                lu.ln_det() - diagonal
            }
            Reference::Lip(_) => lu.ln_det_schur().unwrap_or_else(|| lu.ln_det()),
        })
    }

    /// The reference's zeros right of `alpha` (None when one lies within its inclusion
    /// radius of the line: it cannot be placed on either side).
    fn right_of(&self, alpha: f64) -> Option<usize> {
        match self {
            Reference::Diagonal { roots, .. } => {
                Some(roots.iter().flatten().filter(|z| z.re > alpha).count())
            }
            Reference::Lip(values) => {
                let mut count = 0;
                for &(z, radius) in values {
                    if !(radius.is_finite() && (z.re - alpha).abs() > radius) {
                        return None;
                    }
                    if z.re > alpha {
                        count += if z.im == 0.0 { 1 } else { 2 };
                    }
                }
                Some(count)
            }
        }
    }
}

/// The number of eigenvalues with `Re > alpha` (no larger than `bound`), or None when the
/// phase tracking did not close (too many steps, or a zero on the path).
pub(crate) fn right_of<P: Linear>(
    p: &P,
    reference: &Reference,
    alpha: f64,
    bound: f64,
    cancel: Option<&Cancel>,
) -> Result<Option<usize>> {
    let Some(inside) = reference.right_of(alpha) else {
        return Ok(None);
    };
    let w = 1.01 * p.frequency_bound().sqrt() + 1.0;
    let r = bound.max(alpha) + 0.5 * w + 1.0;
    let corners = [
        C64::new(r, 0.0),
        C64::new(r, w),
        C64::new(alpha, w),
        C64::new(alpha, 0.0),
    ];
    let mut total = 0.0;
    let mut evaluations = 0;
    for e in 0..3 {
        let segment = (corners[e], corners[e + 1]);
        match track(p, reference, segment, &mut evaluations, cancel)? {
            Some(d) => total += d,
            None => return Ok(None),
        }
    }
    let count = total / std::f64::consts::PI;
    let rounded = count.round();
    if (count - rounded).abs() > 0.05 {
        return Ok(None);
    }
    let total = rounded + inside as f64;
    Ok((total >= 0.0).then_some(total as usize))
}

/// The phase change of `det P` over the reference's along the segment `a -> b`.
fn track<P: Linear>(
    p: &P,
    reference: &Reference,
    (a, b): (C64, C64),
    evaluations: &mut usize,
    cancel: Option<&Cancel>,
) -> Result<Option<f64>> {
    let ln_det = |p: &P, l: C64| reference.ln_quotient(p, l);
    let length = (b - a).norm();
    let at = |t: f64| a + (b - a) * (t / length);
    let (mut t, mut h) = (0.0, length * 1e-4);
    let mut here = ln_det(p, a)?;
    let mut phase = 0.0;
    while t < length {
        if *evaluations > MAX_EVALUATIONS {
            return Ok(None);
        }
        if evaluations.is_multiple_of(512) {
            crate::cancel::poll(cancel, "two-layer eigenvalue count", 0, 1)?;
        }
        h = h.min(length - t);
        let mid = ln_det(p, at(t + 0.5 * h))?;
        let end = ln_det(p, at(t + h))?;
        *evaluations += 2;
        let (d1, d2, d) = (step(here, mid), step(mid, end), step(here, end));
        let agree = (d1 + d2 - d).norm() <= 1e-3;
        if !(d.re.is_finite() && d.im.is_finite()) {
            return Ok(None);
        }
        if d.norm() <= 0.5 && agree {
            t += h;
            phase += d1.im + d2.im;
            here = end;
            // Aim at steps of 0.3 in ln det: long where the quotient is smooth.
            h *= (0.3 / d.norm().max(1e-3)).clamp(1.0, 2.0);
        } else {
            h *= 0.25;
            if h < 1e-13 * length.max(a.norm()) {
                return Ok(None); // a zero on the path
            }
        }
    }
    Ok(Some(phase))
}

/// The change of `ln det` from `a` to `b` with the phase taken in `(-pi, pi]`.
fn step(a: C64, b: C64) -> C64 {
    let d = b - a;
    let tau = 2.0 * std::f64::consts::PI;
    C64::new(
        d.re,
        d.im - tau * ((d.im + std::f64::consts::PI) / tau).floor(),
    )
}

/// A first-order error bound of an eigenvalue from its backward error `eta`: a
/// perturbation `|dP| <= eta |P|(|lambda|)` entrywise moves `lambda` by at most
/// `eta |z|^T |P|(|lambda|) |z| / |z^T P'(lambda) z|`, `P' = 2 lambda M + C`.
pub(crate) fn error_estimate<P: Linear>(p: &P, lambda: C64, z: &[C64], eta: f64) -> f64 {
    let mut scale = vec![0.0; z.len()];
    p.row_scale(lambda, z, &mut scale);
    let form: f64 = z.iter().zip(&scale).map(|(c, s)| c.norm() * s).sum();
    let dp = p.mass_form(z) * (lambda * 2.0) + p.form_c(z);
    eta * form / dp.norm()
}
