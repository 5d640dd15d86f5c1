//! Many stability analyses at once (growth-rate maps over design parameters, loads through a
//! wipe), in parallel on a kept thread pool. Each analysis is independent and deterministic,
//! and results come back in input order, so they are bit-identical whatever the thread count.
use rayon::prelude::*;

use super::{analyse, ModesOptions, Sliding, Stability};
use crate::cancel::Cancel;
use crate::dynamics::body::Body;
use crate::dynamics::chain::LipParams;
use crate::dynamics::friction::FrictionLaw;
use crate::error::{Error, Result};
use crate::parallel;

/// One steady sliding state, owning its arrays (see [`Sliding`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SlidingCase {
    /// Lip properties per unit length.
    pub lip: LipParams,
    /// Node length ds (m).
    pub node_length: f64,
    /// The friction law.
    pub law: FrictionLaw,
    /// Radius of each node (m).
    pub radius: Vec<f64>,
    /// Conveyor angular speed (rad/s).
    pub omega: f64,
    /// Normal force on each node (N).
    pub normal_force: Vec<f64>,
}

impl SlidingCase {
    /// The borrowed view [`analyse`] takes.
    pub fn as_sliding(&self) -> Sliding<'_> {
        Sliding {
            lip: self.lip,
            node_length: self.node_length,
            law: self.law,
            radius: &self.radius,
            omega: self.omega,
            normal_force: &self.normal_force,
        }
    }
}

/// [`analyse`] every case, in parallel on `threads` threads (rayon's global pool for
/// `None`). A failing case fails the batch with [`Error::InProfile`] naming it (the first in
/// input order); `cancel` stops it within one analysis.
pub fn analyse_many(
    cases: &[SlidingCase],
    options: &ModesOptions,
    threads: Option<usize>,
    cancel: Option<&Cancel>,
) -> Result<Vec<Stability>> {
    let run = || -> Vec<Result<Stability>> {
        cases
            .par_iter()
            .map(|case| analyse(&case.as_sliding(), options, cancel))
            .collect()
    };
    let results = parallel::with_threads(threads, run)?;
    let mut out = Vec::with_capacity(results.len());
    for (index, r) in results.into_iter().enumerate() {
        match r {
            Ok(s) => out.push(s),
            Err(e @ Error::Cancelled { .. }) => return Err(e),
            Err(e) => {
                return Err(Error::InProfile {
                    index,
                    source: Box::new(e),
                })
            }
        }
    }
    Ok(out)
}

/// As [`analyse_many`], with each case's own result: a case that fails keeps its error in its
/// slot and the others complete (a stability map over a design space where some points are
/// invalid). Bit-identical whatever the thread count. A raised `cancel` stops the batch.
pub fn analyse_each(
    cases: &[SlidingCase],
    options: &ModesOptions,
    threads: Option<usize>,
    cancel: Option<&Cancel>,
) -> Result<Vec<Result<Stability>>> {
    let run = || -> Vec<Result<Stability>> {
        cases
            .par_iter()
            .map(|case| analyse(&case.as_sliding(), options, cancel))
            .collect()
    };
    let results = parallel::with_threads(threads, run)?;
    if let Some(Err(e @ Error::Cancelled { .. })) = results
        .iter()
        .find(|r| matches!(r, Err(Error::Cancelled { .. })))
    {
        return Err(e.clone());
    }
    Ok(results)
}

/// As [`analyse_each`], each case on its body (`bodies` holds one for every case, or one for
/// all; `None` is the chain): [`super::analyse_two_layer`] where a case has a body, so a
/// batch without bodies gives exactly [`analyse_each`]'s results.
pub fn analyse_each_on_bodies(
    cases: &[SlidingCase],
    bodies: &[Option<Body>],
    options: &ModesOptions,
    threads: Option<usize>,
    cancel: Option<&Cancel>,
) -> Result<Vec<Result<Stability>>> {
    if !(bodies.len() == 1 || bodies.len() == cases.len()) {
        return Err(Error::LengthMismatch {
            name: "bodies",
            got: bodies.len(),
            expected: cases.len(),
        });
    }
    let body = |k: usize| bodies[k.min(bodies.len() - 1)].as_ref();
    let run = || -> Vec<Result<Stability>> {
        (0..cases.len())
            .into_par_iter()
            .map(|k| match body(k) {
                Some(b) => super::analyse_two_layer(&cases[k].as_sliding(), b, options, cancel),
                None => analyse(&cases[k].as_sliding(), options, cancel),
            })
            .collect()
    };
    let results = parallel::with_threads(threads, run)?;
    if let Some(Err(e @ Error::Cancelled { .. })) = results
        .iter()
        .find(|r| matches!(r, Err(Error::Cancelled { .. })))
    {
        return Err(e.clone());
    }
    Ok(results)
}
