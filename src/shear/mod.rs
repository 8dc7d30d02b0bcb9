//! Runs of the plane-shear cell: run profiles ([`profile`]), the run to a steady state
//! ([`run`]), the search for a target void ratio ([`target`]) and the benchmark scenes
//! ([`mod@bench`]), a cell as a LAMMPS data file ([`export`]), the thread pool a run
//! executes in ([`threads`]), checkpoints to resume a run from ([`checkpoint`], with the layout fingerprint of
//! [`schema`]); what a
//! run tells its caller while it runs ([`observe`]) and its snapshots for ParaView
//! ([`snapshot`]).

pub mod bench;
pub mod checkpoint;
pub mod export;
pub mod observe;
pub mod profile;
pub mod run;
pub mod schema;
pub mod snapshot;
pub mod target;
pub mod threads;
pub mod validity;

/// Sweeps: a profile's `[sweep]` lists of values, its points, their folders and the merge of
/// their results (`bagnold sweep`, `bagnold collect`).
pub mod sweep;
