//! Time a batch of 16 sweep designs (41 nodes, 0.5 s at dt = 1e-4 s, heel/centre/tip metrics
//! in the core, trajectories dropped) on 1 and 2 threads (wall time, best of 3):
//! `cargo run -p wiperrs-core --release --example sweep_speed`.
use std::time::Instant;

use wiperrs_core::{
    run_designs_with, BladeSpec, DesignPoint, Error, FrictionLaw, LipParams, Options, Schedule,
    ScreenKind, SweepOptions,
};

fn design(k: usize) -> DesignPoint {
    let n = 41;
    let blade = BladeSpec {
        length: 0.65,
        n_nodes: n,
        ei: 0.3,
        connector_length: 0.06,
        connector_stiffness_factor: 20.0,
        foundation_stiffness: 6000.0,
        ei_profile: None,
    };
    let ds = blade.spacing();
    let precurvature = (0..n)
        .map(|i| {
            let s = i as f64 * ds;
            let r = s.min(0.65 - s);
            0.9 + 23.0 * r * r / 2.0 / 0.3
        })
        .collect();
    DesignPoint {
        blade,
        precurvature,
        screen_kind: ScreenKind::Curvature,
        screen: vec![0.3 + 0.05 * k as f64; n],
        load: 15.0,
        attachment: 0.5,
        heel_radius: 0.1,
        lip: LipParams {
            mass: 0.15,
            stiffness: 1e4,
            damping: 2.0,
            coupling_stiffness: 0.05,
            coupling_damping: 0.0,
        },
        friction: FrictionLaw::makkar_reference(),
        omega: Schedule::Constant(1.0),
        options: Options::rk4(0.5, 1e-4, 2000.0),
        body: None,
    }
}

fn main() -> Result<(), Error> {
    let designs: Vec<DesignPoint> = (0..16).map(design).collect();
    let opts = SweepOptions {
        metrics: true,
        keep_trajectory: false,
        cancel: None,
    };
    let mut times = Vec::new();
    for threads in [1, 2] {
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t0 = Instant::now();
            let out = run_designs_with(&designs, Some(threads), &opts)?;
            best = best.min(t0.elapsed().as_secs_f64());
            if let Some(Err(e)) = out.into_iter().find(|o| o.is_err()) {
                return Err(e);
            }
        }
        println!("{threads} thread(s): {best:.3} s for 16 designs with metrics");
        times.push(best);
    }
    println!("speed-up on 2 threads: {:.2}x", times[0] / times[1]);
    Ok(())
}
