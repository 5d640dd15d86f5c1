//! Unit tests of the stepper and the streamed reductions (stepper.rs, strokes.rs, welch.rs).
use super::*;
use crate::cancel::Cancel;
use crate::dynamics::chain::LipParams;
use crate::dynamics::friction::FrictionLaw;

fn integrator(n: usize) -> WipeIntegrator {
    let problem = WipeProblem {
        lip: LipParams {
            mass: 0.15,
            stiffness: 1e4,
            damping: 1.55,
            coupling_stiffness: 0.2,
            coupling_damping: 3e-5,
        },
        node_length: 0.6 / n as f64,
        friction: FrictionLaw::makkar_reference(),
        radius: (0..n).map(|i| 0.1 + 0.6 * i as f64 / n as f64).collect(),
        motion: WipeMotion::Sinusoidal {
            start: 0.2,
            arc: 1.5,
            period: 0.4,
        },
        forces: ArcForces {
            angles: vec![0.2, 1.7],
            forces: (0..2 * n).map(|i| 0.02 + 0.001 * (i % 7) as f64).collect(),
        },
        body: None,
    };
    let opts = WipeOptions {
        dt: 1e-4,
        sample_rate: 1000.0,
        record: None,
        isa: None,
    };
    WipeIntegrator::new(problem, &opts).unwrap()
}

#[test]
fn chunks_and_blocks_never_change_the_bits() {
    let n = 2000; // blocks of ~100 samples: a 450-sample chunk runs in several
    let w = integrator(n);
    let mut one = WipeStepper::new(w.clone(), WipeState::at_rest(n)).unwrap();
    let whole = one.advance(450, None).unwrap();
    assert_eq!(whole.t.len(), 451);
    assert_eq!(
        (whole.t[0], whole.theta[0], whole.omega[0]),
        (0.0, 0.2, 0.0)
    );
    let mut cut = WipeStepper::new(w.clone(), WipeState::at_rest(n)).unwrap();
    let mut xs = Vec::new();
    for m in [7, 200, 243] {
        xs.extend(cut.advance(m, None).unwrap().x);
    }
    assert_eq!(xs, whole.x);
    assert_eq!(cut.state(), one.state());
    // The plain integrator, in one call, agrees too.
    let mut s = WipeState::at_rest(n);
    let direct = w.advance(&mut s, 450).unwrap();
    assert_eq!(&direct.x[..], &whole.x[n..]);
    assert_eq!(&s, one.state());
}

#[test]
fn a_cancelled_chunk_leaves_the_last_completed_state() {
    let n = 16;
    let mut st = WipeStepper::new(integrator(n), WipeState::at_rest(n)).unwrap();
    st.advance(20, None).unwrap();
    let before = st.state().clone();
    let token = Cancel::new();
    token.raise();
    let err = st.advance(50, Some(&token)).unwrap_err();
    assert!(matches!(
        err,
        Error::Cancelled {
            done: 0,
            total: 50,
            ..
        }
    ));
    assert_eq!(st.state(), &before);
}

#[test]
fn a_chunk_too_large_for_memory_is_refused_before_allocating() {
    let n = 16;
    let mut st = WipeStepper::new(integrator(n), WipeState::at_rest(n)).unwrap();
    let err = st.advance(usize::MAX / 64, None).unwrap_err();
    match err {
        Error::TooLarge {
            bytes, limit, hint, ..
        } => {
            assert!(bytes > limit);
            assert!(hint.contains("smaller chunk"));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(st.state().step, 0);
}

#[test]
fn stroke_statistics_equal_direct_ones_and_ignore_the_chunking() {
    let clock = StrokeClock {
        period: 1.0,
        outer: 0.5,
    };
    let cols = 3;
    let t: Vec<f64> = (0..1300).map(|j| j as f64 * 1e-3).collect();
    let x: Vec<f64> = t
        .iter()
        .flat_map(|&tj| {
            (0..cols).map(move |c| 1e-4 * (c as f64 + 1.0) + 1e-6 * (40.0 * tj + c as f64).sin())
        })
        .collect();
    let mut acc = StrokeAccumulator::new(clock, cols).unwrap();
    let mut all = FinishedStrokes::default();
    acc.update(&t, &x, &mut all);
    assert_eq!(all.index, vec![0, 1]);
    assert_eq!(all.samples, vec![500, 500]);
    assert_eq!(
        (all.t_start[1], all.t_end[1], all.direction[1]),
        (0.5, 1.0, -1)
    );
    for (row, k) in all.index.iter().enumerate() {
        let sel: Vec<usize> = (0..t.len()).filter(|&j| clock.index(t[j]) == *k).collect();
        for c in 0..cols {
            let vals: Vec<f64> = sel.iter().map(|&j| x[j * cols + c]).collect();
            let m = vals.iter().sum::<f64>() / vals.len() as f64;
            let sd =
                (vals.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / vals.len() as f64).sqrt();
            let (lo, hi) = vals
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            assert!((all.mean[row * cols + c] - m).abs() < 1e-16);
            assert!((all.rms[row * cols + c] - sd).abs() < 1e-12 * sd);
            assert_eq!(all.p2p[row * cols + c], hi - lo);
        }
    }
    let mut cut = StrokeAccumulator::new(clock, cols).unwrap();
    let mut parts = FinishedStrokes::default();
    for (a, b) in [(0, 1), (1, 499), (499, 777), (777, 1300)] {
        cut.update(&t[a..b], &x[a * cols..b * cols], &mut parts);
    }
    assert_eq!(parts, all);
    assert_eq!(cut, acc);
}

#[test]
fn welch_equals_a_direct_dft_and_ignores_the_chunking() {
    let (nper, cols, fs) = (16, 3, 100.0);
    let rows = 61;
    let x: Vec<f64> = (0..rows * cols)
        .map(|i| ((i * 7919) % 113) as f64 / 113.0 - 0.3)
        .collect();
    let mut w = WelchAccumulator::new(nper, cols, fs).unwrap();
    w.update(&x);
    assert_eq!(w.segments, ((rows - nper) / 8 + 1) as u64);
    // Direct: Hann window, detrend, an O(n^2) DFT, one-sided density, averaged.
    let win: Vec<f64> = (0..nper)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / nper as f64).cos())
        .collect();
    let scale = 1.0 / (fs * win.iter().map(|a| a * a).sum::<f64>());
    let nf = nper / 2 + 1;
    for c in 0..cols {
        let mut psd = vec![0.0; nf];
        let mut segs = 0;
        let mut s = 0;
        while s + nper <= rows {
            let seg: Vec<f64> = (0..nper).map(|j| x[(s + j) * cols + c]).collect();
            let m = seg.iter().sum::<f64>() / nper as f64;
            for (f, p) in psd.iter_mut().enumerate() {
                let (mut re, mut im) = (0.0, 0.0);
                for (j, v) in seg.iter().enumerate() {
                    let a = -2.0 * std::f64::consts::PI * (f * j) as f64 / nper as f64;
                    re += (v - m) * win[j] * a.cos();
                    im += (v - m) * win[j] * a.sin();
                }
                let two = if f == 0 || f == nf - 1 { 1.0 } else { 2.0 };
                *p += two * scale * (re * re + im * im);
            }
            segs += 1;
            s += nper / 2;
        }
        for f in 0..nf {
            let got = w.psd_sum[c * nf + f] / w.segments as f64;
            let want = psd[f] / segs as f64;
            assert!(
                (got - want).abs() < 1e-13 * (1.0 + want.abs()),
                "{c} {f}: {got} {want}"
            );
        }
    }
    let mut cut = WelchAccumulator::new(nper, cols, fs).unwrap();
    for (a, b) in [(0, 3), (3, 20), (20, 21), (21, rows)] {
        cut.update(&x[a * cols..b * cols]);
    }
    assert_eq!(cut.psd_sum, w.psd_sum);
    assert_eq!(
        (cut.segments, cut.buffer_start),
        (w.segments, w.buffer_start)
    );
    assert_eq!(cut.buffer, w.buffer);
}
