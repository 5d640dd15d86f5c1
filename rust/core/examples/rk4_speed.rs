//! Time the RK4 path on the reference 308-node run on every instruction set of this CPU:
//! `cargo run -p wiperrs-core --release --example rk4_speed`.
use std::time::Instant;

use wiperrs_core::{
    simulate, FrictionLaw, Isa, LipParams, NormalForce, Options, Problem, Schedule,
};

fn main() -> Result<(), wiperrs_core::Error> {
    let n = 308;
    let length = 0.65;
    let ds = length / (n - 1) as f64;
    let lip = LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping: 1.55,
        coupling_stiffness: 10.0 * 1e4 * ds * ds,
        coupling_damping: 10.0 * 1e4 * ds * ds * 1.55e-4,
    };
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    // A smooth 15 N profile, heavier at the ends.
    let w: Vec<f64> = s
        .iter()
        .map(|&si| 1.0 + 0.5 * (2.0 * si / length - 1.0).powi(2))
        .collect();
    let total: f64 = w.iter().sum();
    let force: Vec<f64> = w.iter().map(|wi| 15.0 * wi / total).collect();
    let problem = Problem {
        lip,
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: s.iter().map(|si| 0.1 + si).collect(),
        normal_force: NormalForce::Constant(force),
        omega: Schedule::Constant(1.0),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
    };
    let t_end: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1.0);
    for isa in Isa::all_supported() {
        for energy in [false, true] {
            let mut opts = Options::rk4(t_end, 1e-4, 1000.0);
            opts.isa = Some(isa);
            opts.energy = energy;
            let mut best = f64::INFINITY;
            let mut last = None;
            for _ in 0..3 {
                let t0 = Instant::now();
                let tr = simulate(&problem, &opts)?;
                best = best.min(t0.elapsed().as_secs_f64());
                last = Some(tr);
            }
            let tr = last.ok_or(wiperrs_core::Error::InvalidParameter {
                name: "runs",
                value: 0.0,
                allowed: "> 0",
            })?;
            let ns = best * 1e9 / (tr.steps as f64 * n as f64);
            let xs = &tr.x[tr.x.len() - n..];
            println!(
                "{:8} energy={:5}: {:.3} s, {:.2} ns/node-step, x_tip(end) = {:e}, checksum {:e}",
                isa.name(),
                energy,
                best,
                ns,
                xs[n - 1],
                tr.x.iter().map(|a| a.abs()).sum::<f64>()
            );
        }
    }
    Ok(())
}
