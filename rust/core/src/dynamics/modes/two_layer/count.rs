//! How many eigenvalues lie right of a vertical line: the argument principle on
//! `det P(lambda)` (a polynomial of degree 4n with real coefficients), its phase tracked
//! along the boundary of a box that holds every eigenvalue right of the line, `ln det P`
//! from the banded LU's pivots (O(n) per point).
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
use super::band::{BandLu, Pencil, HALF};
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

/// The number of eigenvalues with `Re > alpha` (no larger than `bound`), or None when the
/// phase tracking did not close (too many steps, or a zero on the path).
pub(crate) fn right_of(
    p: &Pencil,
    alpha: f64,
    bound: f64,
    cancel: Option<&Cancel>,
) -> Result<Option<usize>> {
    let w = 1.01 * frequency_bound(p).sqrt() + 1.0;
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
        match track(p, corners[e], corners[e + 1], &mut evaluations, cancel)? {
            Some(d) => total += d,
            None => return Ok(None),
        }
    }
    let count = total / std::f64::consts::PI;
    let rounded = count.round();
    if (count - rounded).abs() > 0.05 || rounded < 0.0 {
        return Ok(None);
    }
    Ok(Some(rounded as usize))
}

/// `ln det P(l)`.
fn ln_det(p: &Pencil, l: C64) -> Result<C64> {
    Ok(BandLu::new(p, l, 0.0)?.ln_det())
}

/// The phase change of `det P` along the segment `a -> b`.
fn track(
    p: &Pencil,
    a: C64,
    b: C64,
    evaluations: &mut usize,
    cancel: Option<&Cancel>,
) -> Result<Option<f64>> {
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
            if d.norm() < 0.1 {
                h *= 2.0;
            }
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

/// Gershgorin's bound on the largest eigenvalue of `M^-1/2 K M^-1/2` (1/s^2).
fn frequency_bound(p: &Pencil) -> f64 {
    let dim = p.dim;
    (0..dim)
        .map(|i| {
            let mut row = p.k[0][i].abs() / p.m[i];
            for d in 1..=HALF {
                if i + d < dim {
                    row += p.k[d][i].abs() / (p.m[i] * p.m[i + d]).sqrt();
                }
                if i >= d {
                    row += p.k[d][i - d].abs() / (p.m[i] * p.m[i - d]).sqrt();
                }
            }
            row
        })
        .fold(0.0, f64::max)
}

/// A first-order error bound of an eigenvalue from its backward error `eta`: `|dP| <= eta
/// scale` moves `lambda` by `|z^T dP z| / |z^T P'(lambda) z|`, `P' = 2 lambda M + C`.
pub(crate) fn error_estimate(p: &Pencil, lambda: C64, z: &[C64], eta: f64) -> f64 {
    let norm = |b: &[Vec<f64>]| b.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
    let scale = lambda.norm_sqr() * norm(std::slice::from_ref(&p.m))
        + lambda.norm() * norm(&p.c)
        + norm(&p.k);
    let zz: f64 = z.iter().map(|c| c.norm_sqr()).sum();
    let dp = p.mass_form(z) * (lambda * 2.0) + Pencil::form(&p.c, z);
    (2.0 * HALF as f64 + 1.0) * eta * scale * zz / dp.norm()
}
