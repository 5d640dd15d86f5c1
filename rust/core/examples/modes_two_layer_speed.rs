//! Timing of the two-layer blade's linear stability at 308 nodes (the reference blade's
//! mesh): the 6 rightmost modes, and every eigenvalue (the dense solve), median of a few
//! runs. Run: `cargo run -p wiperrs-core --release --example modes_two_layer_speed`.
use std::time::Instant;

use wiperrs_core::{
    analyse_two_layer, Body, BodyParams, FrictionLaw, LipParams, ModesOptions, Sliding, Which,
};

fn main() -> Result<(), wiperrs_core::Error> {
    let n = 308;
    let length = 0.65;
    let ds = length / (n - 1) as f64;
    // The reference lip tip and body (wiperrs.reference), 15 N/m of contact.
    let lip = LipParams {
        mass: 2.6e-3,
        stiffness: 1e4,
        damping: 0.51,
        coupling_stiffness: 0.3375,
        coupling_damping: 1.72e-5,
    };
    let body = Body {
        params: BodyParams {
            mass: 0.1407,
            bending_stiffness: 18.88,
            damping: 3.453,
            support_stiffness: 1.362e4,
            support_damping: 4.746,
            arm_mass: 0.0739,
        },
        support: (0.295, 0.355),
        mode_cutoff: f64::INFINITY,
    };
    // Every body mode (the nodal body, banded) and the modes below 5 kHz (the reference's
    // `Body.mode_cutoff`, the model the integrators run).
    let bodies = [
        Body {
            mode_cutoff: 5e3,
            ..body
        },
        body,
    ];
    let radius: Vec<f64> = (0..n).map(|i| 0.12 + i as f64 * ds).collect();
    let force: Vec<f64> = (0..n)
        .map(|i| 15.0 * ds * if i == 0 || i == n - 1 { 0.5 } else { 1.0 })
        .collect();
    for (body, omega) in bodies.iter().flat_map(|b| [2.36, 1.5, 1.0].map(|w| (b, w))) {
        let problem = Sliding {
            lip,
            node_length: ds,
            law: FrictionLaw::makkar_reference(),
            radius: &radius,
            omega,
            normal_force: &force,
        };
        for (name, which, runs) in [
            ("6 rightmost", Which::Rightmost(6), 5),
            ("all", Which::All, 1),
        ] {
            let options = ModesOptions {
                which,
                shapes: true,
            };
            let mut times = Vec::new();
            let t = Instant::now();
            let s = analyse_two_layer(&problem, body, &options, None)?;
            times.push(t.elapsed().as_secs_f64());
            for _ in 1..runs {
                let t = Instant::now();
                analyse_two_layer(&problem, body, &options, None)?;
                times.push(t.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            println!(
                "cutoff {:6} Hz, omega {omega:4} rad/s, {name:11}: {:8.2} ms  solver {:?}, \
                 certified {}, sigma_max {:.4} 1/s at {:.4} Hz",
                body.mode_cutoff,
                1e3 * times[times.len() / 2],
                s.solver,
                s.certified,
                s.modes[0].growth_rate,
                s.modes[0].frequency
            );
        }
    }
    Ok(())
}
