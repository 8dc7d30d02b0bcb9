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
//!   ("max_strain"), or when the caller's hook asks it to ("interrupted": a signal; the
//!   run continues from its checkpoint, [`crate::shear::checkpoint`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::measure::batch_means::{self, SteadyStateCriteria};
use crate::measure::profiles::{self, Derived, Profiles};
use crate::measure::{sample_with, Sample, SpherePlacement};
use crate::scene::shear_cell::ShearCell;
pub use crate::shear::observe::Progress;
use crate::shear::observe::{OnSample, RunObserver, Tracker, Window};
use crate::shear::validity::{self, Evidence, Validity};

/// The shortest steady window (in strain) a run may stop on: a window of a few tenths
/// of strain can pass the trend test by chance while the lid is still settling.
pub const MIN_WINDOW_STRAIN: f64 = 2.0;

/// How a run samples and when it stops (a profile's `[measure]`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// Measure the kinetic stress (a profile's `model.kinetic_stress`); off, the
    /// sphere's stress is the contact stress alone.
    pub kinetic_stress: bool,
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
            kinetic_stress: true,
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
    /// `lid_stress_time_avg_pa` over the target, minus 1: how far the servo held σn over
    /// the window (`validity` flags more than [`validity::MAX_LID_STRESS_DEVIATION`]).
    /// `None` in summaries from before it was reported.
    #[serde(default)]
    pub lid_stress_deviation_rel: Option<f64>,
    /// `lid_stress_deviation_rel` split into the servo's terms; `None` in summaries from
    /// before it was reported.
    #[serde(default)]
    pub lid_budget: Option<LidBudget>,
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
    /// Energy balance residual over the work put in, over the window; `None` (JSON `null`)
    /// when no work went in ([`validity::closure_rel`]; the reason is in `validity`).
    pub energy_closure_rel: Option<f64>,
    /// Work put in over the window (J).
    pub energy_work_in_j: f64,
    /// Dissipated by damping (J).
    pub energy_dissipated_damping_j: f64,
    /// Dissipated by friction (J).
    pub energy_dissipated_friction_j: f64,
    /// Energy created by the shear stiffness changing under stored forces (Eq. 1b's
    /// incremental law is not conservative).
    pub energy_mindlin_stiffness_j: f64,
    /// The ingredients of the model the run switched on (`[model]`), in a fixed order
    /// (`contact_records`: on the steps that sample).
    #[serde(default)]
    pub ingredients: Vec<String>,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Throughput (particle-steps per second).
    pub particle_steps_per_s: f64,
    /// Whether the averages above are a measurement, and why not ([`validity`]).
    #[serde(default)]
    pub validity: Validity,
    /// What the profiles across the gap say over the same window (region void ratios,
    /// slip, loose layers; [`crate::measure::profiles`]). `null` in summaries written
    /// before the profiles existed.
    #[serde(default)]
    pub profiles: Option<Derived>,
}

/// Where a window's mean lid stress departs from the target: the servo law
/// M dw/dt = (σ_lid − σ_target) A − c w, summed over the window's steps, gives
/// (⟨σ_lid⟩ − σ_target) / σ_target = (M Δw / A + c Δz / A + J) / (σ_target T) exactly (to
/// rounding), each term over σ_target T (T the window's duration). Boundary terms: the
/// deviation falls like 1/T unless the lid keeps drifting or keeps hitting its speed limit.
/// Exact for a window at one target and V (c and σ_target are the window end's); a window
/// across a servo step splits with the end's values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LidBudget {
    /// M Δw / (A σ_target T): the lid's momentum change over the window.
    pub momentum_rel: f64,
    /// c Δz / (A σ_target T): the drag over the lid's displacement (the gap's drift).
    pub drag_rel: f64,
    /// J / (σ_target T): the impulse per area the speed limit removed.
    pub clamp_rel: f64,
}

/// Energy ledger snapshot for the audit of the steady window.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct Audit {
    energy: f64,
    work_in: f64,
    damping: f64,
    friction: f64,
    stiffness: f64,
    lid_stress_integral: f64,
    lid_clamp_integral: f64,
    lid_velocity: f64,
    lid_z: f64,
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
        lid_clamp_integral: cell.lid_clamp_integral,
        lid_velocity: cell.lid_velocity,
        lid_z: cell.lid_z,
        time: cell.sim.time,
    }
}

fn mean_err(xs: &[f64], batches: usize) -> (f64, f64) {
    match batch_means::batch_means(xs, batches) {
        Some(m) => (m.mean, m.stderr),
        None => (f64::NAN, f64::NAN),
    }
}

/// Everything a run carries from one step to the next besides the cell: the samples so
/// far, the steady window, the strain of the next sample, the energy audit at the
/// window's start. With the cell it is the whole state of a run, which a checkpoint
/// holds ([`crate::shear::checkpoint`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunState {
    /// The samples so far (the time series).
    pub samples: Vec<Sample>,
    /// Index of the steady window's first sample.
    start: Option<usize>,
    window_audit: Option<Audit>,
    steady: bool,
    /// Strain of the next sample.
    next: f64,
    max_overlap: f64,
    /// The step count the run started at, and the wall time of its earlier sessions (s):
    /// only for the summary's timing fields.
    steps0: u64,
    wall_s_before: f64,
    #[serde(skip)]
    session: Option<std::time::Instant>,
    /// The strain the run started at, and the progress at the last sample: a resumed
    /// run's display goes on from where it was ([`crate::shear::observe`]).
    start_strain: f64,
    progress: Option<Progress>,
    /// The profiles across the gap from the window's start (every sample's since).
    profiles: profiles::Series,
}

impl RunState {
    /// A run starting from the cell's state now.
    pub fn new(cell: &ShearCell, settings: &RunSettings) -> Self {
        Self {
            samples: Vec::new(),
            start: None,
            window_audit: None,
            steady: false,
            next: cell.strain + settings.sample_every_strain,
            max_overlap: 0.0,
            steps0: cell.sim.steps,
            wall_s_before: 0.0,
            session: None,
            start_strain: cell.strain,
            progress: None,
            profiles: profiles::Series::new(profiles::Series::bins_for(cell)),
        }
    }

    /// Write the run's whole state, `cell` and this state, to `path` as a checkpoint:
    /// atomically (a temporary file in the same folder, synced, renamed over the old
    /// file), with a versioned, CRC-checked header. [`RunState::load`] reads it back, and
    /// [`run_from`] continues it to the results, bit for bit, of a run never stopped
    /// (the two wall-clock fields of the [`Summary`] aside). The cell is stored whole,
    /// neighbour list and contact history included; an observer's state is not.
    ///
    /// ```no_run
    /// use bagnold::{run_from, Control, RunState, ShearCell};
    /// # fn main() -> bagnold::Result<()> {
    /// # let profile = bagnold::profile::parse("[particles]\nd_m = 0.04\n[drive]\nsigma_n_pa = 950.0\nshear_velocity_m_per_s = 3.0\n", &[])?;
    /// let settings = profile.run_settings();
    /// let mut cell = ShearCell::from_profile(&profile)?;
    /// let mut state = RunState::new(&cell, &settings);
    /// // Run 10 000 steps, then save and stop.
    /// let stop_at = |c: &ShearCell, _: &mut RunState| {
    ///     Ok(if c.sim().steps() >= 10_000 { Control::Stop } else { Control::Continue })
    /// };
    /// run_from(&mut cell, &settings, &mut state, stop_at, &mut ())?;
    /// state.save(&cell, "run.ckpt".as_ref())?;
    /// // Later, in another process: load and continue to the steady answer.
    /// let (mut cell, mut state) = RunState::load("run.ckpt".as_ref())?;
    /// let go_on = |_: &ShearCell, _: &mut RunState| Ok(Control::Continue);
    /// let summary = run_from(&mut cell, &settings, &mut state, go_on, &mut ())?;
    /// println!("e = {}", summary.void_ratio);
    /// # Ok(())
    /// # }
    /// ```
    pub fn save(&mut self, cell: &ShearCell, path: &std::path::Path) -> Result<()> {
        crate::shear::checkpoint::save_run(path, cell, self)
    }

    /// Read a checkpoint written by [`RunState::save`]: the cell and the run's state as
    /// they were. A truncated, corrupt or foreign file (another format or bagnold
    /// version) is refused with an error naming it.
    pub fn load(path: &std::path::Path) -> Result<(ShearCell, RunState)> {
        crate::shear::checkpoint::load_run(path)
    }

    /// The profiles across the gap over the steady window (so far).
    pub fn profiles(&self, cell: &ShearCell, settings: &RunSettings) -> Profiles {
        self.profiles.average(
            self.start.unwrap_or(0),
            settings.batches,
            cell.spec.d_m,
            cell.spec.shear_velocity_m_per_s,
        )
    }

    /// Wall time of the run so far, over all its sessions (s).
    pub fn wall_s(&self) -> f64 {
        self.wall_s_before + self.session.map_or(0.0, |t| t.elapsed().as_secs_f64())
    }

    /// Move this session's wall time into the stored total (before a checkpoint).
    pub fn bank_wall_time(&mut self) {
        self.wall_s_before = self.wall_s();
        self.session = self.session.map(|_| std::time::Instant::now());
    }

    /// Take a sample now (the last step recorded its contacts), update the window, and
    /// say whether the stopping rule is met.
    fn sample_now(
        &mut self,
        cell: &ShearCell,
        settings: &RunSettings,
        tracker: &mut Tracker,
        obs: &mut dyn RunObserver,
    ) -> Result<Option<&'static str>> {
        let criteria = SteadyStateCriteria::default();
        let samples = &mut self.samples;
        self.next += settings.sample_every_strain;
        // No NaN into a sample, hence none into the time series or the summary.
        cell.check_finite()?;
        let sphere = settings.sphere.resolve(cell);
        let s = sample_with(cell, &sphere, settings.kinetic_stress)?;
        samples.push(s);
        let k = samples.len() - 1;
        if self.start.is_none() && s.strain >= settings.min_strain {
            self.start = Some(k);
            self.window_audit = Some(audit(cell));
        }
        // Profiles only from the window's start (a row costs a few steps): a run that
        // ends before `min_strain` has none.
        if self.start.is_some() {
            self.profiles.push(cell, k);
        }
        let (mut rel_g, mut rel_e) = (f64::INFINITY, f64::INFINITY);
        let nan = (f64::NAN, f64::NAN);
        let (mut gme, mut eme) = (nan, nan);
        if let Some(k0) = self.start {
            let w = &samples[k0..];
            let g: Vec<f64> = w.iter().map(|s| s.shear_rate_per_s).collect();
            let e: Vec<f64> = w.iter().map(|s| s.void_ratio).collect();
            let lid: Vec<f64> = w.iter().map(|s| s.lid_stress_pa).collect();
            self.steady = [&g, &e, &lid]
                .iter()
                .all(|x| batch_means::transient_ended(x, &criteria));
            // Drop the first tenth of the window while it fails the trend test, but keep at
            // least the later half of the run since min_strain: a long run must not be
            // trimmed down to a few strain units that pass by being short.
            let keep_from = 0.5 * (settings.min_strain + s.strain);
            if !self.steady
                && w.len() >= 2 * criteria.n_batches
                && k.is_multiple_of(10)
                && samples[k0 + w.len() / 10].strain <= keep_from
            {
                self.start = Some(k0 + w.len() / 10);
                self.window_audit = Some(audit(cell));
                self.profiles.drop_before(k0 + w.len() / 10);
            }
            let (gm, ge) = mean_err(&g, settings.batches);
            let (em, ee) = mean_err(&e, settings.batches);
            rel_g = (ge / gm).abs();
            rel_e = (ee / em).abs();
            (gme, eme) = ((gm, ge), (em, ee));
        }
        let window = Window {
            steady: self.steady,
            from_strain: self.start.map_or(f64::NAN, |k0| samples[k0].strain),
            shear_rate: gme,
            void_ratio: eme,
        };
        self.progress = Some(tracker.sample(cell, &s, &window, obs));
        let span = self.start.map_or(0.0, |k0| s.strain - samples[k0].strain);
        if self.steady
            && span >= MIN_WINDOW_STRAIN
            && rel_g < settings.tol_shear_rate_rel
            && rel_e < settings.tol_void_ratio_rel
        {
            return Ok(Some("converged"));
        }
        if cell.strain >= settings.max_strain {
            return Ok(Some("max_strain"));
        }
        Ok(None)
    }
}

/// What the caller's hook asks for after a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// Stop now; the summary says `"stop_reason": "interrupted"`.
    Stop,
}

/// Run the cell to a steady answer. `on_sample` sees every sample (for time series and
/// progress display).
pub fn run_to_steady(
    cell: &mut ShearCell,
    settings: &RunSettings,
    on_sample: impl FnMut(&Sample, &Progress),
) -> Result<(Summary, Vec<Sample>)> {
    run_observed(cell, settings, &mut OnSample(on_sample))
}

/// [`run_to_steady`] with an observer that sees every step, progress every
/// [`crate::shear::observe::PROGRESS_EVERY_STEPS`] steps and every sample (a progress
/// display, snapshots). Observing changes nothing in the results.
pub fn run_observed(
    cell: &mut ShearCell,
    settings: &RunSettings,
    obs: &mut dyn RunObserver,
) -> Result<(Summary, Vec<Sample>)> {
    let mut state = RunState::new(cell, settings);
    let summary = run_from(
        cell,
        settings,
        &mut state,
        |_, _| Ok(Control::Continue),
        obs,
    )?;
    Ok((summary, state.samples))
}

/// Continue a run from `state` (a new [`RunState`], or one read from a checkpoint with
/// its cell) to a steady answer. `after_step` sees the cell and the state after every
/// step that did not end the run (a checkpoint is written there); when it returns
/// [`Control::Stop`] the run ends with the summary so far. `obs` sees every step (before
/// the sample and `after_step`), progress and every sample, as in [`run_observed`]; a
/// continued run's progress goes on from the state's. A run continued from a state ends
/// as the run that state came from would have, bit for bit.
pub fn run_from(
    cell: &mut ShearCell,
    settings: &RunSettings,
    state: &mut RunState,
    mut after_step: impl FnMut(&ShearCell, &mut RunState) -> Result<Control>,
    obs: &mut dyn RunObserver,
) -> Result<Summary> {
    if settings.batches < 4 {
        return Err(Error::invalid("measure.batches", settings.batches, ">= 4"));
    }
    state.session = Some(std::time::Instant::now());
    let mut tracker = Tracker::new(
        cell,
        settings,
        state.start_strain,
        state.steps0,
        state.wall_s_before,
        state.progress,
    );
    let stop_reason = loop {
        cell.sim.record_contacts = cell.strain + settings.sample_every_strain * 1e-9 >= state.next;
        cell.step()?;
        tracker.step(cell, obs)?;
        if state.start.is_some() {
            state.max_overlap = state.max_overlap.max(cell.sim.stats.max_overlap_ratio);
        }
        if cell.sim.record_contacts {
            if let Some(reason) = state.sample_now(cell, settings, &mut tracker, obs)? {
                break reason;
            }
        }
        if after_step(cell, state)? == Control::Stop {
            break "interrupted";
        }
    };
    Ok(summarize(cell, settings, state, stop_reason))
}

/// The summary of a run from its state now.
fn summarize(
    cell: &ShearCell,
    settings: &RunSettings,
    state: &RunState,
    stop_reason: &str,
) -> Summary {
    let k0 = state.start.unwrap_or(0);
    let w = &state.samples[k0..];
    let col = |f: fn(&Sample) -> f64| -> Vec<f64> { w.iter().map(f).collect() };
    let b = settings.batches;
    let (sig, sig_e) = mean_err(&col(|s| s.sigma_n_pa), b);
    let (lid, lid_e) = mean_err(&col(|s| s.lid_stress_pa), b);
    let (tau, tau_e) = mean_err(&col(|s| s.tau_pa), b);
    let (e, e_e) = mean_err(&col(|s| s.void_ratio), b);
    let (phi, _) = mean_err(&col(|s| s.solid_fraction), b);
    let (g, g_e) = mean_err(&col(|s| s.shear_rate_per_s), b);
    let (kin, _) = mean_err(&col(|s| s.stress_kinetic_pa[2][2]), b);
    let a0 = state.window_audit.unwrap_or_else(|| audit(cell));
    let a1 = audit(cell);
    let work = a1.work_in - a0.work_in;
    let stiffness = a1.stiffness - a0.stiffness;
    let dissipated = (a1.damping - a0.damping) + (a1.friction - a0.friction);
    let residual = (a1.energy - a0.energy) - work - stiffness + dissipated;
    // Without the ledger there is nothing to report (NaN: null in the JSON).
    let closure = if cell.sim.config.ledger {
        validity::closure_rel(
            residual,
            work,
            a0.energy.abs() + a1.energy.abs() + dissipated.abs(),
        )
    } else {
        None
    };
    let ledger = |x: f64| if cell.sim.config.ledger { x } else { f64::NAN };
    let d = cell.spec.d_m;
    let rho = cell.spec.material.density_kg_m3;
    let wall_s = state.wall_s();
    let steps = cell.sim.steps - state.steps0;
    let span = (a1.time - a0.time).max(f64::MIN_POSITIVE);
    let lid_avg = (a1.lid_stress_integral - a0.lid_stress_integral) / span;
    let per = cell.area() * cell.target_sigma_pa * span;
    let lid_budget = LidBudget {
        momentum_rel: cell.servo_mass() * (a1.lid_velocity - a0.lid_velocity) / per,
        drag_rel: cell.lid_damping * (a1.lid_z - a0.lid_z) / per,
        clamp_rel: (a1.lid_clamp_integral - a0.lid_clamp_integral) / (cell.target_sigma_pa * span),
    };
    let validity = validity::assess(&Evidence {
        steady: state.steady,
        samples: w.len(),
        batches: b,
        sphere_particles: w.iter().map(|s| s.particles_in_sphere as f64).sum::<f64>()
            / w.len().max(1) as f64,
        contacts: w.iter().map(|s| s.contacts as f64).sum::<f64>() / w.len().max(1) as f64,
        free_particles: cell.sim.particles.len() - cell.sim.kinematic().len(),
        shear_rate: (g, g_e),
        void_ratio: (e, e_e),
        sigma_n: (sig, sig_e),
        lid_stress_time_avg_pa: lid_avg,
        target_pa: cell.target_sigma_pa,
        // Without the ledger nothing is booked: no closure, and nothing to warn of.
        closure_defined: closure.is_some() || !cell.sim.config.ledger,
        dt_s: cell.sim.config.dt,
        stable_dt_s: cell.stable_dt_s(),
    });
    Summary {
        sigma_n_pa: sig,
        sigma_n_pa_stderr: sig_e,
        sigma_n_target_pa: cell.target_sigma_pa,
        lid_stress_pa: lid,
        lid_stress_pa_stderr: lid_e,
        lid_stress_time_avg_pa: lid_avg,
        lid_stress_deviation_rel: Some(lid_avg / cell.target_sigma_pa - 1.0),
        lid_budget: Some(lid_budget),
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
        kinetic_stress_fraction: if settings.kinetic_stress {
            kin / sig
        } else {
            f64::NAN
        },
        max_overlap_ratio: state.max_overlap,
        d_m: d,
        shear_velocity_m_per_s: cell.spec.shear_velocity_m_per_s,
        particles: cell.sim.particles.len(),
        steps: cell.sim.steps,
        dt_s: cell.sim.config.dt,
        strain: cell.strain,
        steady_from_strain: w.first().map_or(f64::NAN, |s| s.strain),
        samples_averaged: w.len(),
        steady: state.steady,
        stop_reason: stop_reason.into(),
        energy_closure_rel: closure,
        energy_work_in_j: ledger(work),
        energy_dissipated_damping_j: ledger(a1.damping - a0.damping),
        energy_dissipated_friction_j: ledger(a1.friction - a0.friction),
        energy_mindlin_stiffness_j: ledger(stiffness),
        ingredients: ingredients(cell, settings),
        wall_s,
        particle_steps_per_s: steps as f64 * cell.sim.particles.len() as f64 / wall_s,
        validity,
        profiles: Some(state.profiles(cell, settings).derived),
    }
}

/// The names of the ingredients a run of `cell` with `settings` switches on: the
/// simulation's ([`crate::engine::sim::Ingredients::names_on`]), then the measurement's.
pub fn ingredients(cell: &ShearCell, settings: &RunSettings) -> Vec<String> {
    let mut v: Vec<String> = cell
        .sim
        .ingredients()
        .names_on()
        .into_iter()
        .map(String::from)
        .collect();
    v.push("contact_records".into());
    if settings.kinetic_stress {
        v.push("kinetic_stress".into());
    }
    v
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
