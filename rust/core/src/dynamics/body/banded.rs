//! Real symmetric pentadiagonal matrices (the body's stiffness scaled by its masses): the
//! Sturm count of eigenvalues below a shift, and solves with a shifted matrix for inverse
//! iteration. O(n) each.

/// A symmetric matrix of bandwidth 2 by its upper bands: `diag[i] = A[i][i]`,
/// `first[i] = A[i][i+1]`, `second[i] = A[i][i+2]` (trailing entries unused).
#[derive(Debug, Clone, PartialEq)]
pub struct SymBand {
    /// The diagonal.
    pub diag: Vec<f64>,
    /// The first superdiagonal.
    pub first: Vec<f64>,
    /// The second superdiagonal.
    pub second: Vec<f64>,
}

impl SymBand {
    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.diag.len()
    }

    /// Entry `A[i][j]` (zero outside the band).
    pub fn at(&self, i: usize, j: usize) -> f64 {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        match c - r {
            0 => self.diag[r],
            1 => self.first[r],
            2 => self.second[r],
            _ => 0.0,
        }
    }

    /// `A x`.
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n();
        for i in 0..n {
            let lo = i.saturating_sub(2);
            let hi = (i + 2).min(n - 1);
            out[i] = (lo..=hi).map(|j| self.at(i, j) * x[j]).sum();
        }
    }

    /// Gershgorin's interval `[lo, hi]` holding every eigenvalue.
    pub fn gershgorin(&self) -> (f64, f64) {
        let n = self.n();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let lo_j = i.saturating_sub(2);
            let hi_j = (i + 2).min(n - 1);
            let r: f64 = (lo_j..=hi_j)
                .filter(|&j| j != i)
                .map(|j| self.at(i, j).abs())
                .sum();
            lo = lo.min(self.diag[i] - r);
            hi = hi.max(self.diag[i] + r);
        }
        (lo, hi)
    }

    /// The largest entry's magnitude (a scale for tolerances).
    pub fn norm_max(&self) -> f64 {
        self.diag
            .iter()
            .chain(&self.first)
            .chain(&self.second)
            .fold(0.0, |m, v| m.max(v.abs()))
    }

    /// The number of eigenvalues below `sigma`: the negative pivots of the `L D L^T`
    /// factorisation of `A - sigma I` (Sylvester's law of inertia). A zero pivot is moved to
    /// `-tiny` (an eigenvalue at `sigma` itself counts as below).
    pub fn count_below(&self, sigma: f64, tiny: f64) -> usize {
        // Row i of L: l1 = L[i][i-1], l2 = L[i][i-2]; carried: d[i-1], d[i-2], L[i-1][i-2].
        let (mut d1, mut d2, mut l1_prev) = (1.0_f64, 1.0_f64, 0.0_f64);
        let mut count = 0;
        for i in 0..self.n() {
            let l2 = if i >= 2 { self.second[i - 2] / d2 } else { 0.0 };
            let l1 = if i >= 1 {
                (self.first[i - 1] - l2 * l1_prev * d2) / d1
            } else {
                0.0
            };
            let mut d = self.diag[i] - sigma - l1 * l1 * d1 - l2 * l2 * d2;
            if d == 0.0 || !d.is_finite() {
                d = -tiny;
            }
            count += usize::from(d < 0.0);
            d2 = d1;
            d1 = d;
            l1_prev = l1;
        }
        count
    }

    /// Solve `(A - sigma I) x = b` in place by Gaussian elimination with partial pivoting
    /// (band storage, as LAPACK's gbtrf/gbtrs); a zero pivot becomes `tiny` (inverse
    /// iteration shifts onto an eigenvalue on purpose).
    pub fn solve_shifted(&self, sigma: f64, b: &mut [f64], tiny: f64) {
        let n = self.n();
        // Row r of the working matrix holds columns r-2 ..= r+4 (after pivoting the upper
        // band grows by the lower bandwidth, 2): index c - r + 2 in 0..7.
        const W: usize = 7;
        let mut rows = vec![[0.0_f64; W]; n];
        for (r, row) in rows.iter_mut().enumerate() {
            for c in r.saturating_sub(2)..=(r + 2).min(n - 1) {
                row[c + 2 - r] = self.at(r, c) - if c == r { sigma } else { 0.0 };
            }
        }
        let get = |rows: &Vec<[f64; W]>, r: usize, c: usize| -> f64 {
            if c + 2 < r || c > r + 4 {
                0.0
            } else {
                rows[r][c + 2 - r]
            }
        };
        for k in 0..n {
            // Pivot among rows k..k+2 of column k.
            let last = (k + 2).min(n - 1);
            let p = (k..=last)
                .max_by(|&a, &b| get(&rows, a, k).abs().total_cmp(&get(&rows, b, k).abs()))
                .unwrap_or(k);
            if p != k {
                for c in k..=(k + 4).min(n - 1) {
                    let (a, bb) = (get(&rows, k, c), get(&rows, p, c));
                    rows[k][c + 2 - k] = bb;
                    rows[p][c + 2 - p] = a;
                }
                b.swap(k, p);
            }
            let mut piv = rows[k][2];
            if piv == 0.0 {
                piv = tiny;
                rows[k][2] = tiny;
            }
            for r in k + 1..=last {
                let f = get(&rows, r, k) / piv;
                if f == 0.0 {
                    continue;
                }
                rows[r][k + 2 - r] = 0.0;
                for c in k + 1..=(k + 4).min(n - 1) {
                    let v = get(&rows, k, c);
                    if v != 0.0 {
                        rows[r][c + 2 - r] -= f * v;
                    }
                }
                b[r] -= f * b[k];
            }
        }
        for k in (0..n).rev() {
            let mut s = b[k];
            for c in k + 1..=(k + 4).min(n - 1) {
                s -= get(&rows, k, c) * b[c];
            }
            b[k] = s / rows[k][2];
        }
    }
}
