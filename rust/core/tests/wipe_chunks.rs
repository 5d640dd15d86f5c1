//! The wipe integrator against the general one (`simulate` with tabulated inputs, bit for
//! bit), chunking and resuming (bit for bit), and the friction direction at reversals.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use wiperrs_core::{
    simulate, ArcForces, Error, FrictionLaw, Isa, LipParams, NormalForce, Options, Problem,
    Schedule, WipeIntegrator, WipeMotion, WipeOptions, WipeProblem, WipeState,
};

const N: usize = 12;
const LENGTH: f64 = 0.65;
const DT: f64 = 1e-4;

fn ds() -> f64 {
    LENGTH / (N - 1) as f64
}

fn lip() -> LipParams {
    let ds = ds();
    LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping: 1.55,
        coupling_stiffness: 10.0 * 1e4 * ds * ds,
        coupling_damping: 10.0 * 1e4 * ds * ds * 1.55e-4,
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

fn problem(motion: WipeMotion) -> WipeProblem {
    WipeProblem {
        lip: lip(),
        node_length: ds(),
        friction: FrictionLaw::makkar_reference(),
        radius: radius(),
        motion,
        forces: arc_forces(),
        body: None,
    }
}

fn sinusoid() -> WipeMotion {
    // A fast wipe (0.2 s period) so that a short test run passes two reversals.
    WipeMotion::Sinusoidal {
        start: 0.0,
        arc: 1.6,
        period: 0.2,
    }
}

fn integrator(motion: WipeMotion, isa: Option<Isa>) -> WipeIntegrator {
    let opts = WipeOptions {
        dt: DT,
        sample_rate: 1000.0,
        record: None,
        isa,
    };
    WipeIntegrator::new(problem(motion), &opts).unwrap()
}

#[test]
fn equals_simulate_with_the_same_inputs_tabulated_bit_for_bit() {
    // `simulate` takes omega and N as tables in time; tabulate the wipe's at every time the
    // RK4 steps evaluate them (t_k, t_k + dt/2), computed by the same expressions, so the
    // tables return the exact values and both runs must agree to the bit.
    let w = integrator(sinusoid(), None);
    let steps = 600;
    let mut times = Vec::new();
    for k in 0..=steps {
        let t = k as f64 * DT;
        times.push(t);
        if k < steps {
            times.push(t + 0.5 * DT);
        }
    }
    let motion = sinusoid();
    let forces = arc_forces();
    let mut omega = Vec::new();
    let mut table = Vec::new();
    let mut row = vec![0.0; N];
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
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    };
    let tr = simulate(&reference, &Options::rk4(steps as f64 * DT, DT, 1000.0)).unwrap();
    let mut state = WipeState::at_rest(N);
    let chunk = w.advance(&mut state, steps / 10).unwrap();
    assert_eq!(state.step, steps as u64);
    // simulate's first sample is t = 0; the chunk's samples come after its start.
    assert_eq!(&tr.t[1..], &chunk.t[..]);
    assert_eq!(&tr.x[N..], &chunk.x[..]);
    assert_eq!(&tr.v[N..], &chunk.v[..]);
    assert!(chunk.x.iter().any(|&x| x != 0.0));
}

#[test]
fn chunks_and_resumes_are_bit_identical_to_one_long_run() {
    let w = integrator(sinusoid(), None);
    let mut whole = WipeState::at_rest(N);
    let long = w.advance(&mut whole, 450).unwrap();
    for sizes in [[150, 150, 150], [1, 300, 149], [449, 1, 0]] {
        let mut s = WipeState::at_rest(N);
        let mut x = Vec::new();
        let mut theta = Vec::new();
        for size in sizes {
            // A saved-and-restored state (as a checkpoint would hold it).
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
            theta.extend(c.theta);
        }
        assert_eq!(s, whole, "{sizes:?}");
        assert_eq!(x, long.x, "{sizes:?}");
        assert_eq!(theta, long.theta);
    }
}

#[test]
fn every_instruction_set_gives_the_same_bits() {
    let mut results = Vec::new();
    for isa in Isa::all_supported() {
        let w = integrator(sinusoid(), Some(isa));
        let mut s = WipeState::at_rest(N);
        results.push(w.advance(&mut s, 100).unwrap().x);
    }
    for r in &results[1..] {
        assert_eq!(r, &results[0]);
    }
}

#[test]
fn friction_drags_the_lip_along_the_stroke_and_flips_at_each_reversal() {
    // The quasi-static lip deflection is x ≈ mu N / k along the wiping direction: positive on
    // the outward stroke (omega > 0), negative on the return.
    let w = integrator(sinusoid(), None);
    let mut s = WipeState::at_rest(N);
    let c = w.advance(&mut s, 400).unwrap(); // two cycles of 0.2 s
    let mean_in = |t0: f64, t1: f64| -> f64 {
        let mut sum = 0.0;
        let mut count = 0;
        for (j, &t) in c.t.iter().enumerate() {
            if t > t0 && t < t1 {
                sum += c.x[j * N..(j + 1) * N].iter().sum::<f64>();
                count += N;
            }
        }
        sum / count as f64
    };
    for cycle in 0..2 {
        let t0 = 0.2 * cycle as f64;
        assert!(
            mean_in(t0 + 0.03, t0 + 0.07) > 0.0,
            "outward stroke {cycle}"
        );
        assert!(mean_in(t0 + 0.13, t0 + 0.17) < 0.0, "return stroke {cycle}");
    }
    // omega changes sign exactly where the pattern reverses.
    for (j, &t) in c.t.iter().enumerate() {
        let phase = t % 0.2;
        if phase > 1e-9 && phase < 0.1 - 1e-9 {
            assert!(c.omega[j] > 0.0, "t = {t}");
        } else if phase > 0.1 + 1e-9 && phase < 0.2 - 1e-9 {
            assert!(c.omega[j] < 0.0, "t = {t}");
        }
    }
}

#[test]
fn a_step_beyond_the_stability_limit_is_refused() {
    let opts = WipeOptions {
        dt: 1e-2,
        sample_rate: 100.0,
        record: None,
        isa: None,
    };
    assert!(matches!(
        WipeIntegrator::new(problem(sinusoid()), &opts),
        Err(Error::StepBeyondStability { .. })
    ));
}

#[test]
fn bad_record_and_state_lengths_are_named() {
    let opts = WipeOptions {
        dt: DT,
        sample_rate: 1000.0,
        record: Some(vec![0, N]),
        isa: None,
    };
    assert!(matches!(
        WipeIntegrator::new(problem(sinusoid()), &opts),
        Err(Error::IndexOutOfRange { name: "record", .. })
    ));
    let w = integrator(sinusoid(), None);
    let mut s = WipeState::at_rest(N - 1);
    assert!(matches!(
        w.advance(&mut s, 1),
        Err(Error::LengthMismatch { name: "x", .. })
    ));
}
