//! Per-stroke statistics of each recorded node, streamed sample by sample: the mean, the RMS
//! about the stroke mean and the peak-to-peak displacement of every finished stroke.
//!
//! A stroke runs from one reversal (included) to the next (excluded): stroke `k` holds the
//! samples with `2 c + (r >= t_outer) == k`, `r = t mod T`, `c = (t - r) / T`. Sums are taken about the stroke's
//! first sample (a small vibration about a large quasi-static deflection keeps its digits)
//! and added one sample after another, so the result does not depend on how the samples are
//! cut into chunks: the same bits as the Python accumulator it replaces (`numpy.cumsum` along
//! time is sequential too).
use crate::error::{Error, Result};

/// Where the reversals fall: the period and the time of the outer reversal within it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeClock {
    /// Period of one cycle (s).
    pub period: f64,
    /// Time of the outer reversal within a cycle (s).
    pub outer: f64,
}

impl StrokeClock {
    /// The stroke holding time `t >= 0`.
    pub fn index(&self, t: f64) -> i64 {
        // `%` is fmod: exact, and for t >= 0 NumPy's `np.mod`. The cycle count comes from
        // the same remainder (`t - r` is a whole number of periods), not from a separately
        // rounded `floor(t / T)`: the two disagreed just below a reversal (t / T rounding up
        // to the next whole number while t mod T is nearly T), which numbered a sample two
        // strokes ahead and then one back.
        let r = t % self.period;
        let cycles = ((t - r) / self.period).round();
        2 * cycles as i64 + i64::from(r >= self.outer)
    }

    /// `(t_start, t_end, direction)` of stroke `k` (s, s, +1 outward / -1 return).
    pub fn times(&self, k: i64) -> (f64, f64, i64) {
        let start = |j: i64| {
            let base = (j.div_euclid(2)) as f64 * self.period;
            if j % 2 == 1 {
                base + self.outer
            } else {
                base
            }
        };
        (start(k), start(k + 1), if k % 2 == 0 { 1 } else { -1 })
    }
}

/// The strokes a block of samples finished, one row per stroke (`mean`, `rms`, `p2p`
/// row-major `[len, columns]`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FinishedStrokes {
    /// Stroke numbers (0 = the first, from `t = 0`).
    pub index: Vec<i64>,
    /// Samples in each.
    pub samples: Vec<i64>,
    /// Reversal time opening each (s).
    pub t_start: Vec<f64>,
    /// Reversal time closing each (s).
    pub t_end: Vec<f64>,
    /// +1 on the outward stroke, -1 on the return.
    pub direction: Vec<i64>,
    /// Mean displacement per stroke and column (m).
    pub mean: Vec<f64>,
    /// RMS about the stroke mean (m).
    pub rms: Vec<f64>,
    /// Peak-to-peak displacement (m).
    pub p2p: Vec<f64>,
}

impl FinishedStrokes {
    /// Number of strokes.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
}

/// The running sums of the stroke in progress (its state is exact: a checkpoint restores it).
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeAccumulator {
    clock: StrokeClock,
    columns: usize,
    /// The stroke in progress (-1 before the first sample).
    pub current: i64,
    /// Its samples so far.
    pub count: u64,
    /// Its first sample, the origin of the sums.
    pub shift: Vec<f64>,
    /// Sum of `x - shift`.
    pub s1: Vec<f64>,
    /// Sum of `(x - shift)^2`.
    pub s2: Vec<f64>,
    /// Running minimum of `x`.
    pub lo: Vec<f64>,
    /// Running maximum of `x`.
    pub hi: Vec<f64>,
}

impl StrokeAccumulator {
    /// An accumulator of `columns` columns that has seen nothing.
    pub fn new(clock: StrokeClock, columns: usize) -> Result<StrokeAccumulator> {
        if !(clock.period.is_finite() && clock.period > 0.0) {
            return Err(Error::InvalidParameter {
                name: "stroke period",
                value: clock.period,
                allowed: "a finite number > 0 (s)",
            });
        }
        if !(clock.outer > 0.0 && clock.outer < clock.period) {
            return Err(Error::InvalidParameter {
                name: "outer reversal time",
                value: clock.outer,
                allowed: "inside (0, period) s",
            });
        }
        Ok(StrokeAccumulator {
            clock,
            columns,
            current: -1,
            count: 0,
            shift: vec![0.0; columns],
            s1: vec![0.0; columns],
            s2: vec![0.0; columns],
            lo: vec![f64::INFINITY; columns],
            hi: vec![f64::NEG_INFINITY; columns],
        })
    }

    /// Restore a saved state (`current`, `count` and the five column vectors).
    pub fn restore(&mut self, current: i64, count: u64, vectors: [&[f64]; 5]) -> Result<()> {
        const NAMES: [&str; 5] = ["shift", "s1", "s2", "lo", "hi"];
        for (v, name) in vectors.iter().zip(NAMES) {
            if v.len() != self.columns {
                return Err(Error::LengthMismatch {
                    name,
                    got: v.len(),
                    expected: self.columns,
                });
            }
        }
        self.current = current;
        self.count = count;
        let [shift, s1, s2, lo, hi] = vectors;
        self.shift = shift.to_vec();
        self.s1 = s1.to_vec();
        self.s2 = s2.to_vec();
        self.lo = lo.to_vec();
        self.hi = hi.to_vec();
        Ok(())
    }

    /// The clock it counts strokes with.
    pub fn clock(&self) -> StrokeClock {
        self.clock
    }

    fn finish_into(&self, out: &mut FinishedStrokes) {
        let n = self.count as f64;
        for c in 0..self.columns {
            let m1 = self.s1[c] / n;
            let var = (self.s2[c] / n - m1 * m1).max(0.0);
            out.mean.push(self.shift[c] + m1);
            out.rms.push(var.sqrt());
            out.p2p.push(self.hi[c] - self.lo[c]);
        }
        let (t0, t1, dir) = self.clock.times(self.current);
        out.index.push(self.current);
        out.samples.push(self.count as i64);
        out.t_start.push(t0);
        out.t_end.push(t1);
        out.direction.push(dir);
    }

    fn open(&mut self, k: i64, row: &[f64]) {
        self.current = k;
        self.count = 0;
        self.shift.copy_from_slice(row);
        self.s1.fill(0.0);
        self.s2.fill(0.0);
        self.lo.fill(f64::INFINITY);
        self.hi.fill(f64::NEG_INFINITY);
    }

    /// Add samples (`t` increasing, `x` row-major `[t.len(), columns]`) and append the
    /// strokes they finished to `out`.
    pub fn update(&mut self, t: &[f64], x: &[f64], out: &mut FinishedStrokes) {
        let cols = self.columns;
        for (j, &tj) in t.iter().enumerate() {
            let row = &x[j * cols..(j + 1) * cols];
            let k = self.clock.index(tj);
            if k != self.current {
                if self.count > 0 {
                    self.finish_into(out);
                }
                self.open(k, row);
            }
            for c in 0..cols {
                let d = row[c] - self.shift[c];
                self.s1[c] += d;
                self.s2[c] += d * d;
                self.lo[c] = self.lo[c].min(row[c]);
                self.hi[c] = self.hi[c].max(row[c]);
            }
            self.count += 1;
        }
    }
}
