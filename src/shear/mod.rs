//! Runs of the plane-shear cell: run profiles ([`profile`]), the run to a steady state
//! ([`run`]), the search for a target void ratio ([`target`]) and the benchmark scenes
//! ([`mod@bench`]), a cell as a LAMMPS data file ([`export`]), and the thread pool a run
//! executes in ([`threads`]).

pub mod bench;
pub mod export;
pub mod profile;
pub mod run;
pub mod target;
pub mod threads;

/// Sweeps: a profile's `[sweep]` lists of values, its points, their folders and the merge of
/// their results (`bagnold sweep`, `bagnold collect`).
pub mod sweep;
