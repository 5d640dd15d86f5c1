//! The wipe integrator with a body (the blade in motion): against the general two-layer
//! `simulate` with the same inputs tabulated (bit for bit, body included), chunked, resumed
//! and stepped runs against one long run (bit for bit), the same bits on every instruction
//! set, and a body made effectively fixed against the paper's chain.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use std::time::{Duration, Instant};

use wiperrs_core::{
    simulate, ArcForces, Body, BodyParams, Cancel, Error, FrictionLaw, Isa, LipParams, NormalForce,
    Options, Problem, Schedule, WipeIntegrator, WipeMotion, WipeOptions, WipeProblem, WipeState,
    WipeStepper,
};

const N: usize = 12;
const LENGTH: f64 = 0.65;
const DT: f64 = 2.5e-6;

fn ds() -> f64 {
    LENGTH / (N - 1) as f64
}

/// A light lip tip (the two-layer reference's kind; with the Makkar law's steep slope at the
/// reversals it needs steps of a few microseconds).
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
            mass: 0.14,
            bending_stiffness: 19.0,
            damping: 3.0,
            support_stiffness: 5000.0,
            support_damping: 3.0,
            arm_mass: 0.05,
        },
        support: (0.5 * LENGTH - 0.03, 0.5 * LENGTH + 0.03),
        mode_cutoff: 2000.0,
    }
}

fn radius() -> Vec<f64> {
    (0..N).map(|i| 0.1 + i as f64 * ds()).collect()
}

/// Forces at three angles that change shape through the arc (15 N in total at each).
fn arc_forces() -> ArcForces {
    let angles = vec![0.0, 0.8, 1.6];
    let mut forces = Vec::new();
    for (a, _) in angles.iter().enumerate() {
        let w: Vec<f64> = (0..N)
            .map(|i| 1.0 + 0.3 * a as f64 * (i as f64 / (N - 1) as f64 - 0.5))
            .collect();
        let total: f64 = w.iter().sum();
        forces.extend(w.iter().map(|wi| 15.0 * wi / total));
    }
    ArcForces { angles, forces }
}

/// A fast wipe (0.05 s period) so that a short run passes reversals.
fn sinusoid() -> WipeMotion {
    WipeMotion::Sinusoidal {
        start: 0.0,
        arc: 1.6,
        period: 0.05,
    }
}

fn problem(body: Option<Body>) -> WipeProblem {
    WipeProblem {
        lip: lip(),
        node_length: ds(),
        friction: FrictionLaw::makkar_reference(),
        radius: radius(),
        motion: sinusoid(),
        forces: arc_forces(),
        body,
    }
}

fn options(isa: Option<Isa>) -> WipeOptions {
    WipeOptions {
        dt: DT,
        sample_rate: 40_000.0,
        record: None,
        isa,
    }
}

fn integrator() -> WipeIntegrator {
    WipeIntegrator::new(problem(Some(body())), &options(None)).unwrap()
}

#[test]
fn equals_two_layer_simulate_with_the_same_inputs_tabulated_bit_for_bit() {
    // As for the chain (wipe_chunks.rs): omega and N tabulated at every time the RK4 steps
    // evaluate them, so `simulate`'s tables return the wipe's exact values.
    let w = integrator();
    let steps = 12_000; // 0.03 s: past the outer reversal at 0.025 s
    let mut times = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * DT;
        times.push(t);
        if k < steps {
            times.push(t + 0.5 * DT);
        }
    }
    let (motion, forces) = (sinusoid(), arc_forces());
    let (mut omega, mut table, mut row) = (Vec::new(), Vec::new(), vec![0.0; N]);
    for &t in &times {
        let (theta, om) = motion.at(t);
        omega.push(om);
        forces.eval_into(theta, 1.0, &mut row);
        table.extend_from_slice(&row);
    }
    let reference = Problem {
        lip: lip(),
        node_length: ds(),
        friction: FrictionLaw::makkar_reference(),
        radius: radius(),
        normal_force: NormalForce::Table {
            times: times.clone(),
            forces: table,
        },
        omega: Schedule::Table {
            times,
            values: omega,
        },
        x0: vec![0.0; N],
        v0: vec![0.0; N],
        body: Some(body()),
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    };
    let tr = simulate(&reference, &Options::rk4(steps as f64 * DT, DT, 40_000.0)).unwrap();
    let mut state = w.at_rest();
    assert_eq!(state.q.len(), tr.body_modes);
    let chunk = w.advance(&mut state, steps / 10).unwrap();
    assert_eq!(&tr.t[1..], &chunk.t[..]);
    assert_eq!(&tr.x[N..], &chunk.x[..]);
    assert_eq!(&tr.v[N..], &chunk.v[..]);
    assert_eq!(&tr.body_x[N..], &chunk.body_x[..]);
    assert_eq!(&tr.body_v[N..], &chunk.body_v[..]);
    // The body moves, and both strokes drag it.
    assert!(chunk.body_x.iter().any(|&y| y > 1e-7));
    assert!(chunk.body_x.iter().any(|&y| y < -1e-7));
}

#[test]
fn chunks_resumes_and_the_stepper_are_bit_identical_to_one_long_run() {
    let w = integrator();
    let mut whole = w.at_rest();
    let long = w.advance(&mut whole, 1100).unwrap();
    assert_eq!(long.body_x.len(), 1100 * N);
    for sizes in [[400, 400, 300], [1, 800, 299], [1099, 1, 0]] {
        let mut s = w.at_rest();
        let (mut x, mut y, mut vy) = (Vec::new(), Vec::new(), Vec::new());
        for size in sizes {
            // A saved-and-restored state (as a checkpoint holds it: the modal q, p exactly).
            let saved = s.clone();
            let mut restored = WipeState {
                step: saved.step,
                x: saved.x,
                v: saved.v,
                q: saved.q,
                p: saved.p,
            };
            let c = w.advance(&mut restored, size).unwrap();
            s = restored;
            x.extend(c.x);
            y.extend(c.body_x);
            vy.extend(c.body_v);
        }
        assert_eq!(s, whole, "{sizes:?}");
        assert_eq!(
            (x, y, vy),
            (long.x.clone(), long.body_x.clone(), long.body_v.clone())
        );
    }
    // The stepper leads with the t = 0 sample (the body at rest) and cuts nothing either.
    let mut st = WipeStepper::new(w.clone(), w.at_rest()).unwrap();
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for m in [7, 500, 593] {
        let c = st.advance(m, None).unwrap();
        assert_eq!(c.body_x.len(), c.t.len() * N);
        x.extend(c.x);
        y.extend(c.body_x);
    }
    assert_eq!(&x[N..], &long.x[..]);
    assert_eq!(&y[..N], &[0.0; N][..]);
    assert_eq!(&y[N..], &long.body_x[..]);
    assert_eq!(st.state(), &whole);
}

#[test]
fn every_instruction_set_gives_the_same_bits() {
    let mut results = Vec::new();
    for isa in Isa::all_supported() {
        let w = WipeIntegrator::new(problem(Some(body())), &options(Some(isa))).unwrap();
        let mut s = w.at_rest();
        let c = w.advance(&mut s, 100).unwrap();
        results.push((c.x, c.body_x, s));
    }
    for r in &results[1..] {
        assert_eq!(r, &results[0]);
    }
}

/// The largest `|x|` over a run of `samples` samples, and the largest deviation of
/// `x` from `reference` (the same layout).
fn worst(x: &[f64], reference: &[f64]) -> (f64, f64) {
    let peak = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let dev = x
        .iter()
        .zip(reference)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    (peak, dev)
}

#[test]
fn a_body_made_fixed_approaches_the_chain() {
    // Without lip coupling every lip node is its own oscillator on the body: the two-layer
    // node `m_l w_i x'' + k_l w_i (x - y) + ... = mu N_i` is the chain's node
    // (`m_l ds`) driven by `N_i ds / w_i`. A body ever heavier and stiffer (modes kept near
    // 20 Hz) moves ever less under the same lip, so the lip tends to the chain's.
    let free = LipParams {
        coupling_stiffness: 0.0,
        coupling_damping: 0.0,
        ..lip()
    };
    // The lip's nodes are the chain's (each ds long): the same forces drive both.
    let mut chain_problem = problem(None);
    chain_problem.lip = free;
    let chain = WipeIntegrator::new(chain_problem, &options(None)).unwrap();
    let mut s = WipeState::at_rest(N);
    let reference = chain.advance(&mut s, 1000).unwrap();
    let mut deviations = Vec::new();
    for scale in [1.0, 100.0, 10_000.0] {
        let b = Body {
            params: BodyParams {
                mass: 1e3 * scale,
                bending_stiffness: 1e5 * scale,
                damping: 0.0,
                support_stiffness: 1e7 * scale,
                support_damping: 0.0,
                arm_mass: 0.0,
            },
            mode_cutoff: 2000.0,
            ..body()
        };
        let mut p = problem(Some(b));
        p.lip = free;
        let w = WipeIntegrator::new(p, &options(None)).unwrap();
        let mut s = w.at_rest();
        let c = w.advance(&mut s, 1000).unwrap();
        let (peak, dev) = worst(&c.x, &reference.x);
        let (_, body_peak) = worst(&c.body_x, &vec![0.0; c.body_x.len()]);
        assert!(peak > 1e-4, "the lip is dragged: {peak}");
        deviations.push((dev / peak, body_peak / peak));
    }
    // Each hundredfold heavier, stiffer body moves about a hundred times less, and the lip's
    // deviation from the chain follows (measured: 1.7e-3, 1.7e-5, 1.7e-7 of the peak).
    for pair in deviations.windows(2) {
        assert!(pair[1].0 < pair[0].0 / 50.0, "{deviations:?}");
        assert!(pair[1].1 < pair[0].1 / 50.0, "{deviations:?}");
    }
    assert!(deviations[2].0 < 1e-6, "{deviations:?}");
}

#[test]
fn bad_body_states_are_named() {
    let w = integrator();
    let modes = w.body_modes();
    assert!(modes > 0);
    let mut s = w.at_rest();
    s.q.pop();
    assert!(matches!(
        w.advance(&mut s, 1),
        Err(Error::LengthMismatch { name: "q", .. })
    ));
    // A chain state (no modal coordinates) is refused by a run with a body.
    assert!(matches!(
        WipeStepper::new(w.clone(), WipeState::at_rest(N)),
        Err(Error::LengthMismatch { name: "q", .. })
    ));
    let mut s = w.at_rest();
    s.p[0] = f64::NAN;
    assert!(matches!(
        w.advance(&mut s, 1),
        Err(Error::InvalidParameter { name: "p", .. })
    ));
    // A body-step beyond the two-layer limit is refused before anything runs.
    let coarse = WipeOptions {
        dt: 1e-3,
        sample_rate: 1000.0,
        ..options(None)
    };
    assert!(matches!(
        WipeIntegrator::new(problem(Some(body())), &coarse),
        Err(Error::StepBeyondStability { .. })
    ));
}

#[test]
fn a_raised_token_stops_a_run_with_a_body_and_keeps_its_state() {
    let w = integrator();
    let cancel = Cancel::new();
    let c = cancel.clone();
    let raiser = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(100));
        c.raise();
        Instant::now()
    });
    let mut state = w.at_rest();
    // 250 s of wipe: far longer than the test if it were not stopped.
    let err = w
        .advance_with(&mut state, 10_000_000, Some(&cancel))
        .unwrap_err();
    let lag = Instant::now().duration_since(raiser.join().unwrap());
    assert!(matches!(err, Error::Cancelled { .. }), "{err:?}");
    assert!(lag < Duration::from_millis(100), "{lag:?}");
    assert_eq!(state, w.at_rest());
    // The stepper too: a cancelled chunk leaves it where the last completed one did.
    let mut st = WipeStepper::new(w.clone(), w.at_rest()).unwrap();
    st.advance(10, None).unwrap();
    let before = st.state().clone();
    let raised = Cancel::new();
    raised.raise();
    assert!(matches!(
        st.advance(1000, Some(&raised)),
        Err(Error::Cancelled { .. })
    ));
    assert_eq!(st.state(), &before);
}
