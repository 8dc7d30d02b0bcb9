//! How many threads a run uses, and the pool the whole run executes in.
//!
//! Every parallel pass of the step (`rayon` joins and parallel iterators) runs on the pool
//! of the thread that calls it. Called from outside any pool, each pass hands its work to
//! rayon's global pool and blocks until it is done: futex waits and wake-ups every pass,
//! system time even on one thread. A run therefore executes inside a pool of its own
//! ([`run_in`]), where a pass on one thread runs inline and on two threads shares work
//! without leaving the pool.

use crate::error::{Error, Result};

/// From this many particles the default is every core; below it one thread. Measured on
/// the 2-core machine (the steady `seed-collisional` state tiled k × k, particle-steps per
/// second, 2 threads against 1, two runs each): 912 and 3 648 particles 0.8×–1.1×,
/// 8 208 0.9×, 14 592 0.8×, 32 832 1.25×; the tiled-100k bench scene 1.3×–1.5×.
pub const PARALLEL_FROM_PARTICLES: usize = 25_000;

/// The thread count a run of `particles` particles uses unless told otherwise.
pub fn default_threads(particles: usize) -> usize {
    if particles >= PARALLEL_FROM_PARTICLES {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        1
    }
}

/// A pool of `threads` threads (`field` names the option in the error).
pub fn pool(threads: usize, field: &str) -> Result<rayon::ThreadPool> {
    if threads == 0 {
        return Err(Error::invalid(field, 0, ">= 1 thread"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Config(format!("thread pool of {threads}: {e}")))
}

/// Run `f` inside a pool of `threads` threads (default: [`default_threads`] for
/// `particles`), so every pass of every step runs in that pool.
pub fn run_in<T: Send>(
    threads: Option<usize>,
    particles: usize,
    f: impl FnOnce() -> Result<T> + Send,
) -> Result<T> {
    let n = threads.unwrap_or_else(|| default_threads(particles));
    pool(n, "--threads")?.install(f)
}
