//! Symmetric positive-definite banded matrices: assembly, Cholesky factorisation and solves in
//! O(n kd^2). This is the contact solver's hot path (half-bandwidth 3 for Hermite beams).
use crate::error::{Error, Result};

/// A symmetric band matrix of order `n` and half-bandwidth `kd`, lower band stored row by
/// row: `band[i * (kd + 1) + j]` holds `A[i][i - j]` for `j = 0..=kd` (entries with `i < j`
/// are zero padding). After [`SymBanded::factor`] the same storage holds the Cholesky factor.
#[derive(Debug, Clone, PartialEq)]
pub struct SymBanded {
    n: usize,
    kd: usize,
    band: Vec<f64>,
}

impl SymBanded {
    /// A zero matrix of order `n`, half-bandwidth `kd`.
    pub fn zeros(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            band: vec![0.0; n * (kd + 1)],
        }
    }

    pub fn order(&self) -> usize {
        self.n
    }

    pub fn half_bandwidth(&self) -> usize {
        self.kd
    }

    /// Entry `A[i][j]` (symmetric; zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.kd {
            0.0
        } else {
            self.band[i * (self.kd + 1) + (i - j)]
        }
    }

    /// Add `v` to `A[i][j]` (and so to `A[j][i]`); `|i - j|` must be within the band.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(i - j <= self.kd, "entry outside the band");
        self.band[i * (self.kd + 1) + (i - j)] += v;
    }

    /// Add `v` to the diagonal entry `A[i][i]`.
    pub fn add_diagonal(&mut self, i: usize, v: f64) {
        self.band[i * (self.kd + 1)] += v;
    }

    /// Overwrite this matrix with `other` (same shape), without allocating.
    pub fn copy_from(&mut self, other: &SymBanded) {
        self.band.copy_from_slice(&other.band);
    }

    /// `y = A x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let w = self.kd + 1;
        y.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.n {
            let row = &self.band[i * w..(i + 1) * w];
            y[i] += row[0] * x[i];
            for j in 1..=self.kd.min(i) {
                let a = row[j];
                y[i] += a * x[i - j];
                y[i - j] += a * x[i];
            }
        }
    }

    /// In-place Cholesky factorisation `A = L L^T`. Fails with the pivot's index and value if
    /// the matrix is not positive definite.
    pub fn factor(&mut self) -> Result<()> {
        let w = self.kd + 1;
        for i in 0..self.n {
            let j0 = i.saturating_sub(self.kd);
            for j in j0..=i {
                // A[i][j] - sum_k L[i][k] L[j][k], k from max(j0, j - kd) to j - 1.
                let mut sum = self.band[i * w + (i - j)];
                let k0 = j0.max(j.saturating_sub(self.kd));
                for k in k0..j {
                    sum -= self.band[i * w + (i - k)] * self.band[j * w + (j - k)];
                }
                if i == j {
                    if !(sum > 0.0) || !sum.is_finite() {
                        return Err(Error::NotPositiveDefinite {
                            pivot: i,
                            value: sum,
                        });
                    }
                    self.band[i * w] = sum.sqrt();
                } else {
                    self.band[i * w + (i - j)] = sum / self.band[j * w];
                }
            }
        }
        Ok(())
    }

    /// Solve `L L^T x = b` in place (`b` becomes `x`), after [`SymBanded::factor`].
    pub fn solve_factored(&self, b: &mut [f64]) {
        let w = self.kd + 1;
        for i in 0..self.n {
            let mut sum = b[i];
            for k in i.saturating_sub(self.kd)..i {
                sum -= self.band[i * w + (i - k)] * b[k];
            }
            b[i] = sum / self.band[i * w];
        }
        for i in (0..self.n).rev() {
            let mut sum = b[i];
            for k in (i + 1)..self.n.min(i + self.kd + 1) {
                sum -= self.band[k * w + (k - i)] * b[k];
            }
            b[i] = sum / self.band[i * w];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn random_spd(n: usize, kd: usize, seed: u64) -> (SymBanded, DMatrix<f64>) {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        let mut a = SymBanded::zeros(n, kd);
        let mut dense = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in i.saturating_sub(kd)..i {
                let v = next();
                a.add(i, j, v);
                dense[(i, j)] += v;
                dense[(j, i)] += v;
            }
            let d = 2.0 * kd as f64 + 1.0 + next();
            a.add_diagonal(i, d);
            dense[(i, i)] += d;
        }
        (a, dense)
    }

    #[test]
    fn solve_matches_dense_cholesky() {
        for &(n, kd) in &[(1, 0), (5, 1), (40, 3), (101, 5)] {
            let (mut a, dense) = random_spd(n, kd, 7 + n as u64);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut y = vec![0.0; n];
            a.mul_vec(&b, &mut y);
            let dy = &dense * DVector::from_column_slice(&b);
            for i in 0..n {
                assert!((y[i] - dy[i]).abs() < 1e-12, "matvec row {i}");
            }
            let expected = dense
                .clone()
                .cholesky()
                .unwrap()
                .solve(&DVector::from_column_slice(&b));
            a.factor().unwrap();
            let mut x = b.clone();
            a.solve_factored(&mut x);
            for i in 0..n {
                assert!((x[i] - expected[i]).abs() < 1e-12 * (1.0 + expected[i].abs()));
            }
        }
    }

    #[test]
    fn indefinite_matrix_is_reported_with_its_pivot() {
        let mut a = SymBanded::zeros(3, 1);
        a.add_diagonal(0, 1.0);
        a.add_diagonal(1, 1.0);
        a.add(1, 0, 2.0);
        a.add_diagonal(2, 1.0);
        match a.factor() {
            Err(Error::NotPositiveDefinite { pivot, value }) => {
                assert_eq!(pivot, 1);
                assert!((value + 3.0).abs() < 1e-12);
            }
            other => panic!("expected NotPositiveDefinite, got {other:?}"),
        }
    }
}
