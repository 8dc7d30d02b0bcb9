//! Scenes: initial states and the boundary conditions that drive them: the plane-shear
//! cell of the seed paper ([`shear_cell`]), a periodic gas ([`gas`]) and one binary impact
//! ([`impact`]).

pub mod gas;
pub mod impact;
pub mod shear_cell;
