//! Unit tests of `wipe.rs` (kept beside it, compiled only for tests).
use super::*;

fn lip() -> LipParams {
    LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping: 1.55,
        coupling_stiffness: 0.2,
        coupling_damping: 3e-5,
    }
}

#[test]
fn sinusoid_reverses_at_both_ends_of_the_arc() {
    let m = WipeMotion::Sinusoidal {
        start: 0.1,
        arc: 1.5,
        period: 1.2,
    };
    m.validate().unwrap();
    let (th0, om0) = m.at(0.0);
    assert_eq!((th0, om0), (0.1, 0.0));
    let (th, om) = m.at(0.6);
    assert!((th - 1.6).abs() < 1e-15 && om.abs() < 1e-14);
    assert!(m.at(0.3).1 > 0.0 && m.at(0.9).1 < 0.0);
    // omega is the derivative of theta.
    let (t, e) = (0.37, 1e-6);
    let fd = (m.at(t + e).0 - m.at(t - e).0) / (2.0 * e);
    assert!((fd - m.at(t).1).abs() < 1e-8);
    // Periodic.
    assert!((m.at(0.37 + 12.0).0 - m.at(0.37).0).abs() < 1e-13);
}

#[test]
fn hermite_table_passes_through_its_knots_with_its_slopes() {
    let m = WipeMotion::Table {
        start: 0.0,
        arc: 1.0,
        period: 2.0,
        times: vec![0.0, 0.5, 1.0, 2.0],
        theta: vec![0.0, 0.4, 1.0, 0.0],
        slopes: vec![0.0, 1.1, 0.0, 0.0],
    };
    m.validate().unwrap();
    for (t, th, sl) in [(0.0, 0.0, 0.0), (0.5, 0.4, 1.1), (1.0, 1.0, 0.0)] {
        let (a, b) = m.at(t);
        assert!((a - th).abs() < 1e-15, "{t}: {a}");
        assert!((b - sl).abs() < 1e-14, "{t}: {b}");
    }
    let (t, e) = (1.3, 1e-6);
    let fd = (m.at(t + e).0 - m.at(t - e).0) / (2.0 * e);
    assert!((fd - m.at(t).1).abs() < 1e-8);
}

#[test]
fn bad_motions_are_named() {
    let bad = WipeMotion::Sinusoidal {
        start: 0.0,
        arc: 7.0,
        period: 1.0,
    };
    assert!(matches!(
        bad.validate(),
        Err(Error::InvalidParameter { name: "arc", .. })
    ));
    let bad = WipeMotion::Table {
        start: 0.0,
        arc: 1.0,
        period: 2.0,
        times: vec![0.0, 1.0, 1.5],
        theta: vec![0.0, 1.0, 0.0],
        slopes: vec![0.0; 3],
    };
    assert!(matches!(
        bad.validate(),
        Err(Error::InvalidParameter {
            name: "motion times[-1]",
            ..
        })
    ));
}

#[test]
fn arc_forces_interpolate_linearly_in_theta_and_hold_outside() {
    let f = ArcForces {
        angles: vec![0.0, 1.0],
        forces: vec![1.0, 2.0, 3.0, 6.0],
    };
    f.validate(2).unwrap();
    let mut out = [0.0; 2];
    f.eval_into(0.25, 2.0, &mut out);
    assert_eq!(out, [2.0 * 1.5, 2.0 * 3.0]);
    f.eval_into(-1.0, 1.0, &mut out);
    assert_eq!(out, [1.0, 2.0]);
    f.eval_into(5.0, 1.0, &mut out);
    assert_eq!(out, [3.0, 6.0]);
    let neg = ArcForces {
        angles: vec![0.0],
        forces: vec![1.0, -2.0],
    };
    assert!(neg.validate(2).is_err());
}

#[test]
fn step_off_the_sample_grid_is_refused() {
    let n = 4;
    let problem = WipeProblem {
        lip: lip(),
        node_length: 0.01,
        friction: FrictionLaw::makkar_reference(),
        radius: vec![0.1, 0.11, 0.12, 0.13],
        motion: WipeMotion::Sinusoidal {
            start: 0.0,
            arc: 1.5,
            period: 1.2,
        },
        forces: ArcForces {
            angles: vec![0.0],
            forces: vec![0.1; n],
        },
        body: None,
    };
    let opts = WipeOptions {
        dt: 1e-4,
        sample_rate: 1000.0,
        record: None,
        isa: None,
    };
    let w = WipeIntegrator::new(problem, &opts).unwrap();
    let mut s = WipeState::at_rest(n);
    s.step = 3;
    assert!(matches!(
        w.advance(&mut s, 1),
        Err(Error::InvalidParameter { name: "step", .. })
    ));
}
