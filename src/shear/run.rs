//! A steady-state shear-cell run: sampling, transient rejection, batch-means averages,
//! the stopping rule and the energy audit.
//!
//! Rules, stated once:
//! - a sample is taken every `sample_every_strain` of nominal strain ∫V/h dt;
//! - the steady window starts at the first sample past `min_strain`; while the window
//!   fails the trend test ([`batch_means::transient_ended`] on γ̇, e and the lid stress:
//!   halves agree and no drift, within 3 standard errors over 20 batches) its first
//!   tenth is dropped and the test repeated, but the window always keeps the later half
//!   of the run since `min_strain` (without that floor a long noisy run was trimmed to
//!   its last 3–10 strain units);
//! - averages and standard errors are batch means over the window (`batches` batches:
//!   correlated samples are not independent);
//! - the run stops when the window is steady, spans at least [`MIN_WINDOW_STRAIN`] of
//!   strain, and the relative standard errors of γ̇ and e are below their tolerances (`stop_reason` "converged"), or at `max_strain`
//!   ("max_strain").

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::measure::batch_means::{self, SteadyStateCriteria};
use crate::measure::{sample, Sample, SpherePlacement};
use crate::scene::shear_cell::ShearCell;

/// The shortest steady window (in strain) a run may stop on: a window of a few tenths
/// of strain can pass the trend test by chance while the lid is still settling.
pub const MIN_WINDOW_STRAIN: f64 = 2.0;

#[derive(Clone, Copy, Debug, PartialEq)]
/// How a run samples and when it stops (a profile's `[measure]`).
pub struct RunSettings {
    /// Strain between samples.
    pub sample_every_strain: f64,
    /// Strain before the steady window may start.
    pub min_strain: f64,
    /// Batches of the batch-means averages.
    pub batches: usize,
    /// Relative standard error of γ̇ to stop at.
    pub tol_shear_rate_rel: f64,
    /// Relative standard error of e to stop at.
    pub tol_void_ratio_rel: f64,
    /// Strain to stop at regardless.
    pub max_strain: f64,
    /// Where the measurement sphere is.
    pub sphere: SpherePlacement,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            sample_every_strain: 0.02,
            min_strain: 3.0,
            batches: 10,
            tol_shear_rate_rel: 0.01,
            tol_void_ratio_rel: 0.005,
            max_strain: 40.0,
            sphere: SpherePlacement::default(),
        }
    }
}

/// What a run reports (`summary.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    /// Mean σzz in the sphere (Pa).
    pub sigma_n_pa: f64,
    /// Its standard error (Pa).
    pub sigma_n_pa_stderr: f64,
    /// The σn the servo held (Pa).
    pub sigma_n_target_pa: f64,
    /// Mean sampled lid stress (Pa).
    pub lid_stress_pa: f64,
    /// Its standard error (Pa).
    pub lid_stress_pa_stderr: f64,
    /// Exact time average of the lid stress over the window, every step counted (the
    /// samples above are instantaneous and spiky in collisional flow). Without gravity the
    /// mean vertical stress is the same at every height (momentum balance), so this is
    /// the steady σn with no sampling noise beyond the window's finite length.
    pub lid_stress_time_avg_pa: f64,
    /// Mean |σxz| (Pa).
    pub tau_pa: f64,
    /// Its standard error (Pa).
    pub tau_pa_stderr: f64,
    /// τ / σn.
    pub stress_ratio: f64,
    /// Mean void ratio e.
    pub void_ratio: f64,
    /// Its standard error.
    pub void_ratio_stderr: f64,
    /// Mean solid fraction.
    pub solid_fraction: f64,
    /// Mean shear rate γ̇ (1/s).
    pub shear_rate_per_s: f64,
    /// Its standard error (1/s).
    pub shear_rate_per_s_stderr: f64,
    /// γ̇ d (m/s).
    pub gamma_dot_d_m_per_s: f64,
    /// Inertial number I = γ̇ d / √(σn/ρ).
    pub inertial_number: f64,
    /// Kinetic part of σzz over σzz.
    pub kinetic_stress_fraction: f64,
    /// Largest overlap over the smaller radius seen in the steady window (Hertz theory
    /// assumes it small; the run stops at the profile's `time.max_overlap_ratio`).
    pub max_overlap_ratio: f64,
    /// Mean diameter d (m).
    pub d_m: f64,
    /// Shear velocity V (m/s).
    pub shear_velocity_m_per_s: f64,
    /// Particles, platforms included.
    pub particles: usize,
    /// Steps taken in all.
    pub steps: u64,
    /// Time step (s).
    pub dt_s: f64,
    /// Nominal strain at the end.
    pub strain: f64,
    /// Strain where the steady window starts.
    pub steady_from_strain: f64,
    /// Samples in the window.
    pub samples_averaged: usize,
    /// The window passed the trend test.
    pub steady: bool,
    /// "converged" or "max_strain".
    pub stop_reason: String,
    /// Energy balance residual over the work put in, over the window.
    pub energy_closure_rel: f64,
    /// Work put in over the window (J).
    pub energy_work_in_j: f64,
    /// Dissipated by damping (J).
    pub energy_dissipated_damping_j: f64,
    /// Dissipated by friction (J).
    pub energy_dissipated_friction_j: f64,
    /// Energy created by the shear stiffness changing under stored forces (Eq. 1b's
    /// incremental law is not conservative).
    pub energy_mindlin_stiffness_j: f64,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Throughput (particle-steps per second).
    pub particle_steps_per_s: f64,
}

/// Progress shown while running.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Nominal strain now.
    pub strain: f64,
    /// Strain to stop at regardless.
    pub max_strain: f64,
    /// The window is steady so far.
    pub steady: bool,
    /// Relative standard error of γ̇ so far.
    pub rel_err_shear_rate: f64,
    /// Relative standard error of e so far.
    pub rel_err_void_ratio: f64,
    /// The last sample's void ratio.
    pub void_ratio: f64,
    /// The last sample's shear rate (1/s).
    pub shear_rate_per_s: f64,
}

/// Energy ledger snapshot for the audit of the steady window.
#[derive(Clone, Copy, Debug)]
struct Audit {
    energy: f64,
    work_in: f64,
    damping: f64,
    friction: f64,
    stiffness: f64,
    lid_stress_integral: f64,
    time: f64,
}

fn audit(cell: &ShearCell) -> Audit {
    let l = &cell.sim.ledger;
    Audit {
        energy: cell.sim.system_energy(),
        work_in: l.work_in,
        damping: l.damping_normal + l.damping_tangential,
        friction: l.friction_slip,
        stiffness: l.mindlin_stiffness,
        lid_stress_integral: cell.lid_stress_integral,
        time: cell.sim.time,
    }
}

fn mean_err(xs: &[f64], batches: usize) -> (f64, f64) {
    match batch_means::batch_means(xs, batches) {
        Some(m) => (m.mean, m.stderr),
        None => (f64::NAN, f64::NAN),
    }
}

/// Run the cell to a steady answer. `on_sample` sees every sample (for time series and
/// progress display).
pub fn run_to_steady(
    cell: &mut ShearCell,
    settings: &RunSettings,
    mut on_sample: impl FnMut(&Sample, &Progress),
) -> Result<(Summary, Vec<Sample>)> {
    if settings.batches < 4 {
        return Err(Error::invalid("measure.batches", settings.batches, ">= 4"));
    }
    let wall = std::time::Instant::now();
    let steps0 = cell.sim.steps;
    let criteria = SteadyStateCriteria::default();
    let mut samples: Vec<Sample> = Vec::new();
    let mut start: Option<usize> = None;
    let mut window_audit: Option<Audit> = None;
    let mut steady = false;
    let mut next = cell.strain + settings.sample_every_strain;
    let stop_reason;
    let mut max_overlap = 0.0f64;
    loop {
        cell.sim.record_contacts = cell.strain + settings.sample_every_strain * 1e-9 >= next;
        cell.step()?;
        if start.is_some() {
            max_overlap = max_overlap.max(cell.sim.stats.max_overlap_ratio);
        }
        if !cell.sim.record_contacts {
            continue;
        }
        next += settings.sample_every_strain;
        let sphere = settings.sphere.resolve(cell);
        let s = sample(cell, &sphere)?;
        samples.push(s);
        let k = samples.len() - 1;
        if start.is_none() && s.strain >= settings.min_strain {
            start = Some(k);
            window_audit = Some(audit(cell));
        }
        let (mut rel_g, mut rel_e) = (f64::INFINITY, f64::INFINITY);
        if let Some(k0) = start {
            let w = &samples[k0..];
            let g: Vec<f64> = w.iter().map(|s| s.shear_rate_per_s).collect();
            let e: Vec<f64> = w.iter().map(|s| s.void_ratio).collect();
            let lid: Vec<f64> = w.iter().map(|s| s.lid_stress_pa).collect();
            steady = [&g, &e, &lid]
                .iter()
                .all(|x| batch_means::transient_ended(x, &criteria));
            // Drop the first tenth of the window while it fails the trend test, but keep at
            // least the later half of the run since min_strain: a long run must not be
            // trimmed down to a few strain units that pass by being short.
            let keep_from = 0.5 * (settings.min_strain + s.strain);
            if !steady
                && w.len() >= 2 * criteria.n_batches
                && k.is_multiple_of(10)
                && samples[k0 + w.len() / 10].strain <= keep_from
            {
                start = Some(k0 + w.len() / 10);
                window_audit = Some(audit(cell));
            }
            let (gm, ge) = mean_err(&g, settings.batches);
            let (em, ee) = mean_err(&e, settings.batches);
            rel_g = (ge / gm).abs();
            rel_e = (ee / em).abs();
        }
        on_sample(
            &s,
            &Progress {
                strain: cell.strain,
                max_strain: settings.max_strain,
                steady,
                rel_err_shear_rate: rel_g,
                rel_err_void_ratio: rel_e,
                void_ratio: s.void_ratio,
                shear_rate_per_s: s.shear_rate_per_s,
            },
        );
        let span = start.map_or(0.0, |k0| s.strain - samples[k0].strain);
        if steady
            && span >= MIN_WINDOW_STRAIN
            && rel_g < settings.tol_shear_rate_rel
            && rel_e < settings.tol_void_ratio_rel
        {
            stop_reason = "converged";
            break;
        }
        if cell.strain >= settings.max_strain {
            stop_reason = "max_strain";
            break;
        }
    }
    let k0 = start.unwrap_or(0);
    let w = &samples[k0..];
    let col = |f: fn(&Sample) -> f64| -> Vec<f64> { w.iter().map(f).collect() };
    let b = settings.batches;
    let (sig, sig_e) = mean_err(&col(|s| s.sigma_n_pa), b);
    let (lid, lid_e) = mean_err(&col(|s| s.lid_stress_pa), b);
    let (tau, tau_e) = mean_err(&col(|s| s.tau_pa), b);
    let (e, e_e) = mean_err(&col(|s| s.void_ratio), b);
    let (phi, _) = mean_err(&col(|s| s.solid_fraction), b);
    let (g, g_e) = mean_err(&col(|s| s.shear_rate_per_s), b);
    let (kin, _) = mean_err(&col(|s| s.stress_kinetic_pa[2][2]), b);
    let a0 = window_audit.unwrap_or_else(|| audit(cell));
    let a1 = audit(cell);
    let work = a1.work_in - a0.work_in;
    let stiffness = a1.stiffness - a0.stiffness;
    let dissipated = (a1.damping - a0.damping) + (a1.friction - a0.friction);
    let closure = ((a1.energy - a0.energy) - work - stiffness + dissipated)
        / work.abs().max(f64::MIN_POSITIVE);
    let d = cell.spec.d_m;
    let rho = cell.spec.material.density_kg_m3;
    let wall_s = wall.elapsed().as_secs_f64();
    let steps = cell.sim.steps - steps0;
    let summary = Summary {
        sigma_n_pa: sig,
        sigma_n_pa_stderr: sig_e,
        sigma_n_target_pa: cell.target_sigma_pa,
        lid_stress_pa: lid,
        lid_stress_pa_stderr: lid_e,
        lid_stress_time_avg_pa: (a1.lid_stress_integral - a0.lid_stress_integral)
            / (a1.time - a0.time).max(f64::MIN_POSITIVE),
        tau_pa: tau,
        tau_pa_stderr: tau_e,
        stress_ratio: tau / sig,
        void_ratio: e,
        void_ratio_stderr: e_e,
        solid_fraction: phi,
        shear_rate_per_s: g,
        shear_rate_per_s_stderr: g_e,
        gamma_dot_d_m_per_s: g * d,
        inertial_number: g * d / (sig / rho).sqrt(),
        kinetic_stress_fraction: kin / sig,
        max_overlap_ratio: max_overlap,
        d_m: d,
        shear_velocity_m_per_s: cell.spec.shear_velocity_m_per_s,
        particles: cell.sim.particles.len(),
        steps: cell.sim.steps,
        dt_s: cell.sim.config.dt,
        strain: cell.strain,
        steady_from_strain: w.first().map_or(f64::NAN, |s| s.strain),
        samples_averaged: w.len(),
        steady,
        stop_reason: stop_reason.into(),
        energy_closure_rel: closure,
        energy_work_in_j: work,
        energy_dissipated_damping_j: a1.damping - a0.damping,
        energy_dissipated_friction_j: a1.friction - a0.friction,
        energy_mindlin_stiffness_j: stiffness,
        wall_s,
        particle_steps_per_s: steps as f64 * cell.sim.particles.len() as f64 / wall_s,
    };
    Ok((summary, samples))
}

/// The time series of samples as CSV, one row per sample.
pub fn timeseries_csv(samples: &[Sample]) -> String {
    let mut s = String::from(
        "time_s,strain,lid_stress_pa,void_ratio,solid_fraction,shear_rate_per_s,sigma_n_pa,tau_pa,\
         sigma_zz_contact_pa,sigma_zz_kinetic_pa,sigma_xz_contact_pa,sigma_xz_kinetic_pa,\
         sigma_xx_pa,sigma_yy_pa,particles_in_sphere\n",
    );
    for x in samples {
        let (c, k) = (&x.stress_contact_pa, &x.stress_kinetic_pa);
        s.push_str(&format!(
            "{:.9e},{:.6},{:.6e},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{}\n",
            x.time_s,
            x.strain,
            x.lid_stress_pa,
            x.void_ratio,
            x.solid_fraction,
            x.shear_rate_per_s,
            x.sigma_n_pa,
            x.tau_pa,
            c[2][2],
            k[2][2],
            0.5 * (c[0][2] + c[2][0]),
            0.5 * (k[0][2] + k[2][0]),
            c[0][0] + k[0][0],
            c[1][1] + k[1][1],
            x.particles_in_sphere
        ));
    }
    s
}
