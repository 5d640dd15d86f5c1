//! Binding of the design sweep: many designs as columns of arrays (one row per design), run
//! in one GIL-free call; each design comes back with its own result or its own error.
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use wiperrs_core::{
    BladeSpec, Body, BodyParams, DesignMetrics, DesignOutcome, DesignPoint, Error, FrictionLaw,
    LipParams, Options, Schedule, ScreenKind, SweepOptions,
};

use crate::convert::{slice1, slice2};
use crate::errors::{input_error, run_cancellable, to_pyerr};

/// The core's metrics of one design: `(p2p, rms, dominant_frequency, settling_time)`, the
/// first two at the heel, centre and tip (m), then Hz and s.
type Metrics = ([f64; 3], [f64; 3], f64, f64);

/// Per design: `(error, force, t, x, metrics)`. `error` is `None` on success, else
/// `(exception class name, message)` and the rest is `None`; `t` and `x` are there with
/// `keep_trajectory`, `metrics` with `metrics`.
type DesignReturn<'py> = (
    Option<(String, String)>,
    Option<Bound<'py, PyArray1<f64>>>,
    Option<Bound<'py, PyArray1<f64>>>,
    Option<Bound<'py, PyArray2<f64>>>,
    Option<Metrics>,
);

fn metrics_of(m: DesignMetrics) -> Metrics {
    (m.p2p, m.rms, m.dominant_frequency, m.settling_time)
}

fn column<'a>(arr: &'a PyReadonlyArray1<'_, f64>, name: &str, m: usize) -> PyResult<&'a [f64]> {
    let s = slice1(arr, name)?;
    if s.len() != m {
        return Err(input_error(format!(
            "{name} has length {}, expected {m}",
            s.len()
        )));
    }
    Ok(s)
}

/// The bodies' rows (m × 9), checked for shape.
fn body_rows<'a>(b: &'a PyReadonlyArray2<'_, f64>, m: usize) -> PyResult<&'a [f64]> {
    let (values, rows, cols) = slice2(b, "bodies")?;
    if rows != m || cols != 9 {
        return Err(input_error(format!(
            "bodies is {rows}×{cols}, expected {m}×9 (designs × mass, bending_stiffness, \
             damping, support_stiffness, support_damping, arm_mass, mode_cutoff, support start, \
             support end)"
        )));
    }
    Ok(values)
}

/// One design's body (a row of NaN: none); its values are checked when the design runs, so a
/// bad body fails its design alone.
fn body_of_row(r: &[f64]) -> Option<Body> {
    if r.iter().all(|v| v.is_nan()) {
        return None;
    }
    Some(Body {
        params: BodyParams {
            mass: r[0],
            bending_stiffness: r[1],
            damping: r[2],
            support_stiffness: r[3],
            support_damping: r[4],
            arm_mass: r[5],
        },
        mode_cutoff: r[6],
        support: (r[7], r[8]),
    })
}

/// Run designs: `blades` (m × 5: length, ei, connector_length, connector_stiffness_factor,
/// foundation_stiffness), `precurvature` and `screens` (m × n), `lips` (m × 5: mass,
/// stiffness, damping, coupling_stiffness, coupling_damping), one friction law per design,
/// and per-design scalars. `record` is the node list kept for every design (with
/// `keep_trajectory`); `metrics` computes each design's metrics in the core, right after its
/// run. `bodies` (m × 9: mass, bending_stiffness, damping, support_stiffness,
/// support_damping, arm_mass, mode_cutoff, support start, support end; a row of NaN: no body)
/// gives designs the body that carries the lip. Ctrl-C stops the batch: no new design starts,
/// running ones stop within milliseconds.
#[pyfunction]
#[pyo3(signature = (*, blades, precurvature, screen_kinds, screens, loads, attachments,
    heel_radii, lips, friction_kinds, friction_params, omegas, t_ends, dts, sample_rates,
    record, metrics=true, keep_trajectory=false, n_threads=None, ei_profiles=None,
    bodies=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_designs<'py>(
    py: Python<'py>,
    blades: PyReadonlyArray2<'py, f64>,
    precurvature: PyReadonlyArray2<'py, f64>,
    screen_kinds: Vec<String>,
    screens: PyReadonlyArray2<'py, f64>,
    loads: PyReadonlyArray1<'py, f64>,
    attachments: PyReadonlyArray1<'py, f64>,
    heel_radii: PyReadonlyArray1<'py, f64>,
    lips: PyReadonlyArray2<'py, f64>,
    friction_kinds: Vec<String>,
    friction_params: Vec<Vec<f64>>,
    omegas: PyReadonlyArray1<'py, f64>,
    t_ends: PyReadonlyArray1<'py, f64>,
    dts: PyReadonlyArray1<'py, f64>,
    sample_rates: PyReadonlyArray1<'py, f64>,
    record: Vec<usize>,
    metrics: bool,
    keep_trajectory: bool,
    n_threads: Option<usize>,
    ei_profiles: Option<PyReadonlyArray2<'py, f64>>,
    bodies: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Vec<DesignReturn<'py>>> {
    let (bl, m, bcols) = slice2(&blades, "blades")?;
    let (pre, pm, n) = slice2(&precurvature, "precurvature")?;
    let (scr, sm, sn) = slice2(&screens, "screens")?;
    let (lp, lm, lcols) = slice2(&lips, "lips")?;
    if bcols != 5 || lcols != 5 || pm != m || sm != m || lm != m || sn != n {
        return Err(input_error(format!(
            "design arrays disagree: blades {m}×{bcols} (×5), precurvature {pm}×{n}, \
             screens {sm}×{sn}, lips {lm}×{lcols} (×5)"
        )));
    }
    if screen_kinds.len() != m || friction_kinds.len() != m || friction_params.len() != m {
        return Err(input_error(format!(
            "screen_kinds, friction_kinds and friction_params need {m} entries, got {}, {}, {}",
            screen_kinds.len(),
            friction_kinds.len(),
            friction_params.len()
        )));
    }
    if n_threads == Some(0) {
        return Err(input_error(
            "n_threads = 0 is invalid: allowed >= 1 or None",
        ));
    }
    // Backbone EI per element (designs × elements), replacing the blades' scalar EI.
    let profiles = match &ei_profiles {
        Some(p) => {
            let (values, rows, cols) = slice2(p, "ei_profiles")?;
            if rows != m || cols + 1 != n {
                return Err(input_error(format!(
                    "ei_profiles is {rows}×{cols}, expected {m}×{} (designs × elements)",
                    n.saturating_sub(1)
                )));
            }
            Some(values)
        }
        None => None,
    };
    let bodies = match &bodies {
        Some(b) => Some(body_rows(b, m)?),
        None => None,
    };
    let loads = column(&loads, "loads", m)?;
    let attachments = column(&attachments, "attachments", m)?;
    let heel_radii = column(&heel_radii, "heel_radii", m)?;
    let omegas = column(&omegas, "omegas", m)?;
    let t_ends = column(&t_ends, "t_ends", m)?;
    let dts = column(&dts, "dts", m)?;
    let sample_rates = column(&sample_rates, "sample_rates", m)?;
    // Build every design; one that cannot be built keeps its error in its slot.
    let points: Vec<Result<DesignPoint, Error>> = (0..m)
        .map(|k| {
            let b = &bl[k * 5..(k + 1) * 5];
            let l = &lp[k * 5..(k + 1) * 5];
            let screen_kind = match screen_kinds[k].as_str() {
                "curvature" => ScreenKind::Curvature,
                "heights" => ScreenKind::Heights,
                other => {
                    return Err(Error::UnknownName {
                        name: "screen_kind",
                        got: other.to_string(),
                        allowed: "curvature, heights",
                    })
                }
            };
            let mut options = Options::rk4(t_ends[k], dts[k], sample_rates[k]);
            options.record = Some(record.clone());
            Ok(DesignPoint {
                blade: BladeSpec {
                    length: b[0],
                    n_nodes: n,
                    ei: b[1],
                    connector_length: b[2],
                    connector_stiffness_factor: b[3],
                    foundation_stiffness: b[4],
                    ei_profile: profiles.map(|p| p[k * (n - 1)..(k + 1) * (n - 1)].to_vec()),
                },
                precurvature: pre[k * n..(k + 1) * n].to_vec(),
                screen_kind,
                screen: scr[k * n..(k + 1) * n].to_vec(),
                load: loads[k],
                attachment: attachments[k],
                heel_radius: heel_radii[k],
                lip: LipParams {
                    mass: l[0],
                    stiffness: l[1],
                    damping: l[2],
                    coupling_stiffness: l[3],
                    coupling_damping: l[4],
                },
                friction: FrictionLaw::from_parts(&friction_kinds[k], &friction_params[k])?,
                omega: Schedule::Constant(omegas[k]),
                options,
                body: bodies.and_then(|b| body_of_row(&b[k * 9..(k + 1) * 9])),
            })
        })
        .collect();
    let ok: Vec<DesignPoint> = points
        .iter()
        .filter_map(|p| p.as_ref().ok())
        .cloned()
        .collect();
    let mut ran = run_cancellable(py, |cancel| {
        let options = SweepOptions {
            metrics,
            keep_trajectory,
            cancel: Some(cancel.clone()),
        };
        wiperrs_core::run_designs_with(&ok, n_threads, &options)
    })?
    .into_iter();
    let outcomes: Vec<Result<DesignOutcome, Error>> = points
        .into_iter()
        .map(|p| match p {
            Ok(_) => ran.next().unwrap_or(Err(Error::InvalidParameter {
                name: "designs",
                value: m as f64,
                allowed: "a result for every design (internal mismatch)",
            })),
            Err(e) => Err(e),
        })
        .collect();
    outcomes
        .into_iter()
        .map(|r| match r {
            Ok(o) => {
                let force = Some(o.contact.force.into_pyarray(py));
                let m = o.metrics.map(metrics_of);
                match o.trajectory {
                    Some(tr) => {
                        let shape = [tr.t.len(), tr.record.len()];
                        Ok((
                            None,
                            force,
                            Some(tr.t.into_pyarray(py)),
                            Some(tr.x.into_pyarray(py).reshape(shape)?),
                            m,
                        ))
                    }
                    None => Ok((None, force, None, None, m)),
                }
            }
            Err(e) => {
                let err = to_pyerr(e);
                let name = err.get_type(py).name()?.to_string();
                let msg = err.value(py).to_string();
                Ok((Some((name, msg)), None, None, None, None))
            }
        })
        .collect()
}
