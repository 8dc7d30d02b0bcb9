//! The step of the cell and the servo that holds the lid's stress.
//!
//! Servo law: the top platform is a damped rigid body under a constant load,
//!   M dw/dt = F_flow − σ_target A − c w,   |w| ≤ w_max,
//! with M the platform's own mass, A = Lx Ly, F_flow the vertical force the flow exerts on
//! it, the drag c = σ_target A / V (a lid that meets nothing would sink at V) and the speed
//! limit w_max = `servo_max_speed_ratio` · V, which keeps the start-up compression gentle.
//! With `servo_relaxation_strain` = s set, the drag is c = max(σ_target A / V, M V / (s h0))
//! (h0 = `height_d` · d, h0/V one nominal strain unit): the lid's momentum relaxes within
//! s strain units.
//!
//! With `servo_inertia_strain` = s set instead (or as well), the law's mass is
//! M_s = min(M, s c h0 / V): the lid's momentum relaxes within s strain units under the
//! drag it has, its platform mass unchanged for everything but the servo (the lid is
//! kinematic: the mass enters nothing else). Below, M stands for the law's mass.
//!
//! Over a window T the lid's mean stress is exactly σ_target + (M Δw + c Δz + J)/(A T), J
//! the impulse the speed limit removed: a boundary term, so ⟨F_flow⟩/A → σ_target like
//! 1/T. A run's summary reports the three terms (`lid_budget`); the step sums them so
//! that the split is exact to rounding (z advances with the w the drag term used).
//!
//! Which term dominates depends on the lid's relaxation time τ = M/c. With c = σA/V a lid
//! on a fast collisional flow (M V²/(σ A h0) ≈ 32 in every loose state of the paper, ≈ 0.5
//! in the dense ones) relaxes over τ ≈ 32 strain units, a third of a steady window, and the
//! momentum term M Δw is most of the deviation (+1.7 % of +1.9 % at 950 Pa,
//! `profiles/table2-a.toml`, strain 321–400). A short τ shrinks it to the force noise times
//! τ, but a strong drag turns the gap's slow drift into c Δz (+7.4 % at 25 kPa with s = 1).
//! s = 4 held the three profiles' windows (950 Pa, 25 kPa, 75 kPa) to +0.33 %, +0.13 % and
//! +0.52 %, but over the whole paper plan's 20 distinct loose windows it left 6 beyond 1 % (up to
//! +15 %, the momentum term, at 3.4 kPa) against 5 (up to +3.6 %) with σA/V alone, so it is
//! not the default (docs/validation.md, "The lid servo over the plan's windows"). The
//! speed limit took no impulse in any steady window. Not measured, from the linear model of
//! a lid (mass M, drag c) on a flow of stiffness K under force noise: an integral (PI) term
//! k∫(F − σA) dt on the load makes the characteristic polynomial M s³ + c s² + K s + k K,
//! stable only for k < c/M, so it cannot act faster than the drag already relaxes the lid;
//! a heavier lid under the same load raises the momentum term (as √M at fixed c, as M^¼ at
//! critical damping).
//!
//! History: a velocity servo reacting to the instantaneous stress with PFC's
//! stiffness-based gain shook a static packing (kinetic energy stayed near the elastic
//! energy); a drag of 2√(M k), k the stiffness of one contact layer, made the lid crawl; a
//! drag of σA/w_max biased the mean stress by ±2 % over 4 strain units while the gap
//! breathed.

use super::{ShearCell, ShearCellSpec, TOP};
use crate::error::{Error, Result};

/// The lid's drag c (N s/m) for a target σn and shear velocity V: σn·A/V, or with a
/// relaxation strain s set max(σn·A/V, M·V/(s·h0)) (the module's law), A the cell's area
/// and M the lid mass.
pub(super) fn servo_drag(
    spec: &ShearCellSpec,
    area: f64,
    lid_mass: f64,
    sigma_n_pa: f64,
    v: f64,
) -> f64 {
    let load = sigma_n_pa * area / v;
    match spec.servo_relaxation_strain {
        None => load,
        Some(s) => {
            let h0 = spec.height_d * spec.d_m;
            load.max(lid_mass * v / (s * h0))
        }
    }
}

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
        let m = self.servo_mass();
        // The lid's particles are kinematic: visit only those (ascending, as a scan of
        // all particles would), listed into a buffer the cell keeps until the particles
        // are reordered.
        let generation = self.sim.kinematic_generation();
        if self.lid_generation != Some(generation) {
            let group = &self.sim.particles.cold.group;
            self.lid.clear();
            self.lid.extend(
                self.sim
                    .kinematic()
                    .iter()
                    .filter(|&&i| group[i as usize] == TOP),
            );
            self.lid_generation = Some(generation);
        }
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
            / m;
        let free = self.lid_velocity + accel * dt;
        let w = free.clamp(-self.servo_w_max, self.servo_w_max);
        self.lid_clamp_integral += m * (free - w) / area;
        self.lid_velocity = w;
        for &i in &self.lid {
            h.vel.z[i as usize] = w;
        }
        Ok(())
    }

    /// Change the target stress (a servo step); the lid drag follows (a free lid's terminal
    /// speed stays V; with a relaxation strain s set, the larger of that drag and s's).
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
        self.lid_damping = self.drag_for(sigma_n_pa, v);
        Ok(())
    }

    /// The lid's inertia in the servo law (kg): the platform's mass M, or with
    /// `servo_inertia_strain` = s set, min(M, s·c·h0/V) (the module's law).
    pub fn servo_mass(&self) -> f64 {
        self.servo_mass_for(self.lid_damping, self.spec.shear_velocity_m_per_s)
    }

    /// The servo law's mass under a drag c (N s/m) at shear velocity V.
    pub(super) fn servo_mass_for(&self, c: f64, v: f64) -> f64 {
        match self.spec.servo_inertia_strain {
            None => self.lid_mass,
            Some(s) => {
                let h0 = self.spec.height_d * self.spec.d_m;
                self.lid_mass.min(s * c * h0 / v)
            }
        }
    }

    /// The lid's drag at a target σn and shear velocity V ([`servo_drag`]).
    pub(super) fn drag_for(&self, sigma_n_pa: f64, v: f64) -> f64 {
        servo_drag(&self.spec, self.area(), self.lid_mass, sigma_n_pa, v)
    }
}
