//! The largest lip travel of each recorded node over a run, streamed: `max |x - y|`, the lip
//! tip's travel on what carries it (the body `y` with one, a fixed body `y = 0` for the
//! paper's chain). The flip-over validity limit applies to it. A maximum does not depend on
//! how the samples are cut into chunks, and its state (one value per column) is exact.
use crate::error::{Error, Result};

/// The running maximum of `|x - y|` per column.
#[derive(Debug, Clone, PartialEq)]
pub struct TravelAccumulator {
    /// The largest travel so far per column (m; 0 before the first sample).
    pub max: Vec<f64>,
}

impl TravelAccumulator {
    /// An accumulator of `columns` columns that has seen nothing.
    pub fn new(columns: usize) -> TravelAccumulator {
        TravelAccumulator {
            max: vec![0.0; columns],
        }
    }

    /// Restore a saved state (one value per column, finite and >= 0).
    pub fn restore(&mut self, max: &[f64]) -> Result<()> {
        if max.len() != self.max.len() {
            return Err(Error::LengthMismatch {
                name: "travel max",
                got: max.len(),
                expected: self.max.len(),
            });
        }
        if let Some(&bad) = max.iter().find(|m| !(m.is_finite() && **m >= 0.0)) {
            return Err(Error::InvalidParameter {
                name: "travel max",
                value: bad,
                allowed: "finite values >= 0 (m)",
            });
        }
        self.max.copy_from_slice(max);
        Ok(())
    }

    /// Add samples `x` (row-major `[rows, columns]`) of the lip and `body` (the same layout;
    /// `None`: a fixed body).
    pub fn update(&mut self, x: &[f64], body: Option<&[f64]>) {
        let cols = self.max.len();
        if cols == 0 {
            return;
        }
        match body {
            Some(y) => {
                for (row, yrow) in x.chunks_exact(cols).zip(y.chunks_exact(cols)) {
                    for ((m, &xi), &yi) in self.max.iter_mut().zip(row).zip(yrow) {
                        *m = m.max((xi - yi).abs());
                    }
                }
            }
            None => {
                for row in x.chunks_exact(cols) {
                    for (m, &xi) in self.max.iter_mut().zip(row) {
                        *m = m.max(xi.abs());
                    }
                }
            }
        }
    }
}
