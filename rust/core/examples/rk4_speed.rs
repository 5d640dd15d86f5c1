//! Time the RK4 path on a reference-like 308-node run (1 s at dt = 1e-4 s) for a few friction
//! laws on every SIMD instruction set of this CPU:
//! `cargo run -p wiperrs-core --release --example rk4_speed [t_end] [--baseline]`.
use std::time::Instant;

use wiperrs_core::{
    simulate, Error, FrictionLaw, Isa, LipParams, NormalForce, Options, Problem, Schedule,
};

fn main() -> Result<(), Error> {
    let n = 308;
    let length = 0.65;
    let ds = length / (n - 1) as f64;
    let kc = 10.0 * 1e4 * ds * ds;
    let lip = LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping: 1.55,
        coupling_stiffness: kc,
        coupling_damping: kc * 1.55e-4,
    };
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    // A smooth 15 N profile, heavier at the ends.
    let w: Vec<f64> = s
        .iter()
        .map(|&si| 1.0 + 0.5 * (2.0 * si / length - 1.0).powi(2))
        .collect();
    let total: f64 = w.iter().sum();
    let base = Problem {
        lip,
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: s.iter().map(|si| 0.1 + si).collect(),
        normal_force: NormalForce::Constant(w.iter().map(|wi| 15.0 * wi / total).collect()),
        omega: Schedule::Constant(1.0),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
    };
    let args: Vec<String> = std::env::args().collect();
    let t_end: f64 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1.0);
    let with_baseline = args.iter().any(|a| a == "--baseline");
    let laws = [
        (
            "makkar reference (g2 = g5)",
            FrictionLaw::makkar_reference(),
        ),
        (
            "makkar g5 != g2",
            FrictionLaw::makkar([0.25, 100.0, 10.0, 0.1, 90.0, 0.01])?,
        ),
        ("coulomb", FrictionLaw::coulomb(0.2, 0.01)?),
    ];
    for (name, law) in laws {
        println!("{name}");
        let mut problem = base.clone();
        problem.friction = law;
        for isa in Isa::all_supported() {
            if isa == Isa::Baseline && !with_baseline {
                continue;
            }
            for energy in [false, true] {
                let mut opts = Options::rk4(t_end, 1e-4, 1000.0);
                opts.isa = Some(isa);
                opts.energy = energy;
                let mut best = f64::INFINITY;
                let mut steps = 0;
                let mut checksum = 0.0;
                for _ in 0..15 {
                    let t0 = Instant::now();
                    let tr = simulate(&problem, &opts)?;
                    best = best.min(t0.elapsed().as_secs_f64());
                    steps = tr.steps;
                    checksum = tr.x.iter().map(|a| a.abs()).sum::<f64>();
                }
                let ns = best * 1e9 / (steps as f64 * n as f64);
                println!(
                    "  {:8} energy={:5}: {:.4} s, {:.2} ns/node-step, checksum {:e}",
                    isa.name(),
                    energy,
                    best,
                    ns,
                    checksum
                );
            }
        }
    }
    Ok(())
}
