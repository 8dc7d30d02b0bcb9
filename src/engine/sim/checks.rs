//! The stability checks of the step: each stops the run with an error that names the
//! time step, rather than letting a blown-up state produce numbers that look like results.

use super::Simulation;
use crate::error::{Error, Result};

impl Simulation {
    /// Non-finite positions or velocities (a NaN or infinity reaches every column within
    /// a few steps, so a sum over three of them finds it). The step runs it every 64
    /// steps; whatever writes the state out runs it first, so no NaN reaches a file.
    pub(crate) fn check_finite(&self) -> Result<()> {
        let h = &self.particles.hot;
        let s: f64 = h
            .pos
            .x
            .iter()
            .chain(&h.vel.x)
            .chain(&h.omega.x)
            .sum::<f64>()
            + h.pos.z.iter().chain(&h.vel.z).sum::<f64>()
            + h.pos.y.iter().chain(&h.vel.y).sum::<f64>();
        if s.is_finite() {
            Ok(())
        } else {
            Err(Error::Unstable(format!(
                "non-finite positions or velocities at step {} (t = {:.6e} s); the time step \
                 dt = {:.3e} s is most likely too large for the contact stiffness and speed",
                self.steps, self.time, self.config.dt
            )))
        }
    }

    /// An overlap beyond `config.max_overlap_ratio` of the smaller radius.
    pub(super) fn check_overlap(&self) -> Result<()> {
        if self.stats.max_overlap_ratio > self.config.max_overlap_ratio {
            return Err(Error::Unstable(format!(
                "overlap reached {:.3} of the smaller radius (limit {:.3}) at step {} \
                 (t = {:.6e} s): Hertz theory is not valid there; the time step dt = {:.3e} s \
                 is likely too large for the impact speed, or the imposed stress too high for \
                 the stiffness",
                self.stats.max_overlap_ratio,
                self.config.max_overlap_ratio,
                self.steps,
                self.time,
                self.config.dt
            )));
        }
        Ok(())
    }

    /// Energy grown beyond what was injected, relative to the run's energy scale.
    pub(super) fn check_energy(&self) -> Result<()> {
        let l = &self.ledger;
        let scale = l.initial_energy.abs() + l.work_in.abs() + l.dissipated() + 1e-300;
        let gain = self.energy_residual() / scale;
        if gain > self.config.max_energy_gain {
            return Err(Error::Unstable(format!(
                "energy grew by {:.3e} of the run's energy scale beyond what was injected \
                 (limit {:.3e}) at step {} (t = {:.6e} s); the time step dt = {:.3e} s is \
                 likely too large (fewer than ~10 steps per contact)",
                gain, self.config.max_energy_gain, self.steps, self.time, self.config.dt
            )));
        }
        Ok(())
    }
}
