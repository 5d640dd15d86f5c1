//! The ode45 stepper of the two-layer blade (placeholder until written).
use crate::dynamics::two_layer::TwoLayer;
use crate::error::{Error, Result};

use super::super::{Prepared, Sink};

/// Run the whole interval; returns (accepted, rejected) steps.
pub(in crate::dynamics::integrate) fn run(
    _p: &Prepared<'_>,
    _tl: &TwoLayer,
    _sink: &mut Sink<'_>,
) -> Result<(usize, usize)> {
    Err(Error::InvalidParameter {
        name: "method",
        value: 1.0,
        allowed: "rk4 for a run with a body",
    })
}
