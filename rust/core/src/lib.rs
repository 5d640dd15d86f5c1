//! wiperrs-core: the numerical core of wiperrs (no Python here).
#![deny(missing_docs)]
//!
//! The map of the crate, by domain:
//! - [`contact`]: the static contact of the blade on the screen (beam on a unilateral Winkler
//!   foundation), one screen or many in parallel;
//! - [`dynamics`]: the lip chain and the blade in motion (a body carrying the lip), the
//!   friction laws, the RK4 stability limit, the integrators and
//!   the linear stability of steady sliding ([`dynamics::modes`]);
//! - [`wipe`]: whole wipe cycles (motion with reversals, forces over the arc, chunked runs);
//! - [`sweep`]: many designs at once, contact then dynamics, in parallel, with per-design
//!   metrics ([`analysis`]: the Python side's peak-to-peak, RMS, settling time and spectra);
//! - [`kernels`]: instruction-set dispatch and SIMD lanes under the hot loops;
//! - [`error`], [`cancel`], [`alloc`] and [`parallel`]: the one error enum, cooperative
//!   cancellation, checked allocations, and running on a kept thread pool.
pub mod alloc;
pub mod analysis;
pub mod cancel;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod kernels;
pub mod parallel;
pub mod sweep;
pub mod wipe;

pub use cancel::Cancel;
pub use contact::{
    initial_gap, solve_contact, solve_contact_many, solve_contact_many_with, BladeSpec,
    ContactBatch, ContactGradient, ContactSolution, ContactSolver, ScreenKind, ScreenShape,
};
pub use dynamics::body::modal::{Keep, Modes};
pub use dynamics::body::{body_modes, Body, BodyParams, TwoLayerModel};
pub use dynamics::chain::{Chain, LipParams};
pub use dynamics::friction::FrictionLaw;
pub use dynamics::integrate::{
    output_layout, simulate, simulate_into, stability_limit, EnergyBalance, EnergyOutput, Method,
    NormalForce, Options, Output, OutputLayout, Problem, RunStats, Schedule, Trajectory,
    DEFAULT_MAX_STEPS, MAX_STEPS_LIMIT,
};
pub use dynamics::modes::{
    analyse, analyse_each, analyse_each_on_bodies, analyse_many, analyse_two_layer, analyse_with,
    find_onset, sensitivity, Mode, ModesOptions, Onset, Sensitivity, Sliding, SlidingCase, Solver,
    Stability, Which,
};
pub use dynamics::stability::StabilityLimit;
pub use dynamics::two_layer::{ModalBody, TwoLayer};
pub use error::{Error, Result};
pub use kernels::isa::Isa;
pub use sweep::{
    run_design, run_design_with, run_designs, run_designs_with, DesignMetrics, DesignOutcome,
    DesignPoint, SweepOptions,
};
pub use wipe::{
    ArcForces, FinishedStrokes, StrokeClock, WipeChunk, WipeIntegrator, WipeMotion, WipeOptions,
    WipeProblem, WipeReducer, WipeState, WipeStepper,
};
