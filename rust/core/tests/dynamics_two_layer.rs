//! The two-layer blade (a body carrying the lip) against closed forms and invariants: the
//! free-free beam's bending frequencies and their second-order convergence, a rigid body on
//! its support, free vibration at those frequencies in the integrator, the energy balance
//! of both layers, bit-identity across instruction sets and reruns.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use std::f64::consts::PI;

use wiperrs_core::{
    body_modes, simulate, stability_limit, Body, BodyParams, FrictionLaw, Isa, Keep, LipParams,
    Method, NormalForce, Options, Problem, Schedule,
};

const L: f64 = 0.65;
const B: f64 = 19.0;
const MB: f64 = 0.14;
/// beta_n L of the free-free beam's first four bending modes.
const BETA_L: [f64; 4] = [4.730_040_7, 7.853_204_6, 10.995_607_8, 14.137_165_5];

fn free_free(n: usize) -> (Body, f64) {
    let ds = L / (n - 1) as f64;
    let body = Body {
        params: BodyParams {
            mass: MB,
            bending_stiffness: B,
            damping: 0.0,
            support_stiffness: 0.0,
            support_damping: 0.0,
            arm_mass: 0.0,
        },
        support: (0.3 * L, 0.4 * L),
        mode_cutoff: f64::INFINITY,
    };
    (body, ds)
}

fn beam_frequency(j: usize) -> f64 {
    BETA_L[j] * BETA_L[j] * (B / MB).sqrt() / (2.0 * PI * L * L)
}

#[test]
fn free_free_bending_frequencies_converge_at_second_order() {
    let mut errors = Vec::new();
    for n in [77, 154, 308, 616] {
        let (body, ds) = free_free(n);
        // A lip of 1e-7 kg/m riding with the body changes nothing measurable.
        let modes = body_modes(&body, 1e-7, n, ds, Keep::Lowest(6)).unwrap();
        let f = modes.frequencies();
        // Two rigid modes (translation, rotation) at zero.
        assert!(f[0] < 1e-3 && f[1] < 1e-3, "rigid modes {:?}", &f[..2]);
        let err: Vec<f64> = (0..4)
            .map(|j| (f[j + 2] / beam_frequency(j) - 1.0).abs())
            .collect();
        if n == 308 {
            assert!(err.iter().all(|&e| e < 1e-3), "308 nodes: {err:?}");
        }
        errors.push(err);
    }
    for pair in errors.windows(2) {
        for j in 0..4 {
            let order = (pair[0][j] / pair[1][j]).log2();
            assert!((order - 2.0).abs() < 0.1, "mode {j}: order {order}");
        }
    }
}

/// A lip so light and stiff that it rides with the body, no lip coupling, no damping.
fn riding_lip() -> LipParams {
    LipParams {
        mass: 1e-5,
        stiffness: 4e4,
        damping: 0.0,
        coupling_stiffness: 0.0,
        coupling_damping: 0.0,
    }
}

fn free_problem(body: Body, n: usize, ds: f64, y0: Vec<f64>) -> Problem {
    Problem {
        lip: riding_lip(),
        node_length: ds,
        // Zero slope and, with N = 0, no force: Coulomb friction of a free blade.
        friction: FrictionLaw::coulomb(0.3, 1e-3).unwrap(),
        radius: (0..n).map(|i| 0.12 + i as f64 * ds).collect(),
        normal_force: NormalForce::Constant(vec![0.0; n]),
        omega: Schedule::Constant(0.0),
        x0: y0.clone(),
        v0: vec![0.0; n],
        body: Some(body),
        body_x0: y0,
        body_v0: vec![0.0; n],
    }
}

/// The mean period between upward zero crossings of `y` (linear interpolation).
fn period(t: &[f64], y: &[f64]) -> f64 {
    let mut crossings = Vec::new();
    for j in 1..y.len() {
        if y[j - 1] < 0.0 && y[j] >= 0.0 {
            let s = -y[j - 1] / (y[j] - y[j - 1]);
            crossings.push(t[j - 1] + s * (t[j] - t[j - 1]));
        }
    }
    let k = crossings.len() - 1;
    (crossings[k] - crossings[0]) / k as f64
}

#[test]
fn a_bent_free_blade_rings_at_its_bending_frequency() {
    let n = 308;
    let (mut body, ds) = free_free(n);
    body.mode_cutoff = 1000.0;
    let shape = body_modes(&body, 1e-5, n, ds, Keep::Lowest(3)).unwrap();
    let y0: Vec<f64> = shape.shape(2).iter().map(|v| 1e-4 * v).collect();
    let problem = free_problem(body, n, ds, y0);
    let limit = stability_limit(&problem).unwrap();
    let dt = 2e-6;
    assert!(dt < limit.dt_max, "{limit:?}");
    let tr = simulate(&problem, &Options::rk4(0.2, dt, 1.0 / dt)).unwrap();
    assert_eq!(tr.body_modes, 6, "rigid, bending up to 847 Hz");
    let heel: Vec<f64> = (0..tr.t.len()).map(|j| tr.body_x[j * n]).collect();
    let f = 1.0 / period(&tr.t, &heel);
    assert!(
        (f / beam_frequency(0) - 1.0).abs() < 1e-3,
        "{f} Hz vs {}",
        beam_frequency(0)
    );
    // The lip rides with the body.
    let worst = (0..tr.x.len())
        .map(|c| (tr.x[c] - tr.body_x[c]).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-3 * 1e-4 * shape.shape(2)[0].abs(),
        "lip lags the body by {worst}"
    );
}

#[test]
fn a_rigid_blade_on_its_support_translates_at_the_arm_frequency() {
    let n = 101;
    let ds = L / 100.0;
    let (k_a, m_a) = (5000.0, 0.04);
    let body = Body {
        params: BodyParams {
            mass: MB,
            bending_stiffness: 1e6,
            damping: 0.0,
            support_stiffness: k_a,
            support_damping: 0.0,
            arm_mass: m_a,
        },
        // Centred: translation and yaw do not couple.
        support: (0.5 * L - 0.03, 0.5 * L + 0.03),
        mode_cutoff: 200.0,
    };
    let lip = riding_lip();
    let want = (k_a / (MB * L + lip.mass * L + m_a)).sqrt() / (2.0 * PI);
    // The two lowest: the yaw about the connector (its springs resist it over only 60 mm),
    // then the translation, the one whose ends move together.
    let modes = body_modes(&body, lip.mass, n, ds, Keep::Lowest(2)).unwrap();
    let translation = (0..2)
        .find(|&k| modes.shape(k)[0] * modes.shape(k)[n - 1] > 0.0)
        .unwrap();
    let f_mode = modes.frequencies()[translation];
    // B = 1e6 N m^2 leaves a flexibility correction of order (f / f_bending)^2 ~ 1e-6.
    assert!(
        (f_mode / want - 1.0).abs() < 1e-5,
        "{f_mode} Hz vs {want} Hz"
    );
    let problem = free_problem(body, n, ds, vec![1e-4; n]);
    let tr = simulate(&problem, &Options::rk4(0.5, 2e-5, 5e4)).unwrap();
    let centre: Vec<f64> = (0..tr.t.len()).map(|j| tr.body_x[j * n + n / 2]).collect();
    let f = 1.0 / period(&tr.t, &centre);
    assert!((f / want - 1.0).abs() < 1e-4, "{f} Hz vs {want} Hz");
    assert!(
        (f / f_mode - 1.0).abs() < 1e-4,
        "{f} Hz vs the mode's {f_mode} Hz"
    );
}

/// The reference-like blade: a light lip on a body held at the connector, Stribeck friction
/// from a speed step, damping everywhere.
fn sliding(n: usize) -> Problem {
    let ds = L / (n - 1) as f64;
    let lip = LipParams {
        mass: 2.6e-3,
        stiffness: 1e4,
        damping: 0.5,
        coupling_stiffness: 0.34,
        coupling_damping: 1.7e-5,
    };
    let body = Body {
        params: BodyParams {
            mass: MB,
            bending_stiffness: B,
            damping: 3.0,
            support_stiffness: 5000.0,
            support_damping: 3.0,
            arm_mass: 0.05,
        },
        support: (0.5 * L - 0.03, 0.5 * L + 0.03),
        mode_cutoff: 2000.0,
    };
    Problem {
        lip,
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: (0..n).map(|i| 0.12 + i as f64 * ds).collect(),
        normal_force: NormalForce::Constant(
            (0..n)
                .map(|i| 15.0 * ds * if i == 0 || i == n - 1 { 0.5 } else { 1.0 })
                .collect(),
        ),
        omega: Schedule::Constant(1.0),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: Some(body),
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    }
}

/// The largest `|(E - E0) - (W - D)|` over the run, and the friction work at the end.
fn energy_residual(problem: &Problem, dt: f64) -> (f64, f64) {
    let mut o = Options::rk4(0.3, dt, 1e3);
    o.energy = true;
    let tr = simulate(problem, &o).unwrap();
    let e = tr.energy.as_ref().unwrap();
    let last = e.stored.len() - 1;
    assert!(e.dissipated[last] > 0.0 && e.stored[last] > 0.0);
    assert!(e.dissipated.windows(2).all(|d| d[1] >= d[0]));
    let worst = (0..=last)
        .map(|j| ((e.stored[j] - e.stored[0]) - (e.friction_work[j] - e.dissipated[j])).abs())
        .fold(0.0, f64::max);
    (worst, e.friction_work[last].abs())
}

#[test]
fn energy_balance_of_both_layers_closes() {
    // Sliding on the rising branch everywhere (5 rad/s): a smooth transient.
    let mut problem = sliding(77);
    problem.omega = Schedule::Constant(5.0);
    let (worst, work) = energy_residual(&problem, 1e-5);
    assert!(
        work > 1e-4 && worst <= 1e-8 * work,
        "residual {worst:e} of {work:e}"
    );
    // Stick-slip at the heel (1 rad/s): the residual is RK4's truncation error, O(dt^4).
    let (coarse, work) = energy_residual(&sliding(77), 5e-6);
    let (fine, _) = energy_residual(&sliding(77), 2.5e-6);
    assert!(
        coarse <= 1e-5 * work && fine < coarse / 8.0,
        "{coarse:e} -> {fine:e} of {work:e}"
    );
}

#[test]
fn every_instruction_set_and_rerun_gives_the_same_bits() {
    let problem = sliding(77);
    let mut results = Vec::new();
    for isa in Isa::all_supported() {
        let mut o = Options::rk4(0.05, 1e-5, 2e3);
        o.isa = Some(isa);
        o.energy = true;
        results.push(simulate(&problem, &o).unwrap());
    }
    let again = simulate(&problem, &{
        let mut o = Options::rk4(0.05, 1e-5, 2e3);
        o.energy = true;
        o
    })
    .unwrap();
    for r in &results {
        assert_eq!(r.x, results[0].x);
        assert_eq!(r.v, results[0].v);
        assert_eq!(r.body_x, results[0].body_x);
        assert_eq!(r.energy, results[0].energy);
    }
    assert_eq!(again.x, results[0].x);
}

#[test]
fn the_step_guard_names_the_two_layer_limit() {
    let problem = sliding(77);
    let limit = stability_limit(&problem).unwrap();
    let err = simulate(&problem, &Options::rk4(0.01, 2.0 * limit.dt_max, 100.0));
    assert!(err.is_err());
    // Within the limit the run is stable from a speed step.
    let dt = 1e-5_f64.min(limit.dt_max);
    let tr = simulate(&problem, &Options::rk4(0.1, dt, 1.0 / dt / 10.0)).unwrap();
    assert!(tr.x.iter().all(|v| v.abs() < 1e-2));
}

#[test]
fn dopri5_agrees_with_rk4_and_closes_the_energy_balance() {
    let mut problem = sliding(77);
    problem.omega = Schedule::Constant(5.0);
    let rk4 = simulate(&problem, &Options::rk4(0.05, 2.5e-6, 2e3)).unwrap();
    let mut o = Options::rk4(0.05, 2.5e-6, 2e3);
    o.method = Method::Dopri5;
    o.rtol = 1e-9;
    o.atol = 1e-14;
    o.energy = true;
    let dp = simulate(&problem, &o).unwrap();
    let scale = rk4.x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let worst = rk4
        .x
        .iter()
        .zip(&dp.x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6 * scale, "lip: {worst:e} of {scale:e}");
    let bscale = rk4.body_x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let bworst = rk4
        .body_x
        .iter()
        .zip(&dp.body_x)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(bworst < 1e-6 * bscale, "body: {bworst:e} of {bscale:e}");
    let e = dp.energy.as_ref().unwrap();
    let last = e.stored.len() - 1;
    let residual = (0..=last)
        .map(|j| ((e.stored[j] - e.stored[0]) - (e.friction_work[j] - e.dissipated[j])).abs())
        .fold(0.0, f64::max);
    assert!(
        residual <= 1e-8 * e.friction_work[last].abs(),
        "residual {residual:e}"
    );
    // Every instruction set gives the same bits.
    for isa in Isa::all_supported() {
        let mut oi = o.clone();
        oi.isa = Some(isa);
        let r = simulate(&problem, &oi).unwrap();
        assert_eq!(
            (r.x, r.body_x, r.steps),
            (dp.x.clone(), dp.body_x.clone(), dp.steps)
        );
    }
}

/// With every body mode above the cutoff the body keeps no mode and stays at rest: the lip is
/// then the paper's chain on a fixed base, node for node (every lip node `ds` long, as the
/// chain's), to rounding, with both integrators.
#[test]
fn a_body_that_keeps_no_mode_is_the_paper_chain() {
    let n = 77;
    let mut problem = sliding(n);
    problem.lip = LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping: 3.87,
        coupling_stiffness: 0.34,
        coupling_damping: 1.3e-4,
    };
    problem.omega = Schedule::Constant(2.36);
    let body = problem.body.as_mut().unwrap();
    body.params.support_stiffness = 1e12;
    body.params.bending_stiffness = 1e6;
    body.mode_cutoff = 1.0;
    let mut adaptive = Options::rk4(0.2, 1e-4, 1e3);
    adaptive.method = Method::Dopri5;
    for o in [Options::rk4(0.2, 1e-4, 1e3), adaptive] {
        let moving = simulate(&problem, &o).unwrap();
        assert_eq!(moving.body_modes, 0);
        assert!(moving.body_x.iter().all(|&y| y == 0.0));
        let mut chain = problem.clone();
        chain.body = None;
        let fixed = simulate(&chain, &o).unwrap();
        let scale = fixed.x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let worst = moving
            .x
            .iter()
            .zip(&fixed.x)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            scale > 1e-5 && worst <= 1e-9 * scale,
            "{worst:e} of {scale:e}"
        );
    }
}
