//! The step of the cell and the servo that holds the lid's stress.
//!
//! Servo law: the top platform is a damped rigid body under a constant load,
//!   M dw/dt = F_flow − σ_target A − c w,   |w| ≤ w_max,
//! with M the platform's own mass, A = Lx Ly, F_flow the vertical force the flow exerts on
//! it, c = σ_target A / V (a lid that meets nothing would sink at V) and the speed limit
//! w_max = `servo_max_speed_ratio` · V, which keeps the start-up compression gentle.
//! Over a window T the lid's mean stress is exactly σ_target + (M Δw + c Δz)/(A T): the
//! drag term is the mean lid speed over V, so ⟨F_flow⟩/A → σ_target like 1/T. History:
//! a velocity servo reacting to the instantaneous stress with PFC's stiffness-based gain
//! shook a static packing (kinetic energy stayed near the elastic energy); a drag of
//! 2√(M k), k the stiffness of one contact layer, made the lid crawl; a drag of σA/w_max
//! biased the mean stress by ±2 % over 4 strain units while the gap breathed.

use super::{ShearCell, TOP};
use crate::error::{Error, Result};

impl ShearCell {
    /// One step: the simulation, then the servo sets the lid velocity for the next one.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.sim.config.dt;
        if let Err(e) = self.sim.step() {
            return Err(self.explain_unstable(e));
        }
        self.lid_z += self.lid_velocity * dt;
        self.strain += self.spec.shear_velocity_m_per_s * dt / self.height();
        let area = self.area();
        // The lid's particles are kinematic: visit only those (ascending, as a scan of
        // all particles would), listed into a buffer the cell keeps.
        let group = &self.sim.particles.cold.group;
        self.lid.clear();
        self.lid.extend(
            self.sim
                .kinematic()
                .iter()
                .filter(|&&i| group[i as usize] == TOP),
        );
        let h = &mut self.sim.particles.hot;
        let mut fz = 0.0;
        for &i in &self.lid {
            fz += h.force.z[i as usize];
        }
        // The flow pushes the lid up (fz > 0); compressive stress positive.
        self.lid_stress_pa = fz / area;
        self.lid_stress_integral += self.lid_stress_pa * dt;
        let accel = ((self.lid_stress_pa - self.target_sigma_pa) * area
            - self.lid_damping * self.lid_velocity)
            / self.lid_mass;
        let w = (self.lid_velocity + accel * dt).clamp(-self.servo_w_max, self.servo_w_max);
        self.lid_velocity = w;
        for &i in &self.lid {
            h.vel.z[i as usize] = w;
        }
        Ok(())
    }

    /// Change the target stress (a servo step); the lid drag follows so that the free
    /// terminal speed stays V.
    pub fn set_target_stress(&mut self, sigma_n_pa: f64) -> Result<()> {
        if !(sigma_n_pa.is_finite() && sigma_n_pa > 0.0) {
            return Err(Error::invalid(
                "drive.sigma_n_pa",
                sigma_n_pa,
                "a finite stress > 0 Pa",
            ));
        }
        let (v, dt) = (self.spec.shear_velocity_m_per_s, self.sim.config.dt);
        self.check_servo(sigma_n_pa, v, dt)?;
        self.target_sigma_pa = sigma_n_pa;
        self.lid_damping = sigma_n_pa * self.area() / self.spec.shear_velocity_m_per_s;
        Ok(())
    }
}
