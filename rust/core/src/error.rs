//! One error enum for the whole core; each variant carries the numbers that explain it.
use thiserror::Error;

/// The core's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong in the core, with the numbers that explain it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A scalar parameter outside its allowed range (or not finite).
    #[error("{name} = {value} is invalid: allowed {allowed}")]
    InvalidParameter {
        /// The parameter's name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range or values.
        allowed: &'static str,
    },
    /// An array of the wrong length.
    #[error("{name} has length {got}, expected {expected}")]
    LengthMismatch {
        /// The parameter's name.
        name: &'static str,
        /// The length given.
        got: usize,
        /// The length needed.
        expected: usize,
    },
    /// The active-set iteration of the contact solve did not settle.
    #[error(
        "contact solve did not converge in {iterations} iterations \
         ({changed} nodes still changing contact state)"
    )]
    ContactNotConverged {
        /// Iterations made.
        iterations: usize,
        /// Nodes still changing state.
        changed: usize,
    },
    /// The screen cannot hold the blade: fewer than two nodes would carry load.
    #[error(
        "the blade cannot be held: {active} node(s) in contact after {iterations} iterations \
         (at least 2 are needed to balance the load)"
    )]
    BladeNotHeld {
        /// Nodes in contact.
        active: usize,
        /// Iterations made.
        iterations: usize,
    },
    /// A banded factorisation met a non-positive pivot (the system is singular or indefinite).
    #[error("matrix not positive definite: pivot {pivot} is {value}")]
    NotPositiveDefinite {
        /// Row of the bad pivot.
        pivot: usize,
        /// Its value.
        value: f64,
    },
    /// One item of a batch failed; `index` says which.
    #[error("profile {index}: {source}")]
    InProfile {
        /// Which item.
        index: usize,
        /// Its error.
        source: Box<Error>,
    },
    /// A name (method, friction law, ...) that is not one of the allowed ones.
    #[error("{name} {got:?} is unknown: allowed {allowed}")]
    UnknownName {
        /// The parameter's name.
        name: &'static str,
        /// The name given.
        got: String,
        /// The allowed range or values.
        allowed: &'static str,
    },
    /// A time table whose times do not increase.
    #[error(
        "{name}[{index}] = {value} is not after {name}[{}] = {previous}: \
         times must be strictly increasing", .index.saturating_sub(1)
    )]
    NotIncreasing {
        /// The parameter's name.
        name: &'static str,
        /// Position of the offending entry.
        index: usize,
        /// The value given.
        value: f64,
        /// The entry before it.
        previous: f64,
    },
    /// An index (e.g. of a node to record) outside `0..len`.
    #[error("{name}[{position}] = {index} is out of range: allowed 0 to {} ({len} nodes)", .len.saturating_sub(1))]
    IndexOutOfRange {
        /// The parameter's name.
        name: &'static str,
        /// Position in the index list.
        position: usize,
        /// The index given.
        index: usize,
        /// Number of nodes.
        len: usize,
    },
    /// The output sample interval is not a whole number of time steps.
    #[error(
        "sample_rate = {sample_rate} does not divide 1/dt = {}: one sample interval is \
         {steps_per_sample} steps of dt = {dt} s, it must be a whole number", 1.0 / .dt
    )]
    SampleRateMismatch {
        /// The time step (s).
        dt: f64,
        /// Output samples per second.
        sample_rate: f64,
        /// Steps per sample interval.
        steps_per_sample: f64,
    },
    /// A fixed time step beyond the estimated stability limit of RK4.
    #[error(
        "dt = {dt} s is beyond the estimated RK4 stability limit: the largest stable dt is \
         {dt_max:.6e} s (highest chain frequency {omega_max:.6e} rad/s, largest damping and \
         friction-slope rate {rate:.6e} 1/s); use dt <= {dt_max:.6e} s or method \"dopri5\""
    )]
    StepBeyondStability {
        /// The time step (s).
        dt: f64,
        /// The largest stable step (s).
        dt_max: f64,
        /// Highest chain frequency (rad/s).
        omega_max: f64,
        /// Largest damping and friction-slope rate (1/s).
        rate: f64,
    },
    /// The state of a run stopped being finite.
    #[error("the simulation became non-finite at t = {t} s, node {node} ({quantity} = {value})")]
    NonFinite {
        /// Time (s).
        t: f64,
        /// Lowest-index node that went bad.
        node: usize,
        /// Which quantity (x or v).
        quantity: &'static str,
        /// Its value.
        value: f64,
    },
    /// The adaptive integrator needed a step below its minimum 16 eps(t).
    #[error(
        "dopri5 step size {h:e} s fell to the minimum {h_min:e} s at t = {t} s: \
         the error tolerance cannot be met (the run is unstable or too stiff)"
    )]
    StepSizeTooSmall {
        /// Time reached (s).
        t: f64,
        /// The step size (s).
        h: f64,
        /// The minimum step (s).
        h_min: f64,
    },
    /// A long call stopped because its [`crate::cancel::Cancel`] token was raised (Ctrl-C).
    #[error("{what} was cancelled after {done} of {total}")]
    Cancelled {
        /// What stopped (and the unit of `done`/`total`, e.g. "simulate (steps)").
        what: &'static str,
        /// Work completed.
        done: u64,
        /// Work asked for.
        total: u64,
    },
    /// A buffer sized by the input would not fit in memory.
    #[error(
        "{what} would need {bytes:.4e} bytes, more than the {limit:.4e} bytes this process \
         may take (the machine's memory, its cgroup's limit, ulimit -v): {hint}"
    )]
    TooLarge {
        /// The buffer.
        what: &'static str,
        /// Bytes it would take.
        bytes: f64,
        /// The limit (bytes).
        limit: f64,
        /// How to make it smaller.
        hint: &'static str,
    },
    /// More threads asked for than the cap.
    #[error(
        "n_threads = {requested} is invalid: allowed 1 to {max} ({per_core} per core, {cores} cores)"
    )]
    ThreadCount {
        /// Threads asked for.
        requested: usize,
        /// The cap.
        max: usize,
        /// Threads allowed per core.
        per_core: usize,
        /// Cores of this machine.
        cores: usize,
    },
    /// A contact solution that fails its own force or moment balance: refused, never returned.
    #[error(
        "contact solution violates its balance: sum of forces {force_sum} N for a load of \
         {load} N, moment about the heel {moment_sum} N m against {moment_expected} N m \
         (relative tolerance {tolerance:e})"
    )]
    BalanceViolated {
        /// Sum of the nodal contact forces (N).
        force_sum: f64,
        /// The arm load (N).
        load: f64,
        /// Sum of force times position from the heel (N m).
        moment_sum: f64,
        /// Load times the attachment's position (N m).
        moment_expected: f64,
        /// Tolerance, relative to the load and to load times length.
        tolerance: f64,
    },
    /// A gradient asked of a contact solver for a solution it did not just produce.
    #[error(
        "contact gradient: {reason}; solve with this solver and pass the solution it returned, \
         before the next solve"
    )]
    GradientUnavailable {
        /// Why the solver cannot differentiate this solution.
        reason: &'static str,
    },
    /// The eigenvalues of the linearised chain could not be found.
    #[error(
        "the eigenvalues of the {nodes}-node chain could not be found: {reason} \
         ({found} of {expected} eigenvalues)"
    )]
    EigenSolveFailed {
        /// Nodes of the chain.
        nodes: usize,
        /// What failed.
        reason: &'static str,
        /// Eigenvalues found.
        found: usize,
        /// Eigenvalues expected (2 per node).
        expected: usize,
    },
    /// A root finder was given a bracket whose ends do not straddle the root.
    #[error(
        "{name} in [{lo}, {hi}] does not bracket a root: the function is {f_lo} and {f_hi} \
         at the ends (they must differ in sign)"
    )]
    NoSignChange {
        /// The parameter searched.
        name: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Value at the lower end.
        f_lo: f64,
        /// Value at the upper end.
        f_hi: f64,
    },
    /// A fixed-step run longer than `max_steps`, refused before it starts.
    #[error(
        "{what} would take {steps:.6e} steps of dt, more than max_steps = {max_steps}: \
         shorten t_end, use a larger dt (up to the stability limit) or raise max_steps"
    )]
    TooManySteps {
        /// What was refused (e.g. "simulate (rk4)").
        what: &'static str,
        /// Steps the run would take (t_end / dt).
        steps: f64,
        /// The cap (`Options::max_steps`).
        max_steps: u64,
    },
    /// The adaptive integrator reached `max_steps` before the end time.
    #[error(
        "dopri5 stopped at t = {t} s of t_end = {t_end} s after {steps} steps ({rejected} \
         rejected; max_steps = {max_steps}): the lip is too stiff for these tolerances; loosen \
         rtol/atol, make the lip less stiff, use method \"rk4\" (fixed step, checked against \
         its stability limit), or raise max_steps"
    )]
    StepLimit {
        /// Time reached (s).
        t: f64,
        /// End time asked for (s).
        t_end: f64,
        /// Steps taken (accepted + rejected).
        steps: u64,
        /// Of which rejected.
        rejected: u64,
        /// The cap (`Options::max_steps`).
        max_steps: u64,
    },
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
