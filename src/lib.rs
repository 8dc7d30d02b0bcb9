//! bagnold: a discrete-element engine for granular shear flows.
//!
//! The pipeline, one module per stage: [`store`] (structure-of-arrays particles),
//! [`neighbor`] (Morton-ordered cell grid and Verlet list), [`contact`] (the seed paper's
//! Hertz–Mindlin law, Eq. 1–3, and its damping calibration), [`integrator`] (velocity
//! Verlet), [`sim`] (the step), and the experiments built on them ([`collide`]).

pub mod bench;
pub mod collide;
pub mod contact;
pub mod domain;
pub mod error;
pub mod figures;
pub mod history;
pub mod integrator;
pub mod kernel;
pub mod material;
pub mod measure;
pub mod neighbor;
pub mod output;
pub mod paper;
pub mod profile;
pub mod real;
pub mod rng;
pub mod run;
pub mod scatter;
pub mod scene;
pub mod sim;
pub mod store;
pub mod target;

pub use error::{Error, Result};
