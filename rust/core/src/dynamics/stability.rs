//! The stability limit of fixed-step RK4 for the lip chain.
//!
//! Linearise about any state: `M x'' + D x' + K x = 0` with `M = m I`,
//! `K = k I + k_c L` and `D = diag(c + mu'(u_i) N_i) + c_c L` (the friction force
//! `mu(V - x') N` contributes `mu'(u) N` to the damping; `L` is the free–free chain Laplacian,
//! eigenvalues in `[0, l_max]`, `l_max = 2 + 2 cos(pi/n)`). For an eigenpair (lambda, phi) with
//! |phi| = 1, `m lambda^2 + delta lambda + kappa = 0` where `delta = phi* D phi` and
//! `kappa = phi* K phi` are real (D, K symmetric) with
//! `kappa in [k, k + k_c l_max]` and `delta in [c + min(0, s_lo N_max), c + max(0, s_hi N_max) + c_c l_max]`
//! (Gershgorin; `s_lo <= mu' <= s_hi` over all slip speeds, `0 <= N_i <= N_max`). So every
//! eigenvalue is a root of such a real quadratic:
//! - complex roots have `|lambda| = sqrt(kappa/m) <= omega_max` and damping ratio
//!   `zeta = delta / (2 sqrt(m kappa)) <= zeta_max = delta_hi / (2 sqrt(m k))`;
//! - real roots have `|lambda| <= |delta| / m <= beta = max(|delta_lo|, |delta_hi|) / m`.
//!
//! RK4's region `|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1` reaches 2.785 on the negative real
//! axis and 2.828 on the imaginary axis, but in the left half-plane its boundary dips to 2.616
//! (near arg z = 0.68 pi, i.e. damping ratio 0.54); between arg z = pi/2 and 0.6 pi (damping
//! ratio up to 0.309) it stays above 2.823 (both checked in the tests). Hence the limit
//! `dt_max = min(R_c / omega_max, 2.78 / beta)`, `R_c = 2.8` if `zeta_max <= 0.3`, else 2.6.
//! Right half-plane roots (negative friction slope beyond the damping) are a physical
//! instability, not a numerical one; the same bound keeps their |z| moderate.
use crate::dynamics::chain::Chain;
use crate::dynamics::friction::FrictionLaw;

/// Safe |z| on the negative real axis (limit 2.7853).
pub const RK4_REAL_RADIUS: f64 = 2.78;
/// Safe |z| for complex eigenvalues with damping ratio <= [`LIGHT_DAMPING`].
pub const RK4_LIGHT_RADIUS: f64 = 2.8;
/// Safe |z| anywhere in the closed left half-plane (boundary minimum 2.6157).
pub const RK4_LEFT_RADIUS: f64 = 2.6;
/// The damping ratio up to which [`RK4_LIGHT_RADIUS`] applies.
pub const LIGHT_DAMPING: f64 = 0.3;

/// The estimated RK4 stability limit and the rates behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityLimit {
    /// The largest stable time step (s).
    pub dt_max: f64,
    /// Highest undamped angular frequency of the chain (rad/s).
    pub omega_max: f64,
    /// Largest real decay/growth rate from damping and friction slope (1/s).
    pub rate: f64,
    /// Bound on the damping ratio of the complex modes.
    pub zeta_max: f64,
}

/// The limit for `chain` with friction `law` and normal forces up to `n_max` (N).
pub fn rk4_limit(chain: &Chain, law: &FrictionLaw, n_max: f64) -> StabilityLimit {
    let (s_lo, s_hi) = law.slope_bounds();
    let l_max = chain.laplacian_max();
    let delta_lo = chain.c + (s_lo * n_max).min(0.0);
    let delta_hi = chain.c + (s_hi * n_max).max(0.0) + chain.cc * l_max;
    let rate = delta_lo.abs().max(delta_hi.abs()) / chain.m;
    let omega_max = chain.omega_max();
    let zeta_max = delta_hi / (2.0 * (chain.m * chain.k).sqrt());
    StabilityLimit::from_bounds(omega_max, rate, zeta_max)
}

impl StabilityLimit {
    /// The RK4 step limit of eigenvalues bounded by `omega_max` (rad/s), a real rate `rate`
    /// (1/s) and a damping ratio `zeta_max` (the chain's and the two-layer blade's alike).
    pub(crate) fn from_bounds(omega_max: f64, rate: f64, zeta_max: f64) -> StabilityLimit {
        let radius = if zeta_max <= LIGHT_DAMPING {
            RK4_LIGHT_RADIUS
        } else {
            RK4_LEFT_RADIUS
        };
        let dt_osc = radius / omega_max;
        let dt_real = if rate > 0.0 {
            RK4_REAL_RADIUS / rate
        } else {
            f64::INFINITY
        };
        StabilityLimit {
            dt_max: dt_osc.min(dt_real),
            omega_max,
            rate,
            zeta_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn amp(re: f64, im: f64) -> f64 {
        // |1 + z + z^2/2 + z^3/6 + z^4/24| for z = re + i im, by complex Horner.
        let (mut pr, mut pi) = (1.0 / 24.0, 0.0);
        for c in [1.0 / 6.0, 0.5, 1.0, 1.0] {
            let nr = pr * re - pi * im + c;
            let ni = pr * im + pi * re;
            pr = nr;
            pi = ni;
        }
        (pr * pr + pi * pi).sqrt()
    }

    fn max_amp(radius: f64, arg_lo: f64, arg_hi: f64) -> f64 {
        let mut worst = 0.0_f64;
        for a in 0..=400 {
            let th = arg_lo + (arg_hi - arg_lo) * f64::from(a) / 400.0;
            for r in 0..=200 {
                let rho = radius * f64::from(r) / 200.0;
                worst = worst.max(amp(rho * th.cos(), rho * th.sin()));
            }
        }
        worst
    }

    #[test]
    fn rk4_region_contains_the_claimed_sectors() {
        use std::f64::consts::PI;
        let light = PI / 2.0 + LIGHT_DAMPING.asin();
        assert!(max_amp(RK4_LIGHT_RADIUS, PI / 2.0, light) <= 1.0);
        assert!(max_amp(RK4_LEFT_RADIUS, PI / 2.0, PI) <= 1.0);
        assert!(amp(-RK4_REAL_RADIUS, 0.0) <= 1.0);
        // ... and the radii are not needlessly small.
        assert!(max_amp(2.63, PI / 2.0, PI) > 1.0);
        assert!(amp(-2.79, 0.0) > 1.0);
    }
}
