//! Batched designs: bit-identical to one at a time whatever the thread count; a failing
//! design fails alone; metrics computed in the core match NumPy's; a raised token stops a
//! batch.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use wiperrs_core::{
    run_design, run_design_with, run_designs, run_designs_with, simulate, BladeSpec, Body,
    BodyParams, Cancel, DesignMetrics, DesignPoint, Error, FrictionLaw, LipParams, NormalForce,
    Options, Problem, Schedule, ScreenKind, SweepOptions,
};

fn design(curvature: f64, load: f64) -> DesignPoint {
    let n = 41;
    let blade = BladeSpec {
        length: 0.65,
        n_nodes: n,
        ei: 0.3,
        connector_length: 0.06,
        connector_stiffness_factor: 20.0,
        foundation_stiffness: 6000.0,
        ei_profile: None,
    };
    let ds = blade.spacing();
    let precurvature = (0..n)
        .map(|i| {
            let s = i as f64 * ds;
            let r = s.min(0.65 - s);
            0.9 + 23.0 * r * r / 2.0 / 0.3
        })
        .collect();
    let mut options = Options::rk4(0.05, 1e-4, 2000.0);
    options.record = Some(vec![0, n / 2, n - 1]);
    DesignPoint {
        blade,
        precurvature,
        screen_kind: ScreenKind::Curvature,
        screen: vec![curvature; n],
        load,
        attachment: 0.5,
        heel_radius: 0.1,
        lip: LipParams {
            mass: 0.15,
            stiffness: 1e4,
            damping: 2.0,
            coupling_stiffness: 0.05,
            coupling_damping: 0.0,
        },
        friction: FrictionLaw::makkar_reference(),
        omega: Schedule::Constant(1.0),
        options,
        body: None,
    }
}

#[test]
fn batch_equals_one_at_a_time_for_any_thread_count() {
    let designs: Vec<DesignPoint> = (0..9)
        .map(|k| design(0.2 + 0.1 * k as f64, 10.0 + k as f64))
        .collect();
    let alone: Vec<_> = designs.iter().map(|d| run_design(d).unwrap()).collect();
    for threads in [Some(1), Some(2), Some(3), None] {
        let batch = run_designs(&designs, threads).unwrap();
        for (a, b) in alone.iter().zip(&batch) {
            let b = b.as_ref().unwrap();
            assert_eq!(a.contact.force, b.contact.force);
            assert_eq!(
                a.trajectory.as_ref().unwrap().x,
                b.trajectory.as_ref().unwrap().x
            );
        }
    }
    let total: f64 = alone[0].contact.force.iter().sum();
    assert!((total - 10.0).abs() < 1e-8);
    assert_eq!(
        alone[0].trajectory.as_ref().unwrap().record,
        vec![0, 20, 40]
    );
}

#[test]
fn a_bad_design_fails_alone_with_its_reason() {
    let mut designs = vec![design(0.5, 15.0), design(0.5, -1.0), design(0.5, 15.0)];
    // A step far beyond the stability limit.
    designs[2].options.dt = 5e-3;
    designs[2].options.sample_rate = 200.0;
    let out = run_designs(&designs, Some(2)).unwrap();
    assert!(out[0].is_ok());
    let e1 = out[1].as_ref().unwrap_err().to_string();
    assert!(e1.contains("load"), "{e1}");
    let e2 = out[2].as_ref().unwrap_err().to_string();
    assert!(e2.contains("dt"), "{e2}");
}

/// A fixture trajectory: (sample rate, t, heel, centre, tip).
fn read_fixture(name: &str) -> (f64, Vec<f64>, [Vec<f64>; 3]) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sweep_metrics");
    let text = std::fs::read_to_string(format!("{dir}/{name}.txt")).unwrap();
    let rate: f64 = text
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .last()
        .unwrap()
        .parse()
        .unwrap();
    let mut t = Vec::new();
    let mut x: [Vec<f64>; 3] = Default::default();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|a| a.parse().unwrap())
            .collect();
        t.push(v[0]);
        for k in 0..3 {
            x[k].push(v[k + 1]);
        }
    }
    (rate, t, x)
}

fn read_reference(name: &str) -> std::collections::HashMap<String, f64> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/sweep_metrics");
    std::fs::read_to_string(format!("{dir}/{name}.reference.txt"))
        .unwrap()
        .lines()
        .map(|l| {
            let (k, v) = l.split_once(' ').unwrap();
            (k.to_string(), v.trim().parse::<f64>().unwrap())
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-9 * b.abs()
}

/// The core's metrics against wiperrs.analysis (NumPy/SciPy) on stored trajectories: the
/// reference values come from tests/data/sweep_metrics/reference.py.
#[test]
fn metrics_match_numpy_on_stored_trajectories() {
    for name in ["damped", "stick_slip", "short", "decay"] {
        let (rate, t, x) = read_fixture(name);
        let r = read_reference(name);
        let m = DesignMetrics::compute([0, 1, 2], &t, [&x[0], &x[1], &x[2]], rate).unwrap();
        let got = [
            ("dominant_frequency", m.dominant_frequency),
            ("settling_time", m.settling_time),
            ("heel_p2p", m.p2p[0]),
            ("centre_p2p", m.p2p[1]),
            ("tip_p2p", m.p2p[2]),
            ("heel_rms", m.rms[0]),
            ("centre_rms", m.rms[1]),
            ("tip_rms", m.rms[2]),
        ];
        for (key, value) in got {
            let want = r[key];
            assert!(
                close(value, want),
                "{name} {key}: {value:?} vs NumPy {want:?}"
            );
        }
    }
    // The decaying case settles; the simulated ones keep oscillating (NaN).
    assert!(read_reference("decay")["settling_time"].is_finite());
}

#[test]
fn metrics_in_the_core_equal_metrics_of_the_kept_trajectory() {
    let designs: Vec<DesignPoint> = (0..4).map(|k| design(0.3 + 0.2 * k as f64, 15.0)).collect();
    let with = SweepOptions {
        metrics: true,
        ..SweepOptions::default()
    };
    let only = SweepOptions {
        metrics: true,
        keep_trajectory: false,
        cancel: None,
    };
    let kept = run_designs_with(&designs, Some(2), &with).unwrap();
    let lean = run_designs_with(&designs, Some(2), &only).unwrap();
    for (d, (a, b)) in designs.iter().zip(kept.iter().zip(&lean)) {
        let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
        let tr = a.trajectory.as_ref().unwrap();
        assert!(b.trajectory.is_none());
        let col = |c: usize| -> Vec<f64> { tr.x.iter().skip(c).step_by(3).copied().collect() };
        let (h, c, t) = (col(0), col(1), col(2));
        let m = DesignMetrics::compute([0, 20, 40], &tr.t, [&h, &c, &t], d.options.sample_rate)
            .unwrap();
        // Debug text: equal to the bit, NaN (a heel that has not settled) included.
        let text = |o: &Option<DesignMetrics>| format!("{o:?}");
        assert_eq!(text(&a.metrics), text(&Some(m)));
        assert_eq!(text(&b.metrics), text(&Some(m)));
        assert_eq!(m.nodes, DesignMetrics::nodes_of(41));
        assert!(m.p2p.iter().all(|&p| p > 0.0));
    }
    // A design recording other nodes gets its own record back; the metrics are the same.
    let mut other = designs[0].clone();
    other.options.record = Some(vec![5, 7]);
    let o = run_design_with(&other, &with).unwrap();
    let tr = o.trajectory.unwrap();
    assert_eq!(tr.record, vec![5, 7]);
    assert_eq!(tr.x.len(), tr.t.len() * 2);
    assert_eq!(
        format!("{:?}", o.metrics),
        format!("{:?}", kept[0].as_ref().unwrap().metrics)
    );
}

#[test]
fn a_raised_token_stops_a_batch_quickly() {
    // 40 designs of 20 s at 41 nodes, about 0.1 s of work each.
    let designs: Vec<DesignPoint> = (0..40)
        .map(|k| {
            let mut d = design(0.5, 15.0 + 0.1 * k as f64);
            d.options.t_end = 20.0;
            d.options.record = Some(vec![0]);
            d.options.sample_rate = 100.0;
            d
        })
        .collect();
    let cancel = Cancel::new();
    let opts = SweepOptions {
        metrics: false,
        keep_trajectory: false,
        cancel: Some(cancel.clone()),
    };
    let raiser = {
        let c = cancel.clone();
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(100));
            c.raise();
            std::time::Instant::now()
        })
    };
    let out = run_designs_with(&designs, Some(2), &opts);
    let returned = std::time::Instant::now();
    let raised = raiser.join().unwrap();
    let lag = returned.duration_since(raised).as_secs_f64();
    match out {
        Err(Error::Cancelled { done, total, .. }) => {
            assert_eq!(total, 40);
            assert!(done < 40);
        }
        other => panic!("expected Cancelled, got {other:?}"),
    }
    assert!(lag < 0.1, "returned {lag} s after the token was raised");
}

/// The design with a light lip tip on a body held over the connector (the two-layer blade).
fn design_with_body(curvature: f64, load: f64) -> DesignPoint {
    let mut d = design(curvature, load);
    d.lip = LipParams {
        mass: 2.6e-3,
        stiffness: 1e4,
        damping: 0.5,
        coupling_stiffness: 0.34,
        coupling_damping: 1.7e-5,
    };
    d.body = Some(Body {
        params: BodyParams {
            mass: 0.14,
            bending_stiffness: 19.0,
            damping: 3.0,
            support_stiffness: 5000.0,
            support_damping: 3.0,
            arm_mass: 0.05,
        },
        support: (0.295, 0.355),
        mode_cutoff: 2000.0,
    });
    d.options = Options::rk4(0.02, 2.5e-6, 4000.0);
    d.options.record = Some(vec![0, 20, 40]);
    d
}

#[test]
fn designs_with_a_body_run_the_two_layer_blade_bit_identically_in_any_batch() {
    let designs: Vec<DesignPoint> = (0..4)
        .map(|k| design_with_body(0.2 + 0.1 * k as f64, 10.0 + k as f64))
        .collect();
    // One design against `simulate` of the same two-layer problem built by hand.
    let d = &designs[1];
    let alone = run_design(d).unwrap();
    let n = d.blade.n_nodes;
    let ds = d.blade.spacing();
    let problem = Problem {
        lip: d.lip,
        node_length: ds,
        friction: d.friction,
        radius: (0..n).map(|i| d.heel_radius + i as f64 * ds).collect(),
        normal_force: NormalForce::Constant(alone.contact.force.clone()),
        omega: d.omega.clone(),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: d.body,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    };
    let direct = simulate(&problem, &d.options).unwrap();
    let tr = alone.trajectory.as_ref().unwrap();
    assert!(tr.body_modes > 0);
    assert_eq!((&tr.x, &tr.body_x), (&direct.x, &direct.body_x));
    assert!(tr.body_x.iter().any(|&y| y.abs() > 1e-8), "the body moves");
    // Metrics with a record that lacks the centre: the kept columns stay the design's own,
    // the body's as well as the lip's.
    let mut lacking = d.clone();
    lacking.options.record = Some(vec![0, 40]);
    let both = SweepOptions {
        metrics: true,
        keep_trajectory: true,
        cancel: None,
    };
    let cut = run_design_with(&lacking, &both).unwrap();
    let ct = cut.trajectory.as_ref().unwrap();
    let column = |a: &[f64], cols: usize, c: usize| -> Vec<f64> {
        a.iter().skip(c).step_by(cols).copied().collect()
    };
    assert_eq!(ct.record, vec![0, 40]);
    assert_eq!(column(&ct.body_x, 2, 1), column(&tr.body_x, 3, 2));
    assert_eq!(column(&ct.x, 2, 0), column(&tr.x, 3, 0));
    // Any thread count, the same bits.
    let one: Vec<_> = designs.iter().map(|d| run_design(d).unwrap()).collect();
    for threads in [Some(1), Some(3)] {
        for (a, b) in one.iter().zip(run_designs(&designs, threads).unwrap()) {
            let (a, b) = (
                a.trajectory.as_ref().unwrap(),
                b.unwrap().trajectory.unwrap(),
            );
            assert_eq!((&a.x, &a.body_x), (&b.x, &b.body_x));
        }
    }
}
