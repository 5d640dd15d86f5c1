//! The run's guards and outputs: caller-provided buffers (x only, v only, both) equal the
//! Vec-returning run; absurd runs are refused before they start (step cap, memory); dopri5
//! stops at max_steps; a raised token stops simulate and the wipe integrator quickly.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use std::time::{Duration, Instant};

use wiperrs_core::{
    output_layout, simulate, simulate_into, ArcForces, Cancel, EnergyOutput, Error, FrictionLaw,
    LipParams, Method, NormalForce, Options, Output, Problem, Schedule, WipeIntegrator, WipeMotion,
    WipeOptions, WipeProblem, WipeState, DEFAULT_MAX_STEPS,
};

fn reference_problem(n: usize) -> Problem {
    let length = 0.65;
    let ds = length / (n - 1) as f64;
    let kc = 10.0 * 1e4 * ds * ds;
    Problem {
        lip: LipParams {
            mass: 0.15,
            stiffness: 1e4,
            damping: 1.55,
            coupling_stiffness: kc,
            coupling_damping: kc * 1.55e-4,
        },
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: (0..n).map(|i| 0.1 + i as f64 * ds).collect(),
        normal_force: NormalForce::Constant(vec![15.0 / n as f64; n]),
        omega: Schedule::Constant(1.0),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    }
}

#[test]
fn caller_buffers_get_exactly_what_simulate_returns() {
    let p = reference_problem(23);
    for method in [Method::Rk4, Method::Dopri5] {
        let mut o = Options::rk4(0.02, 1e-5, 1e4);
        o.method = method;
        o.energy = true;
        o.record = Some(vec![22, 0, 7]);
        let tr = simulate(&p, &o).unwrap();
        let layout = output_layout(&p, &o).unwrap();
        assert_eq!(layout.samples, tr.t.len());
        assert_eq!(layout.record, vec![22, 0, 7]);
        let cells = layout.samples * layout.record.len();
        // Garbage in the buffers: every entry must be overwritten.
        let (mut t, mut x, mut v) = (
            vec![f64::NAN; layout.samples],
            vec![7.0; cells],
            vec![-3.0; cells],
        );
        let mut e = [
            vec![1.0; layout.samples],
            vec![2.0; layout.samples],
            vec![3.0; layout.samples],
        ];
        let [ew, ed, es] = &mut e;
        let stats = simulate_into(
            &p,
            &o,
            Output {
                t: Some(&mut t),
                x: Some(&mut x),
                v: Some(&mut v),
                energy: Some(EnergyOutput {
                    friction_work: ew,
                    dissipated: ed,
                    stored: es,
                }),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            (t.as_slice(), x.as_slice(), v.as_slice()),
            (&tr.t[..], &tr.x[..], &tr.v[..])
        );
        let energy = tr.energy.as_ref().unwrap();
        assert_eq!(e[0], energy.friction_work);
        assert_eq!(e[2], energy.stored);
        assert_eq!(
            (stats.steps, stats.rejected, stats.samples),
            (tr.steps, tr.rejected, tr.t.len())
        );
        // x only, v only.
        let mut xo = vec![0.0; cells];
        simulate_into(
            &p,
            &o,
            Output {
                x: Some(&mut xo),
                ..Output::default()
            },
        )
        .unwrap();
        assert_eq!(xo, tr.x);
        let mut vo = vec![0.0; cells];
        simulate_into(
            &p,
            &o,
            Output {
                v: Some(&mut vo),
                ..Output::default()
            },
        )
        .unwrap();
        assert_eq!(vo, tr.v);
    }
}

#[test]
fn wrong_buffer_lengths_are_named() {
    let p = reference_problem(10);
    let o = Options::rk4(0.01, 1e-5, 1e3);
    let mut x = vec![0.0; 11 * 10 - 1];
    let err = simulate_into(
        &p,
        &o,
        Output {
            x: Some(&mut x),
            ..Output::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        err,
        Error::LengthMismatch {
            name: "x output",
            got: 109,
            expected: 110
        }
    );
    let (mut a, mut b, mut c) = (vec![0.0; 11], vec![0.0; 11], vec![0.0; 11]);
    let energy = EnergyOutput {
        friction_work: &mut a,
        dissipated: &mut b,
        stored: &mut c,
    };
    let err = simulate_into(
        &p,
        &o,
        Output {
            energy: Some(energy),
            ..Output::default()
        },
    );
    assert!(err.unwrap_err().to_string().contains("options.energy"));
}

#[test]
fn absurd_runs_are_refused_before_they_start() {
    let p = reference_problem(308);
    // 1e10 steps: refused by the step cap, at once.
    let t0 = Instant::now();
    let err = simulate(&p, &Options::rk4(1e6, 1e-4, 2000.0)).unwrap_err();
    assert!(t0.elapsed() < Duration::from_secs(1));
    match &err {
        Error::TooManySteps {
            steps, max_steps, ..
        } => {
            assert_eq!(*max_steps, DEFAULT_MAX_STEPS);
            assert!((steps - 1e10).abs() < 1e3, "{steps}");
        }
        other => panic!("expected TooManySteps, got {other:?}"),
    }
    assert!(err.to_string().contains("raise max_steps"), "{err}");
    // With the cap raised, the samples (2e9 x 308 x 8 bytes x 2 = 9.9 TB) cannot be held.
    let mut o = Options::rk4(1e6, 1e-4, 2000.0);
    o.max_steps = 1 << 40;
    match simulate(&p, &o).unwrap_err() {
        Error::TooLarge {
            bytes, limit, hint, ..
        } => {
            assert!(bytes > 9e12 && bytes > limit, "{bytes} {limit}");
            assert!(hint.contains("record fewer nodes"));
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
    // A cap beyond 2^53 is not a valid option.
    o.max_steps = u64::MAX;
    assert!(simulate(&p, &o)
        .unwrap_err()
        .to_string()
        .starts_with("max_steps"));
    // dopri5 with the same absurd output: refused by the memory check, not after a long run.
    let mut d = Options::rk4(1e6, 1e-4, 2000.0);
    d.method = Method::Dopri5;
    assert!(matches!(
        simulate(&p, &d).unwrap_err(),
        Error::TooLarge { .. }
    ));
}

#[test]
fn a_run_of_exactly_max_steps_runs() {
    let p = reference_problem(10);
    let mut o = Options::rk4(0.01, 1e-4, 1e3);
    o.max_steps = 100;
    assert_eq!(simulate(&p, &o).unwrap().steps, 100);
    o.max_steps = 99;
    assert!(matches!(
        simulate(&p, &o).unwrap_err(),
        Error::TooManySteps { .. }
    ));
}

#[test]
fn dopri5_stops_at_max_steps_with_the_time_reached() {
    let p = reference_problem(50);
    let mut o = Options::rk4(0.05, 1e-4, 1e3);
    o.method = Method::Dopri5;
    o.rtol = 1e-8;
    o.max_steps = 200;
    match simulate(&p, &o).unwrap_err() {
        Error::StepLimit {
            t,
            t_end,
            steps,
            max_steps,
            ..
        } => {
            assert_eq!((steps, max_steps), (200, 200));
            assert!(t > 0.0 && t < t_end, "{t} of {t_end}");
        }
        other => panic!("expected StepLimit, got {other:?}"),
    }
    o.max_steps = DEFAULT_MAX_STEPS;
    let tr = simulate(&p, &o).unwrap();
    assert!(tr.steps + tr.rejected > 200);
}

/// Raise `cancel` after `delay` from another thread; returns when it was raised.
fn raise_after(cancel: &Cancel, delay: Duration) -> std::thread::JoinHandle<Instant> {
    let c = cancel.clone();
    std::thread::spawn(move || {
        std::thread::sleep(delay);
        c.raise();
        Instant::now()
    })
}

#[test]
fn a_raised_token_stops_simulate_quickly() {
    let p = reference_problem(308);
    for method in [Method::Rk4, Method::Dopri5] {
        let cancel = Cancel::new();
        // About 25 s of RK4 (or more of dopri5) if it were not stopped.
        let mut o = Options::rk4(1000.0, 1e-4, 1.0);
        o.method = method;
        o.cancel = Some(cancel.clone());
        let raiser = raise_after(&cancel, Duration::from_millis(150));
        let err = simulate(&p, &o).unwrap_err();
        let lag = Instant::now().duration_since(raiser.join().unwrap());
        match err {
            Error::Cancelled { done, total, .. } => assert!(done > 0 && done < total),
            other => panic!("{method:?}: expected Cancelled, got {other:?}"),
        }
        assert!(
            lag < Duration::from_millis(100),
            "{method:?}: {lag:?} after the raise"
        );
    }
}

#[test]
fn a_raised_token_stops_the_wipe_integrator_and_keeps_the_state() {
    let n = 308;
    let ds = 0.65 / (n - 1) as f64;
    let kc = 10.0 * 1e4 * ds * ds;
    let problem = WipeProblem {
        lip: reference_problem(n).lip,
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: (0..n).map(|i| 0.1 + i as f64 * ds).collect(),
        motion: WipeMotion::Sinusoidal {
            start: 0.0,
            arc: 1.6,
            period: 1.0,
        },
        forces: ArcForces {
            angles: vec![0.0, 1.6],
            forces: vec![15.0 / n as f64; 2 * n],
        },
        body: None,
    };
    assert!(kc > 0.0);
    let w = WipeIntegrator::new(
        problem,
        &WipeOptions {
            dt: 1e-4,
            sample_rate: 100.0,
            record: Some(vec![0]),
            isa: None,
        },
    )
    .unwrap();
    let mut state = WipeState::at_rest(n);
    let cancel = Cancel::new();
    let raiser = raise_after(&cancel, Duration::from_millis(150));
    // 1000 s of wipe: minutes if it were not stopped.
    let err = w
        .advance_with(&mut state, 100_000, Some(&cancel))
        .unwrap_err();
    let lag = Instant::now().duration_since(raiser.join().unwrap());
    assert!(matches!(err, Error::Cancelled { .. }), "{err:?}");
    assert!(lag < Duration::from_millis(100), "{lag:?}");
    assert_eq!(state, WipeState::at_rest(n));
    // Not raised: runs as advance does.
    let mut a = WipeState::at_rest(n);
    let mut b = WipeState::at_rest(n);
    let ca = w.advance(&mut a, 3).unwrap();
    let cb = w.advance_with(&mut b, 3, Some(&Cancel::new())).unwrap();
    assert_eq!((ca, a), (cb, b));
}
