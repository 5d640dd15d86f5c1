//! Stroke numbering against the samples' own times (issue 21, item 1): over long runs at
//! many wiping rates and sample rates, the stroke of every sample is the one whose reversal
//! times hold it, the numbers never go back, and none is skipped.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
use wiperrs_core::StrokeClock;

#[test]
fn every_sample_falls_in_the_stroke_its_number_names() {
    for cycles_per_minute in [45.0, 50.0, 37.0, 61.3, 29.9] {
        let period = 60.0 / cycles_per_minute;
        for outer_share in [0.5, 0.47] {
            let clock = StrokeClock {
                period,
                outer: outer_share * period,
            };
            for sample_rate in [1000.0, 997.0, 2000.0, 5000.0] {
                let samples = (600.0 * sample_rate) as u64; // ten minutes of wiping
                let mut last = 0;
                for k in 0..=samples {
                    let t = k as f64 / sample_rate;
                    let i = clock.index(t);
                    assert!(
                        i == last || i == last + 1,
                        "{cycles_per_minute}/min, {sample_rate} Hz, t = {t}: {last} -> {i}"
                    );
                    let (t0, t1, _) = clock.times(i);
                    let slack = 1e-12 * t.max(1.0);
                    assert!(
                        t0 - slack <= t && t < t1 + slack,
                        "t = {t} numbered {i}: [{t0}, {t1})"
                    );
                    last = i;
                }
                let expected = clock.index(samples as f64 / sample_rate);
                assert_eq!(last, expected);
            }
        }
    }
}
