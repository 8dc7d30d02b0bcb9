//! The stability checks of the step: each stops the run with an error that names the
//! time step, rather than letting a blown-up state produce numbers that look like results.

use super::Simulation;
use crate::error::{Error, Result};

impl Simulation {
    /// Non-finite positions, velocities or spins (a NaN or infinity reaches every column
    /// within a few steps). The step runs it every 64 steps; whatever writes the state
    /// out runs it first, so no NaN reaches a file. Each value is tested (x · 0 is 0
    /// exactly when x is finite), in lanes of 8 and, from `parallel_min` particles, one
    /// column per task.
    pub(crate) fn check_finite(&self) -> Result<()> {
        let h = &self.particles.hot;
        let finite = |col: &&[f64]| {
            let mut acc = [0.0f64; 8];
            let blocks = col.chunks_exact(8);
            let rest = blocks.remainder();
            for b in blocks {
                for l in 0..8 {
                    acc[l] += b[l] * 0.0;
                }
            }
            acc.iter().chain(rest).all(|a| a * 0.0 == 0.0)
        };
        let cols: Vec<&[f64]> = [&h.pos, &h.vel, &h.omega]
            .into_iter()
            .flat_map(|v| v.cols())
            .collect();
        let ok = if self.particles.len() >= self.config.parallel_min {
            use rayon::prelude::*;
            cols.par_iter().all(finite)
        } else {
            cols.iter().all(finite)
        };
        if ok {
            Ok(())
        } else {
            Err(Error::Unstable(format!(
                "non-finite positions, velocities or spins at step {} (t = {:.6e} s); the time step \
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

#[cfg(test)]
mod tests {
    use crate::engine::contact::material::Material;
    use crate::engine::domain::Domain;
    use crate::engine::sim::{SimConfig, Simulation};
    use crate::engine::store::{Kind, ParticleInit, Particles};

    /// A NaN or an infinity in any one value of any position, velocity or spin column,
    /// in a full block of lanes or in the tail, is found, serially and in parallel; a
    /// state with huge but finite values passes.
    #[test]
    fn every_non_finite_value_is_found() {
        let n = 21; // two blocks of 8 and a tail of 5
        let mut p = Particles::new();
        for k in 0..n {
            p.push(ParticleInit {
                pos: [0.03 * k as f64, 0.0, 0.0],
                vel: [f64::MAX, -f64::MAX, 1.0],
                omega: [0.0; 3],
                radius: 0.01,
                density: 1000.0,
                kind: Kind::Free,
                material: 0,
                group: 0,
            });
        }
        let m = Material::seed_polystyrene();
        let cfg = SimConfig::new(1e-6, 0.001);
        let sim = Simulation::new(p, Domain::open(), vec![m], vec![], cfg).unwrap();
        for parallel_min in [usize::MAX, 1] {
            let mut sim = sim.clone();
            sim.config.parallel_min = parallel_min;
            assert!(sim.check_finite().is_ok(), "finite values pass");
            for col in 0..9 {
                for k in [0, 7, 8, 15, 16, 20] {
                    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                        let mut s = sim.clone();
                        let h = &mut s.particles.hot;
                        let v = [&mut h.pos, &mut h.vel, &mut h.omega][col / 3].cols_mut();
                        let [x, y, z] = v;
                        [x, y, z][col % 3][k] = bad;
                        let err = s.check_finite().unwrap_err().to_string();
                        assert!(err.contains("non-finite"), "{err}");
                    }
                }
            }
        }
    }
}
