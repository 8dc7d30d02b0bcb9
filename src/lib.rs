//! bagnold: a discrete-element engine for granular shear flows.
//!
//! The pipeline, from the bottom up (each layer uses only the ones above it in this list;
//! `ARCHITECTURE.md` has the map):
//! - [`engine`]: the DEM core: [`engine::store`] (structure-of-arrays particles),
//!   [`engine::neighbor`] (Morton-ordered cell grid and Verlet list), [`engine::contact`]
//!   (materials and the seed paper's Hertz–Mindlin law, Eq. 1–3), [`engine::kernel`] (the
//!   pair loop: filter, force, scatter), [`engine::integrator`] (velocity Verlet) and
//!   [`engine::sim`] (the step);
//! - [`scene`]: what is simulated: the plane-shear cell with its platforms and servo, a
//!   periodic gas, a binary impact;
//! - [`measure`]: the measurement sphere, stresses, the velocity gradient, batch means;
//! - [`shear`]: runs of the shear cell: profiles, the steady-state run, the void-ratio
//!   target, the benchmark scenes;
//! - [`paper`]: the seed paper's experiments, its report and charts.
//!
//! [`error`] and [`io`] serve every layer.

pub mod engine;
pub mod error;
pub mod io;
pub mod measure;
pub mod paper;
pub mod scene;
pub mod shear;

pub use error::{Error, Result};
