//! wiperrs-core: the numerical core of wiperrs (no Python here).
pub mod error;
pub use error::{Error, Result};
pub mod banded;
pub mod batch;
pub mod contact;
pub mod parallel;
pub mod profile;
pub mod sweep;

pub use batch::{solve_contact_many, ContactBatch, ScreenKind};
pub use contact::{solve_contact, BladeSpec, ContactSolution, ContactSolver};
pub use profile::{initial_gap, ScreenShape};
pub use sweep::{run_design, run_designs, DesignOutcome, DesignPoint};
pub mod chain;
pub mod friction;
pub mod integrate;
pub mod isa;
pub(crate) mod lanes;
pub mod simd_math;
pub mod stability;

pub use chain::{Chain, LipParams};
pub use friction::FrictionLaw;
pub use integrate::{
    simulate, stability_limit, EnergyBalance, Method, NormalForce, Options, Problem, Schedule,
    Trajectory,
};
pub use isa::Isa;
pub use stability::StabilityLimit;
pub mod wipe;
pub use wipe::{
    ArcForces, WipeChunk, WipeIntegrator, WipeMotion, WipeOptions, WipeProblem, WipeState,
};
