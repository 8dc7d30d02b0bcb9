//! bagnold: a discrete-element (DEM) engine for granular shear flows.
//!
//! An embedding program needs only the items at this crate's root:
//! - **a simulation**, built in code from a particle store ([`Simulation::new`] with
//!   [`Particles`], [`Domain`], [`Material`]s, [`Wall`]s and a [`SimConfig`]) or as the
//!   seed paper's plane-shear cell ([`ShearCell`]) from a [`ShearCellSpec`] or a TOML
//!   profile ([`profile::load`], [`profile::parse`], then [`ShearCell::from_profile`]);
//! - **stepping**: [`Simulation::step`], [`Simulation::run`], [`ShearCell::run`],
//!   [`ShearCell::run_strain`], or a whole steady-state run ([`run_to_steady`], which
//!   returns a [`Summary`]);
//! - **the columns**, borrowed without a copy: positions, velocities, angular velocities,
//!   forces, torques, radii, masses, kinds and ids of [`Particles`] as `&[f64]` (and
//!   bytes via [`Particles::column_bytes`]);
//! - **measurements** of the measurement sphere ([`ShearCell::measure`], a [`Sample`]);
//! - **long runs**: a run's whole state is the cell and a [`RunState`];
//!   [`RunState::save`] writes both as a checkpoint and [`RunState::load`] reads them back,
//!   and [`run_from`] continues the run, bit for bit as one never stopped; its hook after
//!   each step can stop the run ([`Control::Stop`], e.g. to save it), and a
//!   [`RunObserver`] sees the cell after every step and a [`Progress`] (strain, speed, e
//!   and γ̇ with their errors, the expected stop and an ETA) every
//!   [`PROGRESS_EVERY_STEPS`] steps and each sample ([`run_observed`]);
//! - **changes between steps**: σn and V ([`ShearCell::set_sigma_n`],
//!   [`ShearCell::set_shear_velocity`]), particles added or removed with the neighbour
//!   list and the contact history kept right ([`Simulation::add_particles`],
//!   [`Simulation::remove_particles`]).
//!
//! ```
//! // The paper's 912-particle cell at 950 Pa, V = 3 m/s, d = 4 cm, from a profile's text.
//! let profile = bagnold::profile::parse(
//!     "[particles]\nd_m = 0.04\n[drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 3.0\n",
//!     &[],
//! )?;
//! let mut cell = bagnold::ShearCell::from_profile(&profile)?;
//! cell.run(10)?;
//! let x: &[f64] = cell.sim().particles().positions().x();
//! assert_eq!(x.len(), 912);
//! # Ok::<(), bagnold::Error>(())
//! ```
//!
//! Everything else (the kernel's records, the lane type, the neighbour grid, the history
//! columns, the paper's experiments) is internal: its modules are hidden from these docs
//! and may change. The pipeline and its reasons: `ARCHITECTURE.md`. Cargo features: `cli`
//! (the `bagnold` binary) and `charts` (PNG and SVG charts of `bagnold paper`), both on by
//! default; an embedding program builds with `default-features = false`.

#![deny(missing_docs)]

#[doc(hidden)]
pub mod engine;
#[doc(hidden)]
pub mod error;
#[doc(hidden)]
pub mod io;
#[doc(hidden)]
pub mod measure;
#[doc(hidden)]
pub mod paper;
#[doc(hidden)]
pub mod scene;
#[doc(hidden)]
pub mod shear;
#[doc(hidden)]
pub mod tradeoff;

pub use engine::contact::material::{Damping, DampingStiffness, Material};
pub use engine::contact::LawParts;
pub use engine::domain::Domain;
pub use engine::neighbor::HorizontalFlow;
pub use engine::sim::{
    ContactRecord, EnergyLedger, SimConfig, Simulation, StageTimes, StepStats, Wall,
};
pub use engine::simd::SimdPath;
pub use engine::store::{Kind, ParticleInit, Particles, Vec3Cols};
pub use error::{exit, Error, Result};
pub use measure::{MeasurementSphere, Sample, Snapshot, SpherePlacement};
pub use scene::shear_cell::{ShearCell, ShearCellSpec};
pub use shear::observe::{ExpectedStop, Progress, RunObserver, PROGRESS_EVERY_STEPS};
pub use shear::run::{
    run_from, run_observed, run_to_steady, Control, RunSettings, RunState, Summary,
};

/// TOML run profiles of the shear cell: [`load`](profile::load) a file or
/// [`parse`](profile::parse) a string (with `key.path=value` overrides), then
/// [`ShearCell::from_profile`].
pub mod profile {
    pub use crate::shear::profile::{
        folder_name, load, parse, CellSpec, DampingMode, DriveSpec, MaterialSpec, MeasureSpec,
        OutputSpec, ParticleSpec, PlatformLayer, PlatformSizes, Profile, ProfileError,
        SizeDistribution, TimeSpec,
    };
}

/// The shear cell's particle groups ([`Particles::groups`]).
pub mod group {
    pub use crate::scene::shear_cell::{BOTTOM, FLOW, TOP};
}
