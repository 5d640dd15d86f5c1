//! Write the trajectories of the sweep-metrics test fixture (heel, centre and tip
//! displacements of two sweep designs) for `tests/data/sweep_metrics/reference.py` to compute
//! NumPy/SciPy reference metrics from:
//! `cargo run -p wiperrs-core --release --example metrics_fixture -- rust/core/tests/data/sweep_metrics`.
use std::fmt::Write as _;

use wiperrs_core::{
    run_design, BladeSpec, DesignPoint, Error, FrictionLaw, LipParams, Options, Schedule,
    ScreenKind,
};

fn design(t_end: f64, sample_rate: f64, damping: f64) -> DesignPoint {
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
    let mut options = Options::rk4(t_end, 1e-4, sample_rate);
    options.record = Some(vec![0, (n - 1) / 2, n - 1]);
    DesignPoint {
        blade,
        precurvature,
        screen_kind: ScreenKind::Curvature,
        screen: vec![0.5; n],
        load: 15.0,
        attachment: 0.5,
        heel_radius: 0.1,
        lip: LipParams {
            mass: 0.15,
            stiffness: 1e4,
            damping,
            coupling_stiffness: 0.05,
            coupling_damping: 0.0,
        },
        friction: FrictionLaw::makkar_reference(),
        omega: Schedule::Constant(1.0),
        options,
        body: None,
    }
}

fn main() -> Result<(), Error> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "rust/core/tests/data/sweep_metrics".into());
    for (name, d) in [
        ("damped", design(0.5, 2000.0, 12.0)),
        ("stick_slip", design(0.5, 2000.0, 2.0)),
        ("short", design(0.05, 2000.0, 0.2)),
    ] {
        let out = run_design(&d)?;
        let Some(tr) = out.trajectory else {
            return Err(Error::InvalidParameter {
                name: "trajectory",
                value: 0.0,
                allowed: "a kept trajectory",
            });
        };
        let mut text = format!(
            "# sample_rate {:?}\n# t heel centre tip (s, m)\n",
            d.options.sample_rate
        );
        for (j, t) in tr.t.iter().enumerate() {
            let row = &tr.x[3 * j..3 * j + 3];
            let _ = writeln!(text, "{t:?} {:?} {:?} {:?}", row[0], row[1], row[2]);
        }
        let path = format!("{dir}/{name}.txt");
        std::fs::write(&path, text).map_err(|_| Error::InvalidParameter {
            name: "output directory",
            value: 0.0,
            allowed: "a writable directory",
        })?;
        println!("wrote {path} ({} samples)", tr.t.len());
    }
    Ok(())
}
