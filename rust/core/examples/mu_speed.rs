//! Time the friction kernels alone (308 slip speeds, in cache) on each instruction set:
//! `cargo run -p wiperrs-core --release --example mu_speed`.
use std::time::Instant;

use wiperrs_core::{Error, FrictionLaw, Isa};

fn main() -> Result<(), Error> {
    let laws = [
        ("makkar reference", FrictionLaw::makkar_reference()),
        (
            "makkar g5 != g2",
            FrictionLaw::makkar([0.25, 100.0, 10.0, 0.1, 90.0, 0.01])?,
        ),
        ("coulomb", FrictionLaw::coulomb(0.2, 0.01)?),
    ];
    let n = 308;
    for (name, law) in laws {
        for (what, speed) in [("saturated", 0.5), ("stick", 0.01)] {
            let v: Vec<f64> = (0..n)
                .map(|i| speed * (1.0 + i as f64 / n as f64))
                .collect();
            let mut out = vec![0.0; n];
            for isa in Isa::all_supported() {
                if isa == Isa::Baseline {
                    continue;
                }
                let reps = 20_000;
                let mut best = f64::INFINITY;
                for _ in 0..5 {
                    let t0 = Instant::now();
                    for _ in 0..reps {
                        law.mu_into_with(isa, std::hint::black_box(&v), &mut out)?;
                    }
                    best = best.min(t0.elapsed().as_secs_f64());
                }
                println!(
                    "{name:18} {what:9} {:7}: {:.3} ns/eval",
                    isa.name(),
                    best * 1e9 / (reps * n) as f64
                );
            }
        }
    }
    Ok(())
}
