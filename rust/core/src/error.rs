//! One error enum for the whole core; each variant carries the numbers that explain it.
use thiserror::Error;

pub type Result<T> = std::result::Result<T, Error>;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A scalar parameter outside its allowed range (or not finite).
    #[error("{name} = {value} is invalid: allowed {allowed}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// An array of the wrong length.
    #[error("{name} has length {got}, expected {expected}")]
    LengthMismatch {
        name: &'static str,
        got: usize,
        expected: usize,
    },
    /// The active-set iteration of the contact solve did not settle.
    #[error(
        "contact solve did not converge in {iterations} iterations \
         ({changed} nodes still changing contact state)"
    )]
    ContactNotConverged { iterations: usize, changed: usize },
    /// The screen cannot hold the blade: fewer than two nodes would carry load.
    #[error(
        "the blade cannot be held: {active} node(s) in contact after {iterations} iterations \
         (at least 2 are needed to balance the load)"
    )]
    BladeNotHeld { active: usize, iterations: usize },
    /// A banded factorisation met a non-positive pivot (the system is singular or indefinite).
    #[error("matrix not positive definite: pivot {pivot} is {value}")]
    NotPositiveDefinite { pivot: usize, value: f64 },
    /// One item of a batch failed; `index` says which.
    #[error("profile {index}: {source}")]
    InProfile { index: usize, source: Box<Error> },
}

/// Check that a scalar is finite and > 0.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            allowed: "a finite number > 0",
        })
    }
}

/// Check that a scalar is finite and >= 0.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            allowed: "a finite number >= 0",
        })
    }
}

/// Check that every element of a slice is finite and has the expected length.
pub(crate) fn check_finite_slice(name: &'static str, xs: &[f64], expected: usize) -> Result<()> {
    if xs.len() != expected {
        return Err(Error::LengthMismatch {
            name,
            got: xs.len(),
            expected,
        });
    }
    if let Some(&bad) = xs.iter().find(|x| !x.is_finite()) {
        return Err(Error::InvalidParameter {
            name,
            value: bad,
            allowed: "finite values",
        });
    }
    Ok(())
}
