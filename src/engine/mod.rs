//! The DEM core, independent of any scene: particles, the box, the neighbour list, the
//! contact law, the pair kernel, the integrator and the step that ties them together.
//!
//! Layers, each using only those before it: [`real`] and [`simd`], [`domain`], [`store`], [`rng`] →
//! [`contact`] → [`neighbor`] → [`history`] → [`kernel`] → [`integrator`] → [`sim`].

pub mod contact;
pub mod domain;
pub mod history;
pub mod integrator;
pub mod kernel;
pub mod neighbor;
pub mod real;
pub mod rng;
pub mod sim;
pub mod simd;
pub mod store;
