//! Changing the drive of a running cell.

use super::{ShearCell, BOTTOM};
use crate::error::{Error, Result};

impl ShearCell {
    /// Change the shear velocity V mid-run (void-ratio targeting continues from the
    /// current state): the bottom platform, the lid's drag and speed limit, the reference
    /// flow and — when the time step follows V — the time step are updated together.
    pub fn set_shear_velocity(&mut self, v: f64) -> Result<()> {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::invalid(
                "drive.shear_velocity_m_per_s",
                v,
                "a finite speed > 0 m/s",
            ));
        }
        let old = self.spec.shear_velocity_m_per_s;
        let dt = if self.spec.impact_speed_m_per_s.is_none() {
            // tc ∝ v^(-1/5) (Hertz).
            self.sim.config.dt * (old / v).powf(0.2)
        } else {
            self.sim.config.dt
        };
        self.check_servo(self.target_sigma_pa, v, dt)?;
        self.spec.shear_velocity_m_per_s = v;
        let (h, c) = (&mut self.sim.particles.hot, &self.sim.particles.cold);
        for i in 0..c.group.len() {
            if c.group[i] == BOTTOM {
                h.vel.x[i] = -v;
            }
        }
        self.servo_w_max = self.spec.servo_max_speed_ratio * v;
        self.lid_damping = self.drag_for(self.target_sigma_pa, v);
        let h = self.height();
        if let Some(f) = &mut self.sim.reference_flow {
            f.u0[0] = -v;
            f.gradient[0] = v / h;
        }
        self.sim.config.dt = dt;
        Ok(())
    }
}
