//! Time-dependent inputs: the conveyor speed `omega(t)` and the normal forces `N_i(t)`.
//!
//! Tables are interpolated linearly and held constant outside their time range (as
//! `numpy.interp`); a uniform grid (a sampled callable, from Python) likewise.
use crate::error::{check_finite_slice, Error, Result};

/// `omega(t)` in rad/s.
#[derive(Debug, Clone, PartialEq)]
pub enum Schedule {
    /// The same value for every t >= 0 (a step at t = 0 from rest).
    Constant(f64),
    /// Linear interpolation in a table of strictly increasing `times`.
    Table {
        /// Times (s), strictly increasing.
        times: Vec<f64>,
        /// One value per time.
        values: Vec<f64>,
    },
    /// Values at `t = j * spacing`, j = 0, 1, ..., linear in between.
    Uniform {
        /// Time between values (s), > 0.
        spacing: f64,
        /// The values at `j * spacing`.
        values: Vec<f64>,
    },
}

/// Check that `times` is finite, non-empty and strictly increasing.
pub(crate) fn check_times(name: &'static str, times: &[f64]) -> Result<()> {
    if times.is_empty() {
        return Err(Error::LengthMismatch {
            name,
            got: 0,
            expected: 1,
        });
    }
    check_finite_slice(name, times, times.len())?;
    for (i, w) in times.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err(Error::NotIncreasing {
                name,
                index: i + 1,
                value: w[1],
                previous: w[0],
            });
        }
    }
    Ok(())
}

/// Interval and weight of `t` in `times`: (i, w) with value = v[i] + w (v[i+1] - v[i]);
/// w = 0 at and beyond the ends.
#[inline]
pub(crate) fn locate(times: &[f64], t: f64) -> (usize, f64) {
    let last = times.len() - 1;
    if t <= times[0] {
        return (0, 0.0);
    }
    if t >= times[last] {
        return (last, 0.0);
    }
    // First index with times[j] > t; 1 <= j <= last here.
    let j = times.partition_point(|&s| s <= t);
    let i = j - 1;
    (i, (t - times[i]) / (times[j] - times[i]))
}

impl Schedule {
    /// Validate and build; `values` finite, `times` strictly increasing and as long as
    /// `values` (for a table), `spacing > 0` (for a grid).
    pub fn validate(&self) -> Result<()> {
        match self {
            Schedule::Constant(w) => {
                check_finite_slice("omega", std::slice::from_ref(w), 1)?;
            }
            Schedule::Table { times, values } => {
                check_times("omega times", times)?;
                check_finite_slice("omega values", values, times.len())?;
            }
            Schedule::Uniform { spacing, values } => {
                crate::error::check_positive("omega grid spacing", *spacing)?;
                if values.is_empty() {
                    return Err(Error::LengthMismatch {
                        name: "omega values",
                        got: 0,
                        expected: 1,
                    });
                }
                check_finite_slice("omega values", values, values.len())?;
            }
        }
        Ok(())
    }

    /// `omega(t)`.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Schedule::Constant(w) => *w,
            Schedule::Table { times, values } => {
                let (i, w) = locate(times, t);
                if w == 0.0 {
                    values[i]
                } else {
                    values[i] + w * (values[i + 1] - values[i])
                }
            }
            Schedule::Uniform { spacing, values } => {
                let last = values.len() - 1;
                let s = t / spacing;
                if s <= 0.0 {
                    return values[0];
                }
                if s >= last as f64 {
                    return values[last];
                }
                let j = s.round();
                // On a grid point (up to rounding of t): the sample itself.
                if (s - j).abs() <= 1e-9 {
                    return values[j as usize];
                }
                let i = s.floor();
                let w = s - i;
                let i = i as usize;
                values[i] + w * (values[i + 1] - values[i])
            }
        }
    }
}

/// The normal force on each node (N), constant or a time table.
#[derive(Debug, Clone, PartialEq)]
pub enum NormalForce {
    /// One value per node.
    Constant(Vec<f64>),
    /// `forces` row-major `[times.len(), n]`, linear in time.
    Table {
        /// Times (s), strictly increasing.
        times: Vec<f64>,
        /// Forces row-major `[times.len(), n]` (N).
        forces: Vec<f64>,
    },
}

impl NormalForce {
    /// Validate for `n` nodes: finite and >= 0, shapes matching.
    pub fn validate(&self, n: usize) -> Result<()> {
        let forces = match self {
            NormalForce::Constant(f) => {
                check_finite_slice("normal_force", f, n)?;
                f
            }
            NormalForce::Table { times, forces } => {
                check_times("normal_force times", times)?;
                check_finite_slice("normal_force", forces, times.len() * n)?;
                forces
            }
        };
        if let Some(&bad) = forces.iter().find(|&&f| f < 0.0) {
            return Err(Error::InvalidParameter {
                name: "normal_force",
                value: bad,
                allowed: "values >= 0 (zero where the lip has lifted)",
            });
        }
        Ok(())
    }

    /// The largest force over nodes and times.
    pub fn max(&self) -> f64 {
        let f = match self {
            NormalForce::Constant(f) => f,
            NormalForce::Table { forces, .. } => forces,
        };
        f.iter().copied().fold(0.0, f64::max)
    }

    /// Whether the forces change with time.
    pub fn is_constant(&self) -> bool {
        match self {
            NormalForce::Constant(_) => true,
            NormalForce::Table { times, .. } => times.len() == 1,
        }
    }

    /// Write `inv_mass[i] * N_i(t)` into `out` (length n): the force per unit mass of nodes
    /// of different masses.
    pub(crate) fn eval_per_node(&self, t: f64, inv_mass: &[f64], out: &mut [f64]) {
        let n = out.len();
        match self {
            NormalForce::Constant(f) => {
                for ((o, &fi), &s) in out.iter_mut().zip(f).zip(inv_mass) {
                    *o = s * fi;
                }
            }
            NormalForce::Table { times, forces } => {
                let (i, w) = locate(times, t);
                let row0 = &forces[i * n..(i + 1) * n];
                let row1 = if w == 0.0 {
                    row0
                } else {
                    &forces[(i + 1) * n..(i + 2) * n]
                };
                for (((o, &f0), &f1), &s) in out.iter_mut().zip(row0).zip(row1).zip(inv_mass) {
                    *o = if w == 0.0 {
                        s * f0
                    } else {
                        s * (f0 + w * (f1 - f0))
                    };
                }
            }
        }
    }

    /// The largest force on each node over the table's times (N).
    pub fn max_per_node(&self, n: usize) -> Vec<f64> {
        match self {
            NormalForce::Constant(f) => f.clone(),
            NormalForce::Table { forces, .. } => {
                let mut m = vec![0.0_f64; n];
                for row in forces.chunks_exact(n.max(1)) {
                    for (m, &f) in m.iter_mut().zip(row) {
                        *m = m.max(f);
                    }
                }
                m
            }
        }
    }

    /// Write `scale * N_i(t)` into `out` (length n).
    pub(crate) fn eval_into(&self, t: f64, scale: f64, out: &mut [f64]) {
        let n = out.len();
        match self {
            NormalForce::Constant(f) => {
                for (o, &fi) in out.iter_mut().zip(f) {
                    *o = scale * fi;
                }
            }
            NormalForce::Table { times, forces } => {
                let (i, w) = locate(times, t);
                let row0 = &forces[i * n..(i + 1) * n];
                if w == 0.0 {
                    for (o, &f0) in out.iter_mut().zip(row0) {
                        *o = scale * f0;
                    }
                } else {
                    let row1 = &forces[(i + 1) * n..(i + 2) * n];
                    for ((o, &f0), &f1) in out.iter_mut().zip(row0).zip(row1) {
                        *o = scale * (f0 + w * (f1 - f0));
                    }
                }
            }
        }
    }
}
