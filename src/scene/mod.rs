//! Scenes: initial states and the boundary conditions that drive them.

pub mod gas;
pub mod shear_cell;
