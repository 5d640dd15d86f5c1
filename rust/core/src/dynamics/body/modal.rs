//! The body's undamped modes on its support: `K phi = omega^2 M phi` with `K` the
//! pentadiagonal bending stiffness plus the support springs and `M` the diagonal node masses.
//!
//! With `A = M^(-1/2) K M^(-1/2)` (symmetric, pentadiagonal), the eigenvalues below a cut are
//! found by bisection on the Sturm count ([`SymBand::count_below`]: the inertia of
//! `A - sigma I`), so none is missed, and each eigenvector by inverse iteration on the
//! shifted band (orthogonalised within a cluster, as LAPACK's dstein), then refined by its
//! Rayleigh quotient and checked by its residual. The shapes `phi = M^(-1/2) psi` are
//! mass-normalised: `phi_k^T M phi_l = delta_kl`, `phi_k^T K phi_l = omega_k^2 delta_kl`.
//! O(n) per mode and bisection step: the lowest few dozen modes of thousands of nodes take
//! milliseconds.
use super::banded::SymBand;
use crate::error::{Error, Result};

/// Modes of a symmetric pencil `(K, M)`, lowest first.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Nodes.
    pub n: usize,
    /// `omega_k^2` ((rad/s)^2), ascending, >= 0.
    pub omega2: Vec<f64>,
    /// Mass-normalised shapes, mode-major: mode `k` is `shapes[k * n .. (k + 1) * n]`.
    pub shapes: Vec<f64>,
}

impl Modes {
    /// Number of modes.
    pub fn count(&self) -> usize {
        self.omega2.len()
    }

    /// Shape of mode `k` (length n).
    pub fn shape(&self, k: usize) -> &[f64] {
        &self.shapes[k * self.n..(k + 1) * self.n]
    }

    /// Frequencies (Hz).
    pub fn frequencies(&self) -> Vec<f64> {
        self.omega2
            .iter()
            .map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }
}

/// Which modes to find.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Keep {
    /// Those with `omega^2 <= cut` ((rad/s)^2; infinity: all).
    Below(f64),
    /// The lowest `k` (at most n).
    Lowest(usize),
}

/// The modes of `K` (three upper bands) and the positive diagonal `M`; `energy(phi)` is
/// `phi^T K phi` in a form without cancellation (a sum of squares), which gives the
/// eigenvalues near zero (the rigid modes of a free blade) to full relative accuracy where the
/// band product would leave `eps ||K||`.
pub fn modes(
    k_bands: &[Vec<f64>; 3],
    mass: &[f64],
    energy: &dyn Fn(&[f64]) -> f64,
    keep: Keep,
) -> Result<Modes> {
    let n = mass.len();
    let inv_sqrt: Vec<f64> = mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let band = |d: usize| -> Vec<f64> {
        (0..n)
            .map(|i| {
                if i + d < n {
                    k_bands[d][i] * inv_sqrt[i] * inv_sqrt[i + d]
                } else {
                    0.0
                }
            })
            .collect()
    };
    let a = SymBand {
        diag: band(0),
        first: band(1),
        second: band(2),
    };
    let (lo, hi) = a.gershgorin();
    let scale = a.norm_max().max(f64::MIN_POSITIVE);
    let tiny = f64::EPSILON * scale;
    let count = match keep {
        Keep::Below(cut) if cut >= hi => n,
        Keep::Below(cut) => a.count_below(cut, tiny).min(n),
        Keep::Lowest(k) => k.min(n),
    };
    let lambda = bisect_all(&a, count, (lo - tiny, hi + tiny), tiny);
    let mut shapes = vec![0.0; count * n];
    let mut omega2 = Vec::with_capacity(count);
    let cluster_gap = 1e-10 * scale.max(hi.abs());
    for k in 0..count {
        // Earlier modes of the same cluster: the new vector is kept orthogonal to them.
        let first = (0..k)
            .find(|&j| (lambda[k] - lambda[j]).abs() <= cluster_gap * (k - j) as f64)
            .unwrap_or(k);
        let (done, rest) = shapes.split_at_mut(k * n);
        let psi = &mut rest[..n];
        inverse_iteration(&a, lambda[k], &done[first * n..], psi, k, tiny)?;
    }
    // psi -> phi = M^(-1/2) psi, and omega^2 = phi^T K phi (phi^T M phi = 1).
    for k in 0..count {
        let phi = &mut shapes[k * n..(k + 1) * n];
        for (v, s) in phi.iter_mut().zip(&inv_sqrt) {
            *v *= s;
        }
        omega2.push(energy(phi).max(0.0));
    }
    // Rayleigh quotients may reorder eigenvalues of a tight cluster by an ulp: keep order.
    for k in 1..count {
        if omega2[k] < omega2[k - 1] {
            omega2[k] = omega2[k - 1];
        }
    }
    Ok(Modes { n, omega2, shapes })
}

/// The lowest `count` eigenvalues by bisection on the Sturm count, to a few ulps of the
/// matrix's scale. Each bracket is narrowed by every count evaluated (as LAPACK's dstebz).
fn bisect_all(a: &SymBand, count: usize, (lo, hi): (f64, f64), tiny: f64) -> Vec<f64> {
    let mut lower = vec![lo; count];
    let mut upper = vec![hi; count];
    let tol = 4.0 * f64::EPSILON * lo.abs().max(hi.abs());
    for k in 0..count {
        let (mut l, mut u) = (lower[k], upper[k]);
        while u - l > tol.max(2.0 * f64::EPSILON * l.abs().max(u.abs())) {
            let mid = 0.5 * (l + u);
            if mid <= l || mid >= u {
                break;
            }
            let c = a.count_below(mid, tiny);
            // Eigenvalue j (0-based) is below mid iff c > j.
            for j in k..count {
                if c > j {
                    upper[j] = upper[j].min(mid);
                } else {
                    lower[j] = lower[j].max(mid);
                }
            }
            if c > k {
                u = mid;
            } else {
                l = mid;
            }
        }
        lower[k] = l;
        upper[k] = u;
    }
    (0..count).map(|k| 0.5 * (lower[k] + upper[k])).collect()
}

/// Inverse iteration for the eigenvalue near `lambda` into `psi` (unit length), kept
/// orthogonal to the unit vectors in `cluster` (earlier modes of the same cluster, length a
/// multiple of n), after checking the residual.
fn inverse_iteration(
    a: &SymBand,
    lambda: f64,
    cluster: &[f64],
    psi: &mut [f64],
    mode: usize,
    tiny: f64,
) -> Result<()> {
    let n = a.n();
    // A deterministic start rich in every mode (no node is a node of all of them).
    for (i, v) in psi.iter_mut().enumerate() {
        *v = 1.0 + 0.5 * ((i as f64 + 1.0) * (0.7 + mode as f64 * 0.31)).sin();
    }
    let scale = a.norm_max().max(f64::MIN_POSITIVE);
    let shift = lambda + 10.0 * f64::EPSILON * scale;
    let mut ax = vec![0.0; n];
    for _ in 0..4 {
        orthogonalise(psi, cluster, n);
        normalise(psi);
        a.solve_shifted(shift, psi, tiny);
    }
    orthogonalise(psi, cluster, n);
    normalise(psi);
    a.apply(psi, &mut ax);
    let rq: f64 = psi.iter().zip(&ax).map(|(p, q)| p * q).sum();
    let residual = psi
        .iter()
        .zip(&ax)
        .map(|(p, q)| (q - rq * p).powi(2))
        .sum::<f64>()
        .sqrt();
    if residual.is_nan() || residual > 1e-8 * scale {
        return Err(Error::EigenSolveFailed {
            nodes: n,
            reason: "a body mode's inverse iteration did not converge (residual above 1e-8 of \
                     the stiffness scale)",
            found: mode,
            expected: mode + 1,
        });
    }
    Ok(())
}

fn orthogonalise(psi: &mut [f64], cluster: &[f64], n: usize) {
    for other in cluster.chunks_exact(n) {
        let dot: f64 = psi.iter().zip(other).map(|(a, b)| a * b).sum();
        for (p, o) in psi.iter_mut().zip(other) {
            *p -= dot * o;
        }
    }
}

fn normalise(psi: &mut [f64]) {
    let norm = psi.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 && norm.is_finite() {
        for v in psi.iter_mut() {
            *v /= norm;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense symmetric eigen-solve of the same pencil (nalgebra), the independent check.
    fn dense(k: &[Vec<f64>; 3], m: &[f64]) -> Vec<f64> {
        let n = m.len();
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        for d in 0..3 {
            for i in 0..n.saturating_sub(d) {
                let v = k[d][i] / (m[i] * m[i + d]).sqrt();
                a[(i, i + d)] = v;
                a[(i + d, i)] = v;
            }
        }
        let mut e: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        e
    }

    fn band_energy(k: &[Vec<f64>; 3]) -> impl Fn(&[f64]) -> f64 + '_ {
        move |phi: &[f64]| {
            let n = phi.len();
            let mut e = 0.0;
            for i in 0..n {
                e += k[0][i] * phi[i] * phi[i];
                for d in 1..3 {
                    if i + d < n {
                        e += 2.0 * k[d][i] * phi[i] * phi[i + d];
                    }
                }
            }
            e
        }
    }

    fn beam(n: usize, support: bool) -> ([Vec<f64>; 3], Vec<f64>) {
        let mut k = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for i in 1..n - 1 {
            let s = [1.0, -2.0, 1.0];
            for r in 0..3 {
                for c in r..3 {
                    k[c - r][i - 1 + r] += 1e6 * s[r] * s[c];
                }
            }
        }
        if support {
            k[0][n / 2] += 3e3;
            k[0][n / 2 + 1] += 3e3;
        }
        let mut m: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * (i % 3) as f64).collect();
        m[0] *= 0.5;
        m[n - 1] *= 0.5;
        (k, m)
    }

    #[test]
    fn eigenvalues_match_a_dense_solve_and_shapes_are_mass_orthonormal() {
        for support in [true, false] {
            let (k, m) = beam(60, support);
            let want = dense(&k, &m);
            let got = modes(&k, &m, &band_energy(&k), Keep::Lowest(60)).unwrap();
            let scale = want[59];
            for (j, (g, w)) in got.omega2.iter().zip(&want).enumerate() {
                assert!(
                    (g - w.max(0.0)).abs() <= 1e-9 * scale,
                    "{support} mode {j}: {g} vs {w}"
                );
            }
            for a in 0..60 {
                for b in 0..60 {
                    let dot: f64 = (0..60)
                        .map(|i| m[i] * got.shape(a)[i] * got.shape(b)[i])
                        .sum();
                    let want = if a == b { 1.0 } else { 0.0 };
                    assert!((dot - want).abs() < 1e-8, "{support} <{a}|M|{b}> = {dot}");
                }
            }
        }
    }

    #[test]
    fn a_cut_keeps_exactly_the_modes_below_it() {
        let (k, m) = beam(80, true);
        let all = dense(&k, &m);
        let cut = 0.5 * (all[9] + all[10]);
        let e = band_energy(&k);
        let got = modes(&k, &m, &e, Keep::Below(cut)).unwrap();
        assert_eq!(got.count(), 10);
        assert_eq!(
            modes(&k, &m, &e, Keep::Below(f64::INFINITY))
                .unwrap()
                .count(),
            80
        );
    }
}
