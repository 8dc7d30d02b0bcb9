//! Runs of the plane-shear cell: run profiles ([`profile`]), the run to a steady state
//! ([`run`]), the search for a target void ratio ([`target`]) and the benchmark scenes
//! ([`mod@bench`]), a cell as a LAMMPS data file ([`export`]), and the thread pool a run
//! executes in ([`threads`]); sweeps of a profile's values ([`sweep`]).

pub mod bench;
pub mod export;
pub mod profile;
pub mod run;
pub mod sweep;
pub mod target;
pub mod threads;
