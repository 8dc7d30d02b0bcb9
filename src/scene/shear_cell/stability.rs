//! What the cell's time step and servo can stand: the stable limit an unstable run's error
//! names, and the servo's drag per step, refused when the explicit lid update would
//! overshoot.

use super::ShearCell;
use crate::engine::contact::material::PairCoeffs;
use crate::engine::contact::verlet_stable_dt;
use crate::error::{Error, Result};

/// The largest drag the explicit lid update takes per step, c·dt/M (c the lid's drag,
/// max(σn·A/V, M·V/(s·h0)), M the servo law's mass): the update w ← w(1 − c·dt/M) + … decays
/// monotonically below 1, oscillates in sign between 1 and 2 and grows beyond 2. At the
/// paper's states it is 1e-5–1e-3 (seed cell: 6e-5 at 950 Pa and V = 2.6 m/s; the
/// relaxation term V·dt/(s·h0) ≈ 2.6e-3/s per step at 25 kPa and V = 118 m/s, one strain
/// unit in ~390 steps); it reaches 1 only as V → 0 (σn·A/V grows as 1/V), at ~1e-5 m/s
/// for the seed cell at 75 kPa, or for a relaxation strain s below one step's strain.
pub const SERVO_MAX_DRAG_PER_STEP: f64 = 1.0;

impl ShearCell {
    /// The largest stable time step (s) for the cell's contacts at the faster of the
    /// impact speed its time step was set for (`time.impact_speed_m_per_s`) and V, the
    /// relative speed the drive imposes: 2/ω of the stiffest contact mode between its two
    /// smallest particles ([`crate::engine::contact::verlet_stable_dt`]).
    pub fn stable_dt_s(&self) -> f64 {
        let s = &self.spec;
        let Ok(c) = PairCoeffs::mix(&s.material, &s.material) else {
            return f64::NAN;
        };
        let rmin = 0.5 * s.dmin_ratio * s.d_m;
        let mmin = s.material.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * rmin.powi(3);
        let v = self.limit_speed();
        let cfg = &self.sim.config;
        verlet_stable_dt(
            0.5 * mmin,
            0.5 * rmin,
            c.e_star,
            c.g_star,
            v,
            cfg.parts.friction,
            cfg.rotation,
        )
    }

    /// An error if a position or velocity is not finite: run before anything writes the
    /// cell out (a sample, a snapshot, a checkpoint), since the step checks only every 64
    /// steps.
    pub fn check_finite(&self) -> Result<()> {
        self.sim
            .check_finite()
            .map_err(|e| self.explain_unstable(e))
    }

    /// An unstable step's error with the time step set against the stable limit.
    pub(super) fn explain_unstable(&self, e: Error) -> Error {
        let Error::Unstable(msg) = e else {
            return e;
        };
        let (dt, limit) = (self.sim.config.dt, self.stable_dt_s());
        let v = self.limit_speed();
        let verdict = if dt > limit {
            format!(
                "dt = {dt:.3e} s is {:.1}× the stable limit {limit:.3e} s that velocity Verlet \
                 allows for contacts at {v:.4e} m/s; lower it (raise time.steps_per_contact, or \
                 time.impact_speed_m_per_s)",
                dt / limit
            )
        } else {
            format!(
                "dt = {dt:.3e} s is within the stable limit {limit:.3e} s for contacts at \
                 {v:.4e} m/s: impacts faster than that, or the stress, overlap the particles"
            )
        };
        Error::Unstable(format!("{msg}; {verdict}"))
    }

    /// The impact speed the stable limit is computed for.
    fn limit_speed(&self) -> f64 {
        let s = &self.spec;
        s.impact_speed_m_per_s
            .unwrap_or(0.0)
            .max(s.shear_velocity_m_per_s)
    }

    /// The lid's drag per step, c·dt/M, for a target σn and shear velocity V.
    pub(super) fn servo_drag_per_step(&self, sigma_n_pa: f64, v: f64, dt: f64) -> f64 {
        let c = self.drag_for(sigma_n_pa, v);
        c * dt / self.servo_mass_for(c, v)
    }

    /// Refuse a drive whose servo drag per step reaches [`SERVO_MAX_DRAG_PER_STEP`]: when
    /// the load's drag σn·A/V is the larger, naming the shear velocity and the smallest
    /// one the servo stands at this σn; when the relaxation's M·V/(s·h0) is, naming
    /// `drive.servo_relaxation_strain` and the smallest s it stands (one step's strain);
    /// when the law's mass is the lighter s·c·h0/V, naming `drive.servo_inertia_strain` alike.
    pub(super) fn check_servo(&self, sigma_n_pa: f64, v: f64, dt: f64) -> Result<()> {
        let g = self.servo_drag_per_step(sigma_n_pa, v, dt);
        if g < SERVO_MAX_DRAG_PER_STEP {
            return Ok(());
        }
        // Either strain key: the drag per step is then one step's strain over s, so the
        // smallest s it stands is s·g/limit.
        let refuse_strain = |key: &str, s: Option<f64>, law: &str| {
            let s = s.unwrap_or(f64::NAN);
            let s_min = s * g / SERVO_MAX_DRAG_PER_STEP;
            Err(Error::invalid(
                key,
                s,
                &format!(
                    "more than {s_min:.3e} (the strain of one step, V·dt/h0 at V = {v} m/s, \
                     dt = {dt:.3e} s): {law} is {g:.3e} per step, and its explicit update is \
                     stable and monotone only below {SERVO_MAX_DRAG_PER_STEP}"
                ),
            ))
        };
        let c = self.drag_for(sigma_n_pa, v);
        if self.servo_mass_for(c, v) < self.lid_mass {
            // The law's mass is s·c·h0/V, so c·dt/M_s = V·dt/(s·h0).
            return refuse_strain(
                "drive.servo_inertia_strain",
                self.spec.servo_inertia_strain,
                "the lid's drag over the servo law's mass s·c·h0/V",
            );
        }
        let load = sigma_n_pa * self.area() / v * dt / self.lid_mass;
        if load < g {
            return refuse_strain(
                "drive.servo_relaxation_strain",
                self.spec.servo_relaxation_strain,
                "the lid's drag M·V/(s·h0) over its mass",
            );
        }
        // g ∝ 1/V at a fixed time step, ∝ V^(-6/5) when dt follows V (tc ∝ V^(-1/5)).
        let p = if self.spec.impact_speed_m_per_s.is_none() {
            1.2
        } else {
            1.0
        };
        let v_min = v * (g / SERVO_MAX_DRAG_PER_STEP).powf(1.0 / p);
        Err(Error::invalid(
            "drive.shear_velocity_m_per_s",
            v,
            &format!(
                "at least {v_min:.3e} m/s at drive.sigma_n_pa = {sigma_n_pa}: the servo's \
                 drag σn·A/V over the lid mass M = {:.4e} kg is {g:.3e} per step of dt = \
                 {dt:.3e} s, and its explicit update is stable and monotone only below \
                 {SERVO_MAX_DRAG_PER_STEP}",
                self.lid_mass
            ),
        ))
    }
}
