//! The linear stability of steady sliding of the two-layer blade against independent
//! references: the dense Schur of the first-order matrix built here from the issue's
//! equations (not from the core's matrices), the chain's solver when the body is held
//! fixed, and the nonlinear growth of a small perturbation in the RK4 integrator.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use nalgebra::DMatrix;
use wiperrs_core::{
    analyse, analyse_two_layer, simulate, Body, BodyParams, FrictionLaw, LipParams, ModesOptions,
    NormalForce, Options, Problem, Schedule, Sliding, Solver, Stability, Which,
};

const L: f64 = 0.65;

fn lip() -> LipParams {
    LipParams {
        mass: 2.6e-3,
        stiffness: 1e4,
        damping: 0.5,
        coupling_stiffness: 0.34,
        coupling_damping: 1.7e-5,
    }
}

fn body() -> Body {
    Body {
        params: BodyParams {
            mass: 0.141,
            bending_stiffness: 18.9,
            damping: 3.45,
            support_stiffness: 1.36e4,
            support_damping: 4.75,
            arm_mass: 0.074,
        },
        support: (0.5 * L - 0.03, 0.5 * L + 0.03),
        mode_cutoff: f64::INFINITY,
    }
}

/// Steady sliding at `omega` (rad/s) on `n` nodes under 15 N/m (trapezoid weights).
struct Case {
    n: usize,
    ds: f64,
    radius: Vec<f64>,
    force: Vec<f64>,
    omega: f64,
    lip: LipParams,
}

impl Case {
    fn new(n: usize, omega: f64) -> Case {
        let ds = L / (n - 1) as f64;
        let w = |i: usize| if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
        Case {
            n,
            ds,
            radius: (0..n).map(|i| 0.12 + i as f64 * ds).collect(),
            force: (0..n).map(|i| 15.0 * ds * w(i)).collect(),
            omega,
            lip: lip(),
        }
    }

    fn sliding(&self) -> Sliding<'_> {
        Sliding {
            lip: self.lip,
            node_length: self.ds,
            law: FrictionLaw::makkar_reference(),
            radius: &self.radius,
            omega: self.omega,
            normal_force: &self.force,
        }
    }

    fn analyse(&self, body: &Body, which: Which) -> Stability {
        let o = ModesOptions {
            which,
            shapes: true,
        };
        analyse_two_layer(&self.sliding(), body, &o, None).unwrap()
    }
}

/// `M`, `C`, `K` (2n x 2n, x block then y block) built here from the equations,
/// independently of the core's `TwoLayerModel`: lip nodes `ds` long (the paper chain's), the
/// body's trapezoid node weights, the connector's
/// share of each node's cell, `k_c / ds` neighbour springs on the lip, the bending energy
/// `B ds / 2 sum kappa_i^2` on the body, the friction slope on the lip's damping.
fn matrices(c: &Case, body: &Body) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (n, ds, l, p) = (c.n, c.ds, c.lip, body.params);
    let len = ds * (n - 1) as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| if i == 0 || i == n - 1 { 0.5 * ds } else { ds })
        .collect();
    let (a0, a1) = body.support;
    let share: Vec<f64> = (0..n)
        .map(|i| {
            let s = i as f64 * ds;
            let lo = (s - 0.5 * ds).max(0.0).max(a0);
            let hi = (s + 0.5 * ds).min(len).min(a1);
            (hi - lo).max(0.0) / (a1 - a0)
        })
        .collect();
    let law = FrictionLaw::makkar_reference();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    let mut cm = DMatrix::zeros(2 * n, 2 * n);
    let mut k = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        let (x, y) = (i, n + i);
        let slope = law.slope(c.omega * c.radius[i]);
        m[(x, x)] = l.mass * ds;
        m[(y, y)] = p.mass * w[i] + p.arm_mass * share[i];
        for (mat, tie) in [(&mut k, l.stiffness * ds), (&mut cm, l.damping * ds)] {
            mat[(x, x)] += tie;
            mat[(y, y)] += tie;
            mat[(x, y)] -= tie;
            mat[(y, x)] -= tie;
        }
        cm[(x, x)] += slope * c.force[i];
        cm[(y, y)] += p.damping * w[i] + p.support_damping * share[i];
        k[(y, y)] += p.support_stiffness * share[i];
    }
    for i in 0..n - 1 {
        for (mat, g) in [
            (&mut k, l.coupling_stiffness / ds),
            (&mut cm, l.coupling_damping / ds),
        ] {
            mat[(i, i)] += g;
            mat[(i + 1, i + 1)] += g;
            mat[(i, i + 1)] -= g;
            mat[(i + 1, i)] -= g;
        }
    }
    let bend = p.bending_stiffness / ds.powi(3);
    for i in 1..n - 1 {
        let st = [(i - 1, 1.0), (i, -2.0), (i + 1, 1.0)];
        for &(r, a) in &st {
            for &(q, b) in &st {
                k[(n + r, n + q)] += bend * a * b;
            }
        }
    }
    (m, cm, k)
}

/// Every eigenvalue (Im >= 0) of the companion `[[0, I], [-M^-1 K, -M^-1 C]]` (scaled).
fn reference_eigenvalues(c: &Case, body: &Body) -> Vec<(f64, f64)> {
    let (m, cm, k) = matrices(c, body);
    let d = m.nrows();
    let minv = DMatrix::from_diagonal(&m.diagonal().map(|v| 1.0 / v));
    // State (z, z' / w0): both blocks of the order of the frequencies.
    let w0 = (0..d)
        .map(|i| k[(i, i)] * minv[(i, i)])
        .fold(1.0, f64::max)
        .sqrt();
    let mut a = DMatrix::zeros(2 * d, 2 * d);
    a.view_mut((0, d), (d, d))
        .copy_from(&(DMatrix::identity(d, d) * w0));
    a.view_mut((d, 0), (d, d)).copy_from(&(-&minv * &k / w0));
    a.view_mut((d, d), (d, d)).copy_from(&(-&minv * &cm));
    let ev = a.complex_eigenvalues();
    ev.iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| (z.re, z.im))
        .collect()
}

fn eigen(s: &Stability) -> Vec<(f64, f64)> {
    s.modes
        .iter()
        .map(|m| (m.growth_rate, 2.0 * std::f64::consts::PI * m.frequency))
        .collect()
}

/// The largest distance of each of `got` to the nearest of `want`, relative to its modulus.
fn worst_match(got: &[(f64, f64)], want: &[(f64, f64)]) -> f64 {
    got.iter()
        .map(|&(a, b)| {
            let near = want
                .iter()
                .map(|&(c, d)| ((a - c).powi(2) + (b - d).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            near / (a * a + b * b).sqrt().max(1.0)
        })
        .fold(0.0, f64::max)
}

#[test]
fn whole_spectrum_equals_an_independent_dense_solve() {
    // Unstable (1 rad/s, the falling branch) and stable (5 rad/s).
    for omega in [1.0, 5.0] {
        let c = Case::new(40, omega);
        let s = c.analyse(&body(), Which::All);
        assert_eq!(s.solver, Solver::Dense);
        let got = eigen(&s);
        let want = reference_eigenvalues(&c, &body());
        // Pairs once: 4n eigenvalues in all.
        let roots: usize = got.iter().map(|z| if z.1 == 0.0 { 1 } else { 2 }).sum();
        assert_eq!(roots, 4 * c.n, "omega {omega}");
        assert!(worst_match(&want, &got) < 1e-5, "omega {omega}: one missed");
        // 1e-9 relative, except where the eigenvalue's own condition allows more: the lip's
        // clustered band is non-normal (as the chain's), and there neither solver places it
        // better than its first-order bound at a backward error of rounding.
        let mut strict = 0;
        for (m, &z) in s.modes.iter().zip(&got) {
            let rel = worst_match(&[z], &want);
            let norm = (z.0 * z.0 + z.1 * z.1).sqrt().max(1.0);
            assert!(
                rel <= 1e-9 || rel * norm <= 10.0 * m.error_bound,
                "{z:?}: {rel:e}"
            );
            strict += usize::from(rel <= 1e-9);
        }
        assert!(
            strict * 10 >= 9 * got.len(),
            "omega {omega}: {strict} of {}",
            got.len()
        );
        assert!(s
            .modes
            .windows(2)
            .all(|m| m[0].growth_rate >= m[1].growth_rate));
    }
}

#[test]
fn six_rightmost_at_308_nodes_match_the_dense_spectrum() {
    let c = Case::new(308, 1.5);
    let right = c.analyse(&body(), Which::Rightmost(6));
    let all = c.analyse(&body(), Which::All);
    let (got, want) = (eigen(&right), eigen(&all));
    assert_eq!(got.len(), 6);
    for j in 0..6 {
        let rel = worst_match(&got[j..=j], &want[j..=j]);
        assert!(
            rel < 1e-9,
            "mode {j}: {:?} vs {:?} ({rel:e})",
            got[j],
            want[j]
        );
    }
    // Unstable: the falling branch at 1.5 rad/s drives the lip's band near 320 Hz.
    assert!(got[0].0 > 0.0);
    if right.solver == Solver::Dense {
        assert!(!right.certified);
    }
}

/// The lip alone on a fixed body (`y = 0`): the x block of the matrices, its companion.
fn lip_alone_eigenvalues(c: &Case, body: &Body) -> Vec<(f64, f64)> {
    let (m, cm, k) = matrices(c, body);
    let n = c.n;
    let block = |a: &DMatrix<f64>| a.view((0, 0), (n, n)).into_owned();
    let (m, cm, k) = (block(&m), block(&cm), block(&k));
    let minv = DMatrix::from_diagonal(&m.diagonal().map(|v| 1.0 / v));
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &cm));
    let ev = a.complex_eigenvalues();
    let mut v: Vec<(f64, f64)> = ev
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| (z.re, z.im))
        .collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    v
}

#[test]
fn a_body_held_fixed_gives_the_lip_alone() {
    let n = 60;
    let c = Case::new(n, 1.0);
    let mut fixed = body();
    fixed.params.mass = 1e4;
    fixed.params.support_stiffness = 1e13;
    fixed.params.bending_stiffness = 1e7;
    let two = eigen(&c.analyse(&fixed, Which::Rightmost(4)));
    let alone = lip_alone_eigenvalues(&c, &fixed);
    for j in 0..4 {
        let rel = worst_match(&two[j..=j], &alone[j..=j]);
        assert!(
            rel < 1e-6,
            "mode {j}: {:?} vs {:?}: {rel:e}",
            two[j],
            alone[j]
        );
    }
    // The lip alone is the paper's chain (its nodes are the chain's): the chain's own
    // analysis gives the same rightmost eigenvalues.
    let o = ModesOptions {
        which: Which::Rightmost(4),
        shapes: false,
    };
    let chain = eigen(&analyse(&c.sliding(), &o, None).unwrap());
    let rel = worst_match(&two, &chain);
    assert!(rel < 1e-6, "held body vs chain, rightmost 4: {rel:e}");
}

/// `|a - b|` of two runs over every node and both layers at each sample.
fn deviation(a: &wiperrs_core::Trajectory, b: &wiperrs_core::Trajectory) -> Vec<f64> {
    (0..a.t.len())
        .map(|j| {
            let row = j * a.record.len()..(j + 1) * a.record.len();
            row.map(|i| (a.x[i] - b.x[i]).powi(2) + (a.body_x[i] - b.body_x[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

/// Where the growth is measured (s): after the kick's first period.
const T1: f64 = 0.002;

/// The body modes kept below `cutoff` Hz, computed here by a dense symmetric solve (not the
/// core's Sturm bisection): mass-normalised columns `Phi` of the body's `K_yy` less the
/// tie, with `M_yy`.
fn kept_modes(c: &Case, body: &Body, cutoff: f64) -> DMatrix<f64> {
    let (m, _, k) = matrices(c, body);
    let n = c.n;
    let tie = c.lip.stiffness * c.ds;
    let mut kb = k.view((n, n), (n, n)).into_owned();
    for i in 0..n {
        kb[(i, i)] -= tie;
    }
    let s: Vec<f64> = (0..n).map(|i| 1.0 / m[(n + i, n + i)].sqrt()).collect();
    let a = DMatrix::from_fn(n, n, |i, j| s[i] * kb[(i, j)] * s[j]);
    let eig = a.symmetric_eigen();
    let w2 = (2.0 * std::f64::consts::PI * cutoff).powi(2);
    let keep: Vec<usize> = (0..n).filter(|&j| eig.eigenvalues[j] <= w2).collect();
    DMatrix::from_fn(n, keep.len(), |i, j| s[i] * eig.eigenvectors[(i, keep[j])])
}

/// `M`, `C`, `K` of the lip on the kept modes: the Galerkin projection `T^T A T` of the
/// nodal matrices with `T = diag(I, Phi)`.
fn reduced_matrices(c: &Case, body: &Body, cutoff: f64) -> [DMatrix<f64>; 3] {
    let phi = kept_modes(c, body, cutoff);
    let (n, nb) = (c.n, phi.ncols());
    let mut t = DMatrix::zeros(2 * n, n + nb);
    t.view_mut((0, 0), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    t.view_mut((n, n), (n, nb)).copy_from(&phi);
    let (m, cm, k) = matrices(c, body);
    [&m, &cm, &k].map(|a| t.transpose() * a * &t)
}

/// Every eigenvalue (Im >= 0) of the companion of `(M, C, K)`.
fn companion_eigenvalues([m, cm, k]: &[DMatrix<f64>; 3]) -> Vec<(f64, f64)> {
    let d = m.nrows();
    let minv = m.clone().try_inverse().unwrap();
    let w0 = (0..d)
        .map(|i| k[(i, i)] / m[(i, i)])
        .fold(1.0, f64::max)
        .sqrt();
    let mut a = DMatrix::zeros(2 * d, 2 * d);
    a.view_mut((0, d), (d, d))
        .copy_from(&(DMatrix::identity(d, d) * w0));
    a.view_mut((d, 0), (d, d)).copy_from(&(-&minv * k / w0));
    a.view_mut((d, d), (d, d)).copy_from(&(-&minv * cm));
    a.complex_eigenvalues()
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| (z.re, z.im))
        .collect()
}

#[test]
fn on_the_kept_body_modes_the_spectrum_equals_an_independent_dense_solve() {
    // A finite cutoff: the analysis is of the model the integrators run, the lip on the
    // body's modes below it (fewer than the nodes), not of the nodal body.
    for omega in [1.0, 5.0] {
        let c = Case::new(40, omega);
        let mut b = body();
        b.mode_cutoff = 5e3;
        let s = c.analyse(&b, Which::All);
        let want = companion_eigenvalues(&reduced_matrices(&c, &b, 5e3));
        let kept = want.len() - c.n; // pairs once: n + kept when every root is complex
        assert!(kept > 2 && kept < c.n, "kept {kept}");
        let got = eigen(&s);
        let roots =
            |v: &[(f64, f64)]| -> usize { v.iter().map(|z| if z.1 == 0.0 { 1 } else { 2 }).sum() };
        assert_eq!(roots(&got), roots(&want), "omega {omega}");
        assert!(worst_match(&want, &got) < 1e-6, "omega {omega}: one missed");
        let mut strict = 0;
        for (m, &z) in s.modes.iter().zip(&got) {
            let rel = worst_match(&[z], &want);
            let norm = (z.0 * z.0 + z.1 * z.1).sqrt().max(1.0);
            assert!(
                rel <= 1e-9 || rel * norm <= 10.0 * m.error_bound,
                "{z:?}: {rel:e} (bound {:e})",
                m.error_bound
            );
            strict += usize::from(rel <= 1e-9);
        }
        assert!(
            strict * 10 >= 9 * got.len(),
            "omega {omega}: {strict} of {}",
            got.len()
        );
        // The body's nodal shape is Phi q: a held body's modes show no body motion; here
        // the rightmost mode moves both layers.
        assert_eq!(s.modes[0].body_shape_re.len(), c.n);
    }
}

#[test]
fn on_the_kept_body_modes_six_rightmost_at_308_nodes_are_certified() {
    // The reference's mesh and cutoff: stable at 2.36 rad/s (the arm's yaw mode and the
    // rail's bending modes are the rightmost), unstable at 1.5 (the lip's band).
    for omega in [2.36, 1.5] {
        let c = Case::new(308, omega);
        let mut b = body();
        b.mode_cutoff = 5e3;
        let right = c.analyse(&b, Which::Rightmost(6));
        assert_eq!(right.solver, Solver::ShiftInvert, "omega {omega}");
        assert!(right.certified);
        let all = eigen(&c.analyse(&b, Which::All));
        let got = eigen(&right);
        for j in 0..6 {
            let rel = worst_match(&got[j..=j], &all[j..=j]);
            assert!(
                rel < 1e-9,
                "omega {omega} mode {j}: {:?} vs {:?}: {rel:e}",
                got[j],
                all[j]
            );
        }
    }
}

/// Steady sliding of both layers: the lip's `x*` and the body's nodal `y*` of `K z* = F`
/// (`K` the nodal matrix, or on the kept modes `T^T K T` with `y* = Phi q*`).
fn steady(c: &Case, b: &Body) -> (Vec<f64>, Vec<f64>) {
    let n = c.n;
    let law = FrictionLaw::makkar_reference();
    let load = |d: usize| {
        let mut f = nalgebra::DVector::zeros(d);
        for i in 0..n {
            f[i] = law.mu(c.omega * c.radius[i]) * c.force[i];
        }
        f
    };
    if b.mode_cutoff.is_infinite() {
        let (_, _, k) = matrices(c, b);
        let z = k.lu().solve(&load(2 * n)).unwrap();
        return (0..n).map(|i| (z[i], z[n + i])).unzip();
    }
    let phi = kept_modes(c, b, b.mode_cutoff);
    let [_, _, k] = reduced_matrices(c, b, b.mode_cutoff);
    let z = k.lu().solve(&load(n + phi.ncols())).unwrap();
    let y = &phi * z.rows(n, phi.ncols());
    ((0..n).map(|i| z[i]).collect(), y.iter().copied().collect())
}

/// The growth of a small kick along the rightmost mode in the RK4 integrator against the
/// analysis's growth rate, on `b` (every body mode, or those below its cutoff).
fn growth_check(b: Body) {
    let n = 40;
    let c = Case::new(n, 1.0);
    let s = c.analyse(&b, Which::Rightmost(2));
    let (sigma, second) = (s.modes[0].growth_rate, s.modes[1].growth_rate);
    assert!(sigma > 1000.0 && second < 0.75 * sigma, "{sigma} {second}");
    let (xs, ys) = steady(&c, &b);
    let xrel = xs
        .iter()
        .zip(&s.steady_state)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(xrel < 1e-9 * xs.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
    // Kick both layers by 1e-15 m along the rightmost mode, and follow the difference from
    // an unkicked run: the steady state's own rounding (K is stiff: ~1e-14 m here) grows
    // alike in both and cancels, and the difference stays below 1e-6 m.
    // The mode itself, both layers: x(0) = Re v, x'(0) = Re(lambda v) of x = Re(e^(lambda t) v).
    let m0 = &s.modes[0];
    let lam = (m0.growth_rate, 2.0 * std::f64::consts::PI * m0.frequency);
    let start = |re: &[f64], im: &[f64], at: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let x = (0..n).map(|i| at[i] + 1e-15 * re[i]).collect();
        let v = (0..n)
            .map(|i| 1e-15 * (lam.0 * re[i] - lam.1 * im[i]))
            .collect();
        (x, v)
    };
    let (x0, v0) = start(&m0.shape_re, &m0.shape_im, &xs);
    let (y0, w0) = start(&m0.body_shape_re, &m0.body_shape_im, &ys);
    let law = FrictionLaw::makkar_reference();
    let mut problem = Problem {
        lip: c.lip,
        node_length: c.ds,
        friction: law,
        radius: c.radius.clone(),
        normal_force: NormalForce::Constant(c.force.clone()),
        omega: Schedule::Constant(c.omega),
        x0,
        v0,
        body: Some(b),
        body_x0: y0,
        body_v0: w0,
    };
    // Two windows one period apart (the same phase of the envelope), from T1 on.
    let period = 1.0 / s.modes[0].frequency;
    let o = Options::rk4(T1 + 2.05 * period, 1e-6, 1e6);
    let tr = simulate(&problem, &o).unwrap();
    problem.x0 = xs.clone();
    problem.v0 = vec![0.0; n];
    problem.body_x0 = ys.clone();
    problem.body_v0 = vec![0.0; n];
    let base = simulate(&problem, &o).unwrap();
    let dev = deviation(&tr, &base);
    // The envelope: the largest deviation over one period, late enough that the other
    // modes have faded relative to the rightmost one.
    let peak = |t0: f64| {
        tr.t.iter()
            .zip(&dev)
            .filter(|(t, _)| **t >= t0 && **t < t0 + period)
            .map(|(_, d)| *d)
            .fold(0.0, f64::max)
    };
    let (t1, t2) = (T1, T1 + period);
    let measured = (peak(t2) / peak(t1)).ln() / (t2 - t1);
    println!("growth: predicted {sigma}, measured {measured}, second {second}");
    assert!(
        (measured / sigma - 1.0).abs() < 0.02,
        "{measured} vs {sigma}"
    );
    // Still small: the linearisation holds (slip speed change well under V).
    assert!(peak(t2) < 1e-6);
}

#[test]
fn a_small_perturbation_grows_at_the_rightmost_growth_rate() {
    let mut b = body();
    b.mode_cutoff = f64::INFINITY; // the integrator keeps every body mode, as the analysis
    growth_check(b);
}

#[test]
fn on_the_kept_body_modes_a_small_perturbation_grows_at_their_growth_rate() {
    // The integrator and the analysis both on the modes below 5 kHz (fewer than the nodes).
    let mut b = body();
    b.mode_cutoff = 5e3;
    growth_check(b);
}

#[test]
fn bad_input_and_cancellation_give_typed_errors() {
    let c = Case::new(40, 1.0);
    let o = ModesOptions {
        which: Which::Rightmost(3),
        shapes: false,
    };
    let cancel = wiperrs_core::Cancel::new();
    cancel.raise();
    let err = analyse_two_layer(&c.sliding(), &body(), &o, Some(&cancel)).unwrap_err();
    assert!(
        matches!(err, wiperrs_core::Error::Cancelled { .. }),
        "{err}"
    );
    let mut outside = body();
    outside.support = (0.6, 0.7); // beyond the 0.65 m blade
    let err = analyse_two_layer(&c.sliding(), &outside, &o, None).unwrap_err();
    assert!(err.to_string().contains("support end"), "{err}");
    let none = ModesOptions {
        which: Which::Rightmost(0),
        shapes: false,
    };
    assert!(analyse_two_layer(&c.sliding(), &body(), &none, None).is_err());
    // Every eigenvalue is the dense solve: refused beyond its size, naming it.
    let big = Case::new(400, 1.0);
    let all = ModesOptions {
        which: Which::All,
        shapes: false,
    };
    let err = analyse_two_layer(&big.sliding(), &body(), &all, None).unwrap_err();
    assert!(err.to_string().contains("320"), "{err}");
}

#[test]
fn a_body_without_support_stiffness_has_no_steady_state_but_has_its_modes() {
    let c = Case::new(30, 5.0);
    let mut free = body();
    free.params.support_stiffness = 0.0;
    let s = c.analyse(&free, Which::All);
    // K is singular (the free blade translates and rotates): no steady state under a force.
    assert!(s.steady_state.iter().all(|x| x.is_nan()));
    let held = c.analyse(&body(), Which::Rightmost(1));
    assert!(held.steady_state.iter().all(|x| x.is_finite()));
    let want = reference_eigenvalues(&c, &free);
    assert!(worst_match(&eigen(&s), &want) < 1e-6);
}

#[test]
fn the_shift_invert_path_is_certified_only_when_its_count_agrees() {
    // Small blades, where the argument-principle count fits its budget: each certified
    // result equals the dense spectrum's rightmost; where the count finds more eigenvalues
    // right of its line than Arnoldi did, the dense solver runs instead and says so.
    let mut certified = 0;
    for n in [8, 12] {
        for omega in [0.3, 1.0, 1.5, 3.0] {
            let c = Case::new(n, omega);
            let right = c.analyse(&body(), Which::Rightmost(6));
            let all = eigen(&c.analyse(&body(), Which::All));
            let got = eigen(&right);
            for j in 0..6 {
                let rel = worst_match(&got[j..=j], &all[j..=j]);
                assert!(rel < 1e-9, "n {n} omega {omega} mode {j}: {rel:e}");
            }
            match right.solver {
                Solver::ShiftInvert => {
                    assert!(right.certified);
                    certified += 1;
                }
                _ => assert!(!right.certified),
            }
        }
    }
    assert!(certified >= 6, "{certified} of 8 certified");
}

#[test]
fn beyond_the_dense_size_the_two_layer_analysis_is_refused() {
    let c = Case::new(400, 1.5);
    let o = ModesOptions {
        which: Which::Rightmost(3),
        shapes: false,
    };
    let err = analyse_two_layer(&c.sliding(), &body(), &o, None).unwrap_err();
    assert!(err.to_string().contains("320"), "{err}");
}
