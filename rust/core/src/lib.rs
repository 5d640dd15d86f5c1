//! wiperrs-core: the numerical core of wiperrs (no Python here).
pub mod error;
pub use error::{Error, Result};
