//! The step of the cell and the servo that holds the lid's stress.
//!
//! Servo law: the top platform is a damped rigid body under a constant load,
//!   M dw/dt = F_flow − σ_target A − c w,   |w| ≤ w_max,
//! with M the platform's own mass, A = Lx Ly, F_flow the vertical force the flow exerts on
//! it, the drag
//!   c = max(σ_target A / V, M V / (s h0)),
//! and the speed limit w_max = `servo_max_speed_ratio` · V, which keeps the start-up
//! compression gentle. The first term is a lid that meets nothing sinking at V; the second
//! relaxes the lid's momentum within s nominal strain units (s =
//! `servo_relaxation_strain`, h0 = `height_d` · d the nominal height, h0/V one strain unit).
//!
//! Over a window T the lid's mean stress is exactly σ_target + (M Δw + c Δz + J)/(A T), J
//! the impulse the speed limit removed (none once the lid is below w_max): a boundary
//! term, so ⟨F_flow⟩/A → σ_target like 1/T. Its size is set by how far the lid's momentum
//! M w and the drag's c z wander. For a lid on a flow of stiffness K = −dF/dz driven by
//! impacts of force noise S, var(M w + c z) = S (M/(2c) + c/(2K)): least at c ≈ √(M K),
//! near critical damping. With c = σA/V alone a lid on a fast collisional flow is far below
//! that: M V²/(σ A h0) ≈ 32 in every loose state of the paper (≈ 0.5 in the dense ones),
//! the lid rings on the flow with period ~2π√(M h/(10 σ A)) and decays over 2MV/(σA) ≈ 1 s
//! at 950 Pa, comparable to the steady windows (2–3 s), and the window's mean lid stress
//! strayed by 2 % (`profiles/table2-a.toml`, strain 321–400). The second term makes the
//! lid's momentum relax within s = 1 strain unit: near critical damping in the loose
//! states (ζ ≈ √(M V²/(40 σ A h0))/s ≈ 0.9 with K ≈ 10 σA/h, the collisional pressure's
//! steep fall with the gap), and below σA/V in the dense ones (M V²/(σ A h0) < 1), whose
//! law and results are unchanged. A heavier lid under the same load only raises M/(2c);
//! an integral (PI) term on the running mean changes the spectrum of the wander, not its
//! variance S/(2 K G_P), and would bias nothing that this law does not already hold.
//!
//! History: a velocity servo reacting to the instantaneous stress with PFC's
//! stiffness-based gain shook a static packing (kinetic energy stayed near the elastic
//! energy); a drag of 2√(M k), k the stiffness of one contact layer, made the lid crawl; a
//! drag of σA/w_max biased the mean stress by ±2 % over 4 strain units while the gap
//! breathed; c = σA/V alone held the dense states to 1 % but not the loose ones.

use super::{ShearCell, ShearCellSpec, TOP};
use crate::error::{Error, Result};

/// The lid's drag c (N s/m) for a target σn and shear velocity V:
/// max(σn·A/V, M·V/(s·h0)) (see the module's law), A the cell's area and M the lid mass.
pub(super) fn servo_drag(
    spec: &ShearCellSpec,
    area: f64,
    lid_mass: f64,
    sigma_n_pa: f64,
    v: f64,
) -> f64 {
    let h0 = spec.height_d * spec.d_m;
    let load = sigma_n_pa * area / v;
    let relax = lid_mass * v / (spec.servo_relaxation_strain * h0);
    load.max(relax)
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

    /// Change the target stress (a servo step); the lid drag follows (a free lid's terminal
    /// speed stays V, or the momentum's relaxation strain s, whichever drag is larger).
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

    /// The lid's drag at a target σn and shear velocity V ([`servo_drag`]).
    pub(super) fn drag_for(&self, sigma_n_pa: f64, v: f64) -> f64 {
        servo_drag(&self.spec, self.area(), self.lid_mass, sigma_n_pa, v)
    }
}
