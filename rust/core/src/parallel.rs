//! Running a parallel job on rayon's global pool or on a pool of a given size.
use crate::error::{Error, Result};

/// Run `job` on rayon's global pool (`threads = None`) or a fresh pool of `threads` threads.
/// The result never depends on the pool: callers split work into independent items.
pub fn with_threads<T: Send>(threads: Option<usize>, job: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(job()),
        Some(k) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(k.max(1))
                .build()
                .map_err(|_| Error::InvalidParameter {
                    name: "n_threads",
                    value: k as f64,
                    allowed: "a thread count the system can start",
                })?;
            Ok(pool.install(job))
        }
    }
}
