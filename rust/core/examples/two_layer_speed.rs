//! Cost per node-step of the two-layer RK4 against the chain's, same machine, same forces:
//! `cargo run --release --example two_layer_speed [nodes] [cutoff_hz]`.
use std::time::Instant;
use wiperrs_core::*;

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(308), |a| a.parse())?;
    let cutoff: f64 = args.get(2).map_or(Ok(5000.0), |a| a.parse())?;
    let ds = 0.65 / (n - 1) as f64;
    let lip = LipParams {
        mass: 2.6e-3,
        stiffness: 1e4,
        damping: 0.51,
        coupling_stiffness: 0.34,
        coupling_damping: 1.7e-5,
    };
    let body = Body {
        params: BodyParams {
            mass: 0.1407,
            bending_stiffness: 18.9,
            damping: 3.45,
            support_stiffness: 1.36e4,
            support_damping: 4.75,
            arm_mass: 0.074,
        },
        support: (0.295, 0.355),
        mode_cutoff: cutoff,
    };
    let force: Vec<f64> = (0..n)
        .map(|i| 15.0 * ds * if i == 0 || i == n - 1 { 0.5 } else { 1.0 })
        .collect();
    let mut p = Problem {
        lip,
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: (0..n).map(|i| 0.12 + i as f64 * ds).collect(),
        normal_force: NormalForce::Constant(force),
        omega: Schedule::Constant(2.36),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: Some(body),
        body_x0: vec![],
        body_v0: vec![],
    };
    let mut o = Options::rk4(0.2, 1e-5, 100.0);
    o.record = Some(vec![0]);
    for label in ["two-layer", "chain"] {
        if label == "chain" {
            p.body = None;
        }
        simulate(&p, &o)?;
        let t0 = Instant::now();
        let reps = 5;
        let mut modes = 0;
        for _ in 0..reps {
            modes = simulate(&p, &o)?.body_modes;
        }
        let ns = t0.elapsed().as_secs_f64() / reps as f64 / (2e4 * n as f64) * 1e9;
        println!("{label}: {ns:.2} ns per node-step ({modes} body modes, {n} nodes)");
    }
    Ok(())
}
