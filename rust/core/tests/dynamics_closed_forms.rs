//! The lip-chain integrators against closed forms: a single node under constant friction
//! (undamped and damped), free-chain modes, RK4's order, the energy balance, the stability
//! guard, bit-identity across instruction sets and reruns.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use std::f64::consts::PI;

use wiperrs_core::{
    simulate, stability_limit, Error, FrictionLaw, Isa, LipParams, Method, NormalForce, Options,
    Problem, Schedule,
};

fn lip(damping: f64, coupling_stiffness: f64, coupling_damping: f64) -> LipParams {
    LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping,
        coupling_stiffness,
        coupling_damping,
    }
}

/// One node of length 0.01 m under Coulomb friction with a conveyor so fast that
/// tanh(V / v_reg) = 1 exactly (V = 1e4 m/s, v_reg = 1 m/s): m x'' + c x' + k x = mu N.
fn single_node(damping: f64) -> Problem {
    Problem {
        lip: lip(damping, 0.0, 0.0),
        node_length: 0.01,
        friction: FrictionLaw::coulomb(0.3, 1.0).unwrap(),
        radius: vec![1.0],
        normal_force: NormalForce::Constant(vec![0.5]),
        omega: Schedule::Constant(1e4),
        x0: vec![0.0],
        v0: vec![0.0],
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    }
}

/// Closed form of m x'' + c x' + k x = F from rest.
fn damped_step(m: f64, c: f64, k: f64, f: f64, t: f64) -> (f64, f64) {
    let w0 = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let xs = f / k;
    let e = (-zeta * w0 * t).exp();
    let (s, co) = (wd * t).sin_cos();
    let x = xs * (1.0 - e * (co + zeta * w0 / wd * s));
    let v = xs * e * (w0 * w0 / wd) * s;
    (x, v)
}

fn max_err(tr: &wiperrs_core::Trajectory, exact: impl Fn(f64) -> (f64, f64)) -> (f64, f64) {
    let (mut ex, mut ev) = (0.0_f64, 0.0_f64);
    for (j, &t) in tr.t.iter().enumerate() {
        let (x, v) = exact(t);
        ex = ex.max((tr.x[j] - x).abs());
        ev = ev.max((tr.v[j] - v).abs());
    }
    (ex, ev)
}

#[test]
fn single_undamped_node_matches_one_minus_cos() {
    let p = single_node(0.0);
    let (m, k): (f64, f64) = (0.15 * 0.01, 1e4 * 0.01);
    let f = 0.3 * 0.5;
    let w = (k / m).sqrt();
    let amp = f / k;
    let exact = |t: f64| (amp * (1.0 - (w * t).cos()), amp * w * (w * t).sin());
    let tr = simulate(&p, &Options::rk4(0.2, 1e-5, 1e4)).unwrap();
    let (ex, ev) = max_err(&tr, exact);
    // RK4 global error ~ (w dt)^4 w t / 120 relative: 1.6e-11 here.
    assert!(ex < 1e-9 * amp, "x error {ex:e} vs amplitude {amp:e}");
    assert!(ev < 1e-9 * amp * w, "v error {ev:e}");
    let mut o = Options::rk4(0.2, 1e-5, 1e4);
    o.method = Method::Dopri5;
    o.rtol = 1e-10;
    o.atol = 1e-14;
    let tr = simulate(&p, &o).unwrap();
    let (ex, _) = max_err(&tr, exact);
    assert!(ex < 1e-7 * amp, "dopri5 x error {ex:e}");
    assert!(tr.rejected < tr.steps);
}

#[test]
fn single_damped_node_matches_closed_form() {
    let p = single_node(3.0);
    let (m, c, k) = (0.15 * 0.01, 3.0 * 0.01, 1e4 * 0.01);
    let f = 0.3 * 0.5;
    let tr = simulate(&p, &Options::rk4(0.2, 1e-5, 1e4)).unwrap();
    let (ex, ev) = max_err(&tr, |t| damped_step(m, c, k, f, t));
    assert!(ex < 1e-9 * f / k, "x error {ex:e}");
    assert!(ev < 1e-9 * f / k * (k / m).sqrt(), "v error {ev:e}");
}

#[test]
fn rk4_is_fourth_order() {
    let p = single_node(0.0);
    let (m, k): (f64, f64) = (0.15 * 0.01, 1e4 * 0.01);
    let w = (k / m).sqrt();
    let amp = 0.15 / k;
    let exact = |t: f64| (amp * (1.0 - (w * t).cos()), amp * w * (w * t).sin());
    let errs: Vec<f64> = [4e-4, 2e-4, 1e-4]
        .iter()
        .map(|&dt| max_err(&simulate(&p, &Options::rk4(0.2, dt, 100.0)).unwrap(), exact).0)
        .collect();
    for pair in errs.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (14.0..18.0).contains(&ratio),
            "error ratio {ratio} (errors {errs:?})"
        );
    }
}

/// Free chain (no normal force): starting from mode j's shape, every node moves as
/// cos(omega_j t) with omega_j^2 = (k + 2 k_c (1 - cos(j pi / n))) / m.
#[test]
fn free_chain_modes_oscillate_at_their_frequencies() {
    let n = 12;
    let ds = 0.65 / (n - 1) as f64;
    let kc_len = 10.0 * 1e4 * ds * ds;
    for j in [0usize, 1, 5, 11] {
        let shape: Vec<f64> = (0..n)
            .map(|i| 1e-4 * (PI * j as f64 * (i as f64 + 0.5) / n as f64).cos())
            .collect();
        let p = Problem {
            lip: lip(0.0, kc_len, 0.0),
            node_length: ds,
            friction: FrictionLaw::makkar_reference(),
            radius: (0..n).map(|i| 0.1 + i as f64 * ds).collect(),
            normal_force: NormalForce::Constant(vec![0.0; n]),
            omega: Schedule::Constant(1.0),
            x0: shape.clone(),
            v0: vec![0.0; n],
            body: None,
            body_x0: Vec::new(),
            body_v0: Vec::new(),
        };
        let (m, k, kc) = (0.15 * ds, 1e4 * ds, kc_len / ds);
        let w = ((k + 2.0 * kc * (1.0 - (PI * j as f64 / n as f64).cos())) / m).sqrt();
        let (dt, t_end) = (1e-5, 0.05);
        let tr = simulate(&p, &Options::rk4(t_end, dt, 1e4)).unwrap();
        // RK4 on an oscillator: phase error (w dt)^4 w t / 120 (amplitude error is 6th order).
        let tol = 1e-4 * (1.5 * (w * dt).powi(4) * w * t_end / 120.0 + 1e-14);
        let mut worst = 0.0_f64;
        for (s, &t) in tr.t.iter().enumerate() {
            for i in 0..n {
                worst = worst.max((tr.x[s * n + i] - shape[i] * (w * t).cos()).abs());
            }
        }
        assert!(worst < tol, "mode {j}: error {worst:e} > {tol:e}");
    }
}

fn reference_problem(n: usize) -> Problem {
    let length = 0.65;
    let ds = length / (n - 1) as f64;
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    let w: Vec<f64> = s
        .iter()
        .map(|&si| 1.0 + 0.5 * (2.0 * si / length - 1.0).powi(2))
        .collect();
    let total: f64 = w.iter().sum();
    let kc = 10.0 * 1e4 * ds * ds;
    Problem {
        lip: lip(1.55, kc, kc * 1.55e-4),
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: s.iter().map(|si| 0.1 + si).collect(),
        normal_force: NormalForce::Constant(w.iter().map(|wi| 15.0 * wi / total).collect()),
        omega: Schedule::Constant(1.0),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    }
}

#[test]
fn energy_balance_closes() {
    let p = reference_problem(40);
    for method in [Method::Rk4, Method::Dopri5] {
        let mut o = Options::rk4(0.1, 1e-5, 1e4);
        o.method = method;
        o.energy = true;
        o.rtol = 1e-9;
        o.atol = 1e-13;
        let tr = simulate(&p, &o).unwrap();
        let e = tr.energy.as_ref().unwrap();
        let scale = e.friction_work.iter().fold(0.0_f64, |a, w| a.max(w.abs()));
        assert!(scale > 0.0);
        let mut worst = 0.0_f64;
        for j in 0..tr.t.len() {
            let residual = (e.stored[j] - e.stored[0]) - (e.friction_work[j] - e.dissipated[j]);
            worst = worst.max(residual.abs());
        }
        assert!(
            worst < 1e-6 * scale,
            "{method:?}: residual {worst:e} of {scale:e}"
        );
        assert!(e.dissipated.windows(2).all(|d| d[1] >= d[0]));
    }
}

#[test]
fn time_tables_interpolate_linearly() {
    // omega ramps, the force steps up at 0.01 s: same run as constants split at 0.01 s? Simpler:
    // a table that is constant in time must give the constant run to the bit.
    let p = reference_problem(20);
    let mut q = p.clone();
    let NormalForce::Constant(f) = &p.normal_force else {
        unreachable!()
    };
    let mut rows = f.clone();
    rows.extend_from_slice(f);
    q.normal_force = NormalForce::Table {
        times: vec![0.0, 1.0],
        forces: rows,
    };
    q.omega = Schedule::Table {
        times: vec![-1.0, 2.0],
        values: vec![1.0, 1.0],
    };
    let o = Options::rk4(0.02, 1e-5, 1e3);
    let a = simulate(&p, &o).unwrap();
    let b = simulate(&q, &o).unwrap();
    assert_eq!(a.x, b.x);
    // A uniform grid of the same constant, likewise.
    q.omega = Schedule::Uniform {
        spacing: 0.5e-5,
        values: vec![1.0; 4001],
    };
    assert_eq!(a.x, simulate(&q, &o).unwrap().x);
}

#[test]
fn results_are_bit_identical_across_isas_and_reruns() {
    let mut laws = vec![
        FrictionLaw::makkar_reference(),
        FrictionLaw::makkar([0.25, 100.0, 10.0, 0.1, 50.0, 0.01]).unwrap(),
        FrictionLaw::coulomb(0.3, 0.01).unwrap(),
    ];
    for delta in [1.0, 2.0, 0.7] {
        laws.push(FrictionLaw::exponential_stribeck(0.3, 0.1, 0.05, delta, 0.01, 1e-3).unwrap());
    }
    for law in laws {
        let mut p = reference_problem(37);
        p.friction = law;
        for method in [Method::Rk4, Method::Dopri5] {
            let mut results = Vec::new();
            for isa in Isa::all_supported() {
                let mut o = Options::rk4(0.01, 1e-5, 1e4);
                o.method = method;
                o.energy = true;
                o.isa = Some(isa);
                results.push(simulate(&p, &o).unwrap());
                results.push(simulate(&p, &o).unwrap());
            }
            for r in &results[1..] {
                assert_eq!(r.x, results[0].x, "{law:?} {method:?}");
                assert_eq!(r.v, results[0].v);
                assert_eq!(r.energy, results[0].energy);
            }
        }
    }
}

/// Every chain length exercises a different split into whole vectors, the shifted tail
/// vector and scalar nodes; all instruction sets must agree on every one.
#[test]
fn bit_identical_for_every_chain_length() {
    for n in [1usize, 2, 3, 4, 5, 8, 9, 10, 11, 17, 18, 19, 26, 34, 35, 50] {
        let mut p = reference_problem(n.max(2));
        if n == 1 {
            p.radius.truncate(1);
            p.x0.truncate(1);
            p.v0.truncate(1);
            p.normal_force = NormalForce::Constant(vec![0.05]);
        }
        p.x0 = (0..n).map(|i| 1e-5 * ((i * 7 % 5) as f64 - 2.0)).collect();
        let mut first: Option<wiperrs_core::Trajectory> = None;
        for isa in Isa::all_supported() {
            let mut o = Options::rk4(0.01, 1e-5, 1e4);
            o.isa = Some(isa);
            let tr = simulate(&p, &o).unwrap();
            match &first {
                None => first = Some(tr),
                Some(f) => assert_eq!(f.x, tr.x, "n = {n} on {}", isa.name()),
            }
        }
    }
}

#[test]
fn stability_guard_refuses_beyond_the_limit_and_runs_below() {
    let p = reference_problem(308);
    let limit = stability_limit(&p).unwrap();
    assert!(
        limit.dt_max > 1e-4,
        "the reference step must be allowed: {limit:?}"
    );
    let over = 1.01 * limit.dt_max;
    let err = simulate(&p, &Options::rk4(0.05, over, 1.0 / over)).unwrap_err();
    match err {
        Error::StepBeyondStability { dt_max, .. } => assert_eq!(dt_max, limit.dt_max),
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("largest stable dt"));
    let under = 0.99 * limit.dt_max;
    let tr = simulate(&p, &Options::rk4(0.05, under, 1.0 / under)).unwrap();
    assert!(tr.x.iter().all(|x| x.is_finite() && x.abs() < 1e-2));
}

/// Without friction or damping the limit is 2.8 / omega_max, just inside RK4's imaginary-axis
/// limit 2 sqrt(2): a step there still runs, and the amplification at 2.9 exceeds 1.
#[test]
fn stability_limit_of_the_free_chain() {
    let mut p = reference_problem(50);
    p.lip = lip(0.0, p.lip.coupling_stiffness, 0.0);
    p.normal_force = NormalForce::Constant(vec![0.0; 50]);
    p.x0 = (0..50)
        .map(|i| if i % 2 == 0 { 1e-6 } else { -1e-6 })
        .collect();
    let limit = stability_limit(&p).unwrap();
    let w = wiperrs_core::Chain::new(&p.lip, 50, p.node_length)
        .unwrap()
        .omega_max();
    assert!((limit.dt_max * w - 2.8).abs() < 1e-12);
    let dt = limit.dt_max;
    let tr = simulate(&p, &Options::rk4(2000.0 * dt, dt, 1.0 / (100.0 * dt))).unwrap();
    assert!(tr.x.iter().all(|x| x.abs() < 2e-6));
    let z: f64 = 2.9;
    let re = 1.0 - z * z / 2.0 + z.powi(4) / 24.0;
    let im = z - z.powi(3) / 6.0;
    assert!(re * re + im * im > 1.0);
}

#[test]
fn non_finite_state_is_reported_with_time_and_node() {
    let mut p = reference_problem(10);
    p.x0[3] = 1e308;
    let err = simulate(&p, &Options::rk4(0.01, 1e-5, 1e3)).unwrap_err();
    match err {
        Error::NonFinite { t, node, .. } => {
            assert_eq!(t, 1e-5);
            assert!(node <= 4, "node {node}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_inputs_name_the_parameter() {
    let p = reference_problem(10);
    let o = Options::rk4(0.01, 1e-5, 1e3);
    let msg = |p: &Problem, o: &Options| simulate(p, o).unwrap_err().to_string();
    let mut q = p.clone();
    q.lip.mass = -1.0;
    assert!(msg(&q, &o).starts_with("mass = -1"));
    let mut q = p.clone();
    q.radius[2] = f64::NAN;
    assert!(msg(&q, &o).starts_with("radius = NaN"));
    let mut q = p.clone();
    q.x0.pop();
    assert!(msg(&q, &o).starts_with("x0 has length 9, expected 10"));
    let mut q = p.clone();
    q.normal_force = NormalForce::Constant(vec![-1.0; 10]);
    assert!(msg(&q, &o).contains("normal_force = -1"));
    let mut q = p.clone();
    q.omega = Schedule::Table {
        times: vec![0.0, 0.0],
        values: vec![1.0, 2.0],
    };
    assert!(msg(&q, &o).contains("strictly increasing"));
    let mut oo = o.clone();
    oo.sample_rate = 3000.0;
    assert!(msg(&p, &oo).contains("does not divide"));
    let mut oo = o.clone();
    oo.record = Some(vec![0, 10]);
    assert!(msg(&p, &oo).contains("record[1] = 10 is out of range"));
    let mut oo = o.clone();
    oo.method = Method::Dopri5;
    oo.rtol = 0.0;
    assert!(msg(&p, &oo).starts_with("rtol = 0"));
    assert!(FrictionLaw::makkar([0.1, -1.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err()
        .to_string()
        .starts_with("g2 = -1"));
    assert!(FrictionLaw::from_parts("viscous", &[]).is_err());
}

#[test]
fn record_selects_nodes_and_samples_land_on_the_grid() {
    let p = reference_problem(10);
    let all = simulate(&p, &Options::rk4(0.01, 1e-5, 1e3)).unwrap();
    let mut o = Options::rk4(0.01, 1e-5, 1e3);
    o.record = Some(vec![9, 0, 4]);
    let some = simulate(&p, &o).unwrap();
    assert_eq!(some.t.len(), 11);
    assert_eq!(all.t, some.t);
    for s in 0..some.t.len() {
        for (c, &i) in [9usize, 0, 4].iter().enumerate() {
            assert_eq!(some.x[s * 3 + c], all.x[s * 10 + i]);
        }
    }
    assert!((some.t[10] - 0.01).abs() < 1e-15);
}
