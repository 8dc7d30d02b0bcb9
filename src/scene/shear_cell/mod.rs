//! The seed paper's plane-shear cell (its §2 and Figure 1).
//!
//! A box periodic in x and y, Lx × Ly, between two platforms of particles:
//! - the bottom platform (the paper's red particles, group [`BOTTOM`]) is kinematic and
//!   moves only horizontally, in −x, at the prescribed shear velocity V, without rotation;
//! - the top platform (green, group [`TOP`]) is one rigid body moving only in z, driven by
//!   a servo so that the vertical stress it feels equals the target σn;
//! - the flow particles (group [`FLOW`]) between them; no gravity (after Da Cruz et al.
//!   2005, as the paper).
//!
//! Each platform is one layer of particles of the flow's size distribution on a square
//! lattice of spacing ≈ d (jittered in the plane for `random` layers), which makes the
//! platforms bumpy. The flow starts as a random sequential packing at a low solid
//! fraction with a linear velocity profile; the servo then closes the cell.
//!
//!
//! Files: [`spec`] (what defines a run), `build` (the initial state: platforms and a
//! random packing), [`servo`] (the lid and the step), `copies` (tiled and rescaled
//! copies of a running cell), `drive` (changing V mid-run).

mod build;
mod copies;
mod drive;
mod packing;
pub mod servo;
pub mod spec;

pub use spec::ShearCellSpec;

use crate::engine::sim::Simulation;
use crate::error::Result;

pub const FLOW: u16 = 0;
pub const BOTTOM: u16 = 1;
pub const TOP: u16 = 2;

/// The running cell: the simulation plus the platforms' state and the servo.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ShearCell {
    pub sim: Simulation,
    pub spec: ShearCellSpec,
    pub lx: f64,
    pub ly: f64,
    /// z of the bottom and top platform centre planes.
    pub bottom_z: f64,
    pub lid_z: f64,
    pub lid_velocity: f64,
    /// Lid mass (kg), damping (N s/m) and speed limit (m/s).
    pub lid_mass: f64,
    pub lid_damping: f64,
    pub servo_w_max: f64,
    /// Stress the lid felt in the last step (Pa), vertical force over area.
    pub lid_stress_pa: f64,
    /// Accumulated nominal shear strain ∫ V/h dt.
    pub strain: f64,
    pub target_sigma_pa: f64,
    /// ∫ σ_lid dt since the start (Pa s): its differences give exact time averages of the
    /// stress the lid felt, every step counted.
    pub lid_stress_integral: f64,
    /// Scratch: indices of the lid's particles in the current order, refreshed each step.
    #[serde(skip)]
    lid: Vec<u32>,
}

impl ShearCell {
    pub fn area(&self) -> f64 {
        self.lx * self.ly
    }

    /// Platform-to-platform distance (centre planes).
    pub fn height(&self) -> f64 {
        self.lid_z - self.bottom_z
    }

    /// Run until the nominal strain has grown by `strain`.
    pub fn run_strain(&mut self, strain: f64) -> Result<()> {
        let end = self.strain + strain;
        while self.strain < end {
            self.step()?;
        }
        Ok(())
    }

    pub fn run(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh cell (no contact history yet) rescaled by an exact power of two runs the
    /// same trajectory, scaled: positions ×s and velocities equal, bitwise.
    #[test]
    fn rescaled_by_a_power_of_two_is_the_same_run() {
        let mut a = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
        let mut b = a.rescaled(0.01).unwrap();
        assert_eq!(b.spec.d_m, 0.01);
        a.run(300).unwrap();
        b.run(300).unwrap();
        let (pa, pb) = (&a.sim.particles, &b.sim.particles);
        assert_eq!(pa.len(), pb.len());
        for i in 0..pa.len() {
            let (xa, xb) = (pa.hot.pos.get(i), pb.hot.pos.get(i));
            let (va, vb) = (pa.hot.vel.get(i), pb.hot.vel.get(i));
            for k in 0..3 {
                assert_eq!((xa[k] * 0.25).to_bits(), xb[k].to_bits(), "particle {i}");
                assert_eq!(va[k].to_bits(), vb[k].to_bits(), "particle {i}");
            }
        }
        assert_eq!((a.lid_z * 0.25).to_bits(), b.lid_z.to_bits());
        assert_eq!(a.strain.to_bits(), b.strain.to_bits());
    }

    #[test]
    fn rescaled_rejects_a_bad_diameter() {
        let a = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
        let e = a.rescaled(-1.0).unwrap_err().to_string();
        assert!(e.contains("particles.d_m"), "{e}");
    }
}
