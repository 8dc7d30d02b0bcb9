//! The simulation: particle store, walls, neighbour list, contact history and the step.
//!
//! All state that determines the future lives in [`Simulation`] (no globals), so a run is a
//! pure function of its initial state and configuration: the same on every thread count
//! and resumable from a copy of this struct.
//!
//! One step (velocity Verlet, see [`crate::engine::integrator`]):
//! 1. half kick and drift;
//! 2. rebuild the neighbour list (with Morton reorder) if some particle moved > skin/2;
//! 3. forces: particle pairs, then walls, then gravity — each optional part a type
//!    chosen once per step outside the loops ([`ingredients`]);
//! 4. half kick; energy ledger and stability checks.
//!
//! Files: [`config`] (run-wide choices), [`ingredients`] (the model's optional parts and
//! their dispatch), [`ledger`] (energy ledger, step sums, timers,
//! contact records), `checks` (stability), [`walls`] (rigid walls), `pairs` (the pair
//! loop's three passes, see [`crate::engine::kernel`]).

mod checks;
pub mod config;
pub mod ingredients;
pub mod ledger;
mod pairs;
mod roofline;
pub mod walls;

pub use config::{Precision, SimConfig};
pub use ingredients::Ingredients;
use ledger::Mark;
pub use ledger::{ContactRecord, EnergyLedger, StageTimes, StepStats};
pub use roofline::{ChainFloors, PassFloors, Roofline, ScatterFloors, StreamFloors};
pub use walls::Wall;

use crate::engine::contact::material::{Material, PairTable};
use crate::engine::domain::Domain;
use crate::engine::history::{HistoryCols, PairHistory};
use crate::engine::integrator;
use crate::engine::kernel::parts::PairSwitches;
use crate::engine::kernel::PairForces;
use crate::engine::neighbor::{morton_order, HorizontalFlow, NeighborList};
use crate::engine::real::{dot, scale, Real};
use crate::engine::simd::{with_lanes, SimdPath};
use crate::engine::store::{Kind, ParticleInit, Particles};
use crate::error::{Error, Result};
use ingredients::{StepParts, WidestStep};

/// A DEM simulation: the particle store, the box, materials, walls, the neighbour list,
/// the contact history and the run-wide configuration, advanced by [`Simulation::step`].
///
/// The state is read through methods (the columns as slices: [`Simulation::particles`]);
/// it changes only through methods that keep the neighbour list, the contact history and
/// the forces consistent with it ([`Simulation::remove_particles`],
/// [`Simulation::add_particles`], [`Simulation::set_velocity`]).
///
/// ```
/// use bagnold::{Domain, Kind, Material, ParticleInit, Particles, SimConfig, Simulation};
///
/// // Two polystyrene spheres of 1 cm approaching each other.
/// let mut p = Particles::new();
/// for (x, v) in [(0.0, 1.0), (0.0101, -1.0)] {
///     p.push(ParticleInit {
///         pos: [x, 0.0, 0.0],
///         vel: [v, 0.0, 0.0],
///         omega: [0.0; 3],
///         radius: 0.005,
///         density: 1050.0,
///         kind: Kind::Free,
///         material: 0,
///         group: 0,
///     });
/// }
/// let config = SimConfig::new(1e-7, 0.001);
/// let mut sim =
///     Simulation::new(p, Domain::open(), vec![Material::seed_polystyrene()], vec![], config)?;
/// sim.run(1000)?;
/// // They have touched and pushed each other apart.
/// assert!(sim.particles().velocities().x()[0] < 1.0);
/// # Ok::<(), bagnold::Error>(())
/// ```
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    pub(crate) particles: Particles,
    pub(crate) domain: Domain,
    pub(crate) materials: Vec<Material>,
    table: PairTable,
    pub(crate) walls: Vec<Wall>,
    /// Contact history per wall, per particle (current order).
    wall_hist: Vec<HistoryCols>,
    /// The wall histories the last force pass read (see `hist_prev`).
    wall_hist_prev: Vec<HistoryCols>,
    pub(crate) nlist: NeighborList,
    /// Contact history of the neighbour pairs that touched in the last force pass.
    hist: PairHistory,
    /// The history the last force pass read (aligned with the current list): a force pass
    /// of the current state from it gives the last pass's forces and histories again, so
    /// edits between steps (particles added or removed, a velocity set, contacts recorded
    /// for a measurement) recompute the forces without advancing the history twice.
    hist_prev: PairHistory,
    /// Scratch of the force passes: the touching pairs, where each finds its history in
    /// `hist.states`, and the law's results. Each pass writes before it reads them, so a
    /// checkpoint leaves them out.
    #[serde(skip)]
    touching: Vec<u32>,
    /// The filter's records of x, y, z, r per particle (see `kernel::filter_with`).
    #[serde(skip)]
    filter_rec: Vec<[f64; 4]>,
    /// The force pass's (vx, vy, vz, m) and (ωx, ωy, ωz, 0) per particle (see
    /// `kernel::fill_motion_records`).
    #[serde(skip)]
    motion_rec: Vec<[f64; 4]>,
    #[serde(skip)]
    spin_rec: Vec<[f64; 4]>,
    #[serde(skip)]
    hist_src: Vec<u32>,
    #[serde(skip)]
    pair_out: PairForces,
    pub(crate) config: SimConfig,
    pub(crate) time: f64,
    pub(crate) steps: u64,
    pub(crate) ledger: EnergyLedger,
    pub(crate) stats: StepStats,
    pub(crate) times: StageTimes,
    /// Total force each wall exerts on the particles, from the last force pass.
    pub(crate) wall_force: Vec<[f64; 3]>,
    /// The flow the scene imposes, used only to rebuild the neighbour list less often: its
    /// form is fitted to the particles at each build (`list_flow`).
    pub(crate) reference_flow: Option<HorizontalFlow>,
    /// The flow the rebuild test takes out until the next build: `reference_flow`'s form
    /// fitted to the particles at the last build ([`HorizontalFlow::fitted`]).
    list_flow: Option<HorizontalFlow>,
    /// The rebuild test takes out `reference_flow` itself, not a fit (for the bench of
    /// what the fit saves, [`Self::set_imposed_flow_only`]).
    pub(crate) imposed_flow_only: bool,
    built_at: f64,
    /// Indices of the kinematic particles (refreshed at every reorder).
    kinematic: Vec<u32>,
    /// When set, the force pass fills `contacts`.
    pub record_contacts: bool,
    /// Filled by the force pass when `record_contacts` is set (cleared by every pass).
    #[serde(skip)]
    pub contacts: Vec<ContactRecord>,
    forces_valid: bool,
    /// The last force pass recorded its contacts (in `contacts`). Not in a checkpoint,
    /// as `contacts` is not: a resumed run records them again when asked.
    #[serde(skip)]
    contacts_recorded: bool,
    /// Keep the columns at their addresses across reorders (see `set_pinned_columns`).
    /// The embedder's setting for its views into this process's memory, so not in a
    /// checkpoint (a resumed simulation starts unpinned; the order of the particles does
    /// not depend on it).
    #[serde(skip)]
    pinned_columns: bool,
    /// The SIMD code the kernels run when `config.simd` is set ([`SimdPath::selected`]
    /// unless set). A property of the machine, not of the run (every path gives the same
    /// bits), so not in a checkpoint: a resumed simulation takes this machine's.
    #[serde(skip)]
    simd_path: SimdPath,
    /// Run every step with all step parts compiled in (see [`ingredients::WidestStep`]);
    /// for the bench that measures what compiled-in but unused parts cost. Bitwise the
    /// same results.
    #[serde(skip)]
    pub(crate) widest_step: bool,
    /// Time the stages of each step into `times` (see [`Self::set_stage_timing`]).
    #[serde(skip)]
    stage_timing: bool,
    /// Changes whenever `kinematic` is refreshed (see [`Self::kinematic_generation`]); a
    /// simulation read back from a checkpoint starts at a fresh one.
    #[serde(skip, default = "next_kinematic_generation")]
    kinematic_generation: u64,
}

/// The next [`Simulation::kinematic_generation`]: unique in the process.
static KINEMATIC_GENERATION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

fn next_kinematic_generation() -> u64 {
    KINEMATIC_GENERATION.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Simulation {
    /// A simulation of `particles` in `domain`, with `materials` (indexed by each particle's
    /// and wall's `material`), rigid `walls` and `config`; builds the neighbour list and
    /// computes the forces of the initial state. Errors name the bad value: a material out
    /// of range, a particle of a rigid material, a time step or skin that is not positive.
    pub fn new(
        particles: Particles,
        domain: Domain,
        materials: Vec<Material>,
        walls: Vec<Wall>,
        config: SimConfig,
    ) -> Result<Self> {
        for (k, m) in materials.iter().enumerate() {
            m.validate(&format!("materials[{k}]"))?;
        }
        if !(config.dt.is_finite() && config.dt > 0.0) {
            return Err(Error::invalid("dt", config.dt, "a finite time step > 0 s"));
        }
        if !(config.local_damping >= 0.0 && config.local_damping < 1.0) {
            return Err(Error::invalid(
                "local_damping",
                config.local_damping,
                "a coefficient in [0, 1) (0: off; PFC3D's default is 0.7)",
            ));
        }
        if !config.ledger && config.check_every > 0 {
            return Err(Error::invalid(
                "check_every",
                config.check_every,
                "0 when the energy ledger is off (the energy check reads the ledger)",
            ));
        }
        if !(config.skin.is_finite() && config.skin >= 0.0) {
            return Err(Error::invalid(
                "skin",
                config.skin,
                "a finite length >= 0 m",
            ));
        }
        let nmat = materials.len();
        if let Some(bad) = particles
            .cold
            .material
            .iter()
            .find(|&&m| m as usize >= nmat)
        {
            return Err(Error::invalid(
                "particle material index",
                bad,
                "an index into the material table",
            ));
        }
        // A rigid material is for walls only: two rigid bodies in contact have no
        // compliance (the pair table has no coefficients for them).
        if let Some(i) = particles
            .cold
            .material
            .iter()
            .position(|&m| materials[m as usize].rigid)
        {
            return Err(Error::invalid(
                format!("particle {i} material"),
                particles.cold.material[i],
                "the index of a non-rigid material (rigid materials are for walls)",
            ));
        }
        for (k, w) in walls.iter().enumerate() {
            if w.material as usize >= nmat {
                return Err(Error::invalid(
                    format!("walls[{k}].material"),
                    w.material,
                    "an index into the material table",
                ));
            }
        }
        let table = PairTable::new(&materials)?;
        let n = particles.len();
        let nw = walls.len();
        let mut sim = Self {
            particles,
            domain,
            materials,
            table,
            walls,
            wall_hist: vec![HistoryCols::zeros(n); nw],
            wall_hist_prev: vec![HistoryCols::zeros(n); nw],
            nlist: NeighborList::new(config.skin),
            hist: PairHistory::default(),
            hist_prev: PairHistory::default(),
            touching: Vec::new(),
            filter_rec: Vec::new(),
            motion_rec: Vec::new(),
            spin_rec: Vec::new(),
            hist_src: Vec::new(),
            pair_out: PairForces::default(),
            config,
            time: 0.0,
            steps: 0,
            ledger: EnergyLedger::default(),
            stats: StepStats::default(),
            times: StageTimes::default(),
            wall_force: vec![[0.0; 3]; nw],
            reference_flow: None,
            list_flow: None,
            imposed_flow_only: false,
            kinematic: Vec::new(),
            built_at: 0.0,
            record_contacts: false,
            contacts: Vec::new(),
            forces_valid: false,
            contacts_recorded: false,
            pinned_columns: false,
            simd_path: SimdPath::selected()?,
            widest_step: false,
            stage_timing: false,
            kinematic_generation: 0,
        };
        sim.refresh_kinematic();
        with_lanes!(sim.config.simd, sim.simd_path, L => sim.prepare::<L>())?;
        sim.ledger.initial_energy = sim.system_energy();
        Ok(sim)
    }

    /// The pair coefficients of every pair of materials.
    #[doc(hidden)]
    pub fn pair_table(&self) -> &PairTable {
        &self.table
    }

    /// Contacts between materials `a` and `b` without dashpots ([`PairTable::undamp`]).
    pub fn undamp_pair(&mut self, a: u16, b: u16) -> Result<()> {
        self.table.undamp(a, b)
    }

    /// Free kinetic energy (translation + rotation) plus elastic energy of the contacts.
    pub fn system_energy(&self) -> f64 {
        let (h, c) = (&self.particles.hot, &self.particles.cold);
        let mut e = 0.0;
        for i in 0..self.particles.len() {
            if c.kind[i] == Kind::Free {
                let v = h.vel.get(i);
                let w = h.omega.get(i);
                e += 0.5 * c.mass[i] * dot(v, v) + 0.5 * c.inertia[i] * dot(w, w);
            }
        }
        e + self.stats.elastic_energy
    }

    /// Energy closure: (E_now − E_0) − W_in − S + D, zero for an exact integrator
    /// (S: energy the Mindlin stiffness changes created).
    pub fn energy_residual(&self) -> f64 {
        self.system_energy()
            - self.ledger.initial_energy
            - self.ledger.work_in
            - self.ledger.mindlin_stiffness
            + self.ledger.dissipated()
    }

    /// Build the neighbour list and compute forces for the current state.
    fn prepare<L: Real>(&mut self) -> Result<()> {
        let h = &mut self.particles.hot;
        h.vel_pred = h.vel.clone();
        h.omega_pred = h.omega.clone();
        self.rebuild_with::<L>()?;
        self.compute_forces::<L>();
        self.check_overlap()?;
        self.forces_valid = true;
        Ok(())
    }

    /// Recompute the forces after an edit, from the history the last force pass read
    /// (see `hist_prev`); `rebuild` when the particle set changed.
    fn refresh<L: Real>(&mut self, rebuild: bool) -> Result<()> {
        if rebuild {
            self.rebuild_with::<L>()?;
        }
        self.compute_forces::<L>();
        self.check_overlap()?;
        self.forces_valid = true;
        Ok(())
    }

    /// Force a neighbour rebuild (and reorder) now, keeping contact history.
    pub fn rebuild(&mut self) -> Result<()> {
        with_lanes!(self.config.simd, self.simd_path, L => self.rebuild_keeping::<L>(true))
    }

    fn rebuild_with<L: Real>(&mut self) -> Result<()> {
        self.rebuild_keeping::<L>(false)
    }

    /// The rebuild; `keep_prev` also carries the history the last pass read onto the new
    /// list (between steps, where it is aligned with the old list and an edit may need it;
    /// inside a step it is stale and the next pass replaces it).
    fn rebuild_keeping<L: Real>(&mut self, keep_prev: bool) -> Result<()> {
        let t0 = Mark::now(self.stage_timing);
        // Wrap positions into the periodic box.
        let dom = self.domain;
        for (k, col) in self.particles.hot.pos.cols_mut().into_iter().enumerate() {
            if dom.periodic[k] {
                for x in col.iter_mut() {
                    *x = dom.wrap_coord(k, *x);
                }
            }
        }
        if self.config.morton_reorder {
            let order = morton_order(
                &self.particles.hot.pos,
                &self.particles.cold.radius,
                &self.domain,
                self.config.skin,
            )?;
            // Relabels the old list too, so its pairs below are in the new order. Between
            // steps (`keep_prev`) the forces stay valid; else the force pass that follows
            // overwrites them, so they are not moved.
            self.reorder(&order, keep_prev);
        }
        let t1 = Mark::now(self.stage_timing);
        let saved = self.hist.save(&self.nlist, self.particles.len());
        let saved_prev = keep_prev.then(|| self.hist_prev.save(&self.nlist, self.particles.len()));
        let t2 = Mark::now(self.stage_timing);
        let p = &self.particles;
        let built = self.nlist.build::<L>(
            &p.hot.pos,
            &p.cold.radius,
            &p.cold.kind,
            &self.domain,
            self.config.parallel_min,
        );
        if let Err(e) = built {
            // The forces may not have followed the reorder: the next step recomputes them.
            self.forces_valid = false;
            return Err(e);
        }
        self.built_at = self.time;
        self.fit_list_flow();
        let t3 = Mark::now(self.stage_timing);
        self.hist.restore(&self.nlist, &saved);
        if let Some(saved) = saved_prev {
            self.hist_prev.restore(&self.nlist, &saved);
        }
        let tm = &mut self.times;
        tm.rebuild_reorder_s += t1.since(t0);
        tm.rebuild_build_s += t3.since(t2);
        tm.rebuild_history_s += t2.since(t1) + t3.elapsed();
        Ok(())
    }

    /// Permute particles (and their wall histories, the neighbour list and the contact
    /// history with them) so new index k holds old `order[k]`.
    pub fn apply_order(&mut self, order: &[usize]) {
        self.reorder(order, true);
    }

    /// [`Self::apply_order`], the force and torque columns moved too with `forces`.
    fn reorder(&mut self, order: &[usize], forces: bool) {
        self.particles
            .permute_in(order, self.pinned_columns, forces);
        for h in self.wall_hist.iter_mut().chain(&mut self.wall_hist_prev) {
            h.permute(order);
        }
        self.nlist.relabel(order, self.config.parallel_min);
        self.refresh_kinematic();
    }

    fn refresh_kinematic(&mut self) {
        let kind = &self.particles.cold.kind;
        self.kinematic = (0..kind.len() as u32)
            .filter(|&i| kind[i as usize] == Kind::Kinematic)
            .collect();
        self.kinematic_generation = next_kinematic_generation();
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<()> {
        if self.widest_step {
            return with_lanes!(self.config.simd, self.simd_path, L => self.step_with::<L, WidestStep>());
        }
        let parts = self.step_switches();
        with_lanes!(self.config.simd, self.simd_path, L => crate::with_step_parts!(parts, S => self.step_with::<L, S>()))
    }

    /// The step parts on: gravity, walls, the ledger.
    fn step_switches(&self) -> (bool, bool, bool) {
        let c = &self.config;
        (c.gravity.is_some(), !self.walls.is_empty(), c.ledger)
    }

    /// The pair parts of the next force pass.
    fn pair_switches(&self) -> PairSwitches {
        let c = &self.config;
        PairSwitches {
            friction: c.parts.friction,
            damping: c.parts.damping,
            rotation: c.rotation,
            ledger: c.ledger,
        }
    }

    /// Rebuild the neighbour list for the particles' departures from the flow the scene
    /// imposes ([`Self::reference_flow`]) itself, not from one of its form fitted at each
    /// build: on from now (the test holds for any such flow at any step), off from the next
    /// build (the flow in use until then is a bound as well). Another
    /// schedule of rebuilds, so other bits, the same results statistically; for the bench
    /// of what the fit saves.
    #[doc(hidden)]
    pub fn set_imposed_flow_only(&mut self, on: bool) {
        self.imposed_flow_only = on;
        if on {
            self.list_flow = self.reference_flow;
        }
    }

    /// Run every step with all step parts compiled in (gravity, walls, ledger), each
    /// skipped at run time when the simulation does not have it, instead of the step
    /// compiled for this simulation's parts. Bitwise the same results; for the bench of
    /// what compiled-in but unused parts cost.
    #[doc(hidden)]
    pub fn set_widest_step(&mut self, on: bool) {
        self.widest_step = on;
    }

    fn step_with<L: Real, S: StepParts>(&mut self) -> Result<()> {
        if !self.forces_valid {
            self.refresh::<L>(false)?;
        }
        let dt = self.config.dt;
        let timing = self.stage_timing;
        let t0 = Mark::now(timing);
        let par = self.particles.len() >= self.config.parallel_min;
        let p_before = if S::LEDGER && self.config.ledger {
            self.external_power::<S>(par)
        } else {
            0.0
        };
        let t1 = Mark::now(timing);
        integrator::kick_drift(
            &mut self.particles,
            dt,
            self.config.rotation,
            self.config.predict_velocity,
            par,
        );
        if S::WALLS {
            for w in &mut self.walls {
                for k in 0..3 {
                    w.point[k] += w.velocity[k] * dt;
                }
            }
        }
        // Positions are now at t + dt.
        self.time += dt;
        let t2 = Mark::now(timing);
        let motion = self.nlist.motion::<L>(
            &self.particles.hot.pos,
            &self.domain,
            self.list_flow.as_ref(),
            self.time - self.built_at,
            self.config.parallel_min,
        );
        match motion {
            Some(m) if !self.nlist.outgrown(m) => {
                // Only the pairs this motion can have closed are tested for contact.
                let bound = self.nlist.pair_bound(m);
                self.nlist.limit_to(bound);
            }
            _ => {
                self.rebuild_with::<L>()?;
                self.nlist.limit_to(0.0);
            }
        }
        let t3 = Mark::now(timing);
        self.compute_forces_with::<L, S>();
        let t4 = Mark::now(timing);
        let p_after = if S::LEDGER && self.config.ledger {
            self.external_power::<S>(par)
        } else {
            0.0
        };
        let t5 = Mark::now(timing);
        integrator::half_kick(&mut self.particles, dt, self.config.rotation, par);
        let t6 = Mark::now(timing);
        if S::LEDGER && self.config.ledger {
            self.ledger.book(p_before, p_after, &self.stats, dt);
        }
        self.steps += 1;
        // Every 64 steps: a non-finite value propagates to all columns within a few
        // steps, and the sums cost a pass over the hot columns.
        if self.steps.is_multiple_of(64) {
            self.check_finite()?;
        }
        self.check_overlap()?;
        if self.config.check_every > 0 && self.steps.is_multiple_of(self.config.check_every) {
            self.check_energy()?;
        }
        let t7 = Mark::now(timing);
        let tm = &mut self.times;
        tm.integrate_s += t2.since(t1) + t6.since(t5);
        tm.neighbor_s += t3.since(t2);
        // compute_forces booked filter, force and scatter itself.
        tm.other_s += t1.since(t0) + t5.since(t4) + t7.since(t6);
        Ok(())
    }

    /// Recompute the forces of the current state (no time advance): the force pass alone,
    /// for benchmarks and for callers that changed positions or velocities by hand.
    /// Contact history advances as in a step.
    pub fn recompute_forces(&mut self) {
        with_lanes!(self.config.simd, self.simd_path, L => self.compute_forces::<L>())
    }

    /// Advance `n` steps.
    pub fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Power put into the free particles by kinematic particles, moving walls and gravity
    /// (the parts `S` compiled in); the kinematic power's parts in parallel with `par`.
    fn external_power<S: StepParts>(&self, par: bool) -> f64 {
        let mut p = integrator::kinematic_power(&self.particles, &self.kinematic, par);
        if S::WALLS {
            for (w, f) in self.walls.iter().zip(&self.wall_force) {
                // The wall pushes the particles with f; the agent moving it supplies that
                // power.
                p += dot(*f, w.velocity);
            }
        }
        if let (true, Some(g)) = (S::GRAVITY, self.config.gravity) {
            let (h, c) = (&self.particles.hot, &self.particles.cold);
            for i in 0..self.particles.len() {
                if c.kind[i] == Kind::Free {
                    p += c.mass[i] * dot(g, h.vel.get(i));
                }
            }
        }
        p
    }

    /// The forces of the current state outside a step, with the step parts this
    /// simulation has.
    fn compute_forces<L: Real>(&mut self) {
        let parts = self.step_switches();
        crate::with_step_parts!(parts, S => self.compute_forces_with::<L, S>())
    }

    /// Zero forces, then add pair, wall (`S::WALLS`) and body (`S::GRAVITY`) forces; the
    /// pair model's parts become a type once here, outside the loops.
    fn compute_forces_with<L: Real, S: StepParts>(&mut self) {
        let t0 = Mark::now(self.stage_timing);
        // The pair scatter sets (not adds) forces and torques; walls and gravity add.
        self.stats = StepStats::default();
        self.contacts.clear();
        self.contacts_recorded = self.record_contacts;
        let parts = self.pair_switches();
        self.times.scatter_s += t0.elapsed();
        crate::with_pair_parts!(parts, P => self.pair_forces::<L, P>());
        let t1 = Mark::now(self.stage_timing);
        if S::WALLS && !self.walls.is_empty() {
            if self.record_contacts {
                crate::with_pair_parts!(parts, P => self.wall_forces::<P, true>());
            } else {
                crate::with_pair_parts!(parts, P => self.wall_forces::<P, false>());
            }
        }
        if let (true, Some(g)) = (S::GRAVITY, self.config.gravity) {
            let (h, c) = (&mut self.particles.hot, &self.particles.cold);
            for i in 0..c.mass.len() {
                if c.kind[i] == Kind::Free {
                    h.force.add(i, scale(g, c.mass[i]));
                }
            }
        }
        // Off (α = 0) in every scene but the loose rows' PFC variant: one test per pass.
        if self.config.local_damping > 0.0 {
            self.stats.local_damping_power = integrator::local_damping(
                &mut self.particles,
                self.config.local_damping,
                self.config.rotation,
            );
        }
        self.times.other_s += t1.elapsed();
    }

    /// Stored shear force of the pair of particles with ids `a` and `b` (force on `a`),
    /// if they are in the neighbour list.
    pub fn shear_history(&self, a: u32, b: u32) -> Option<[f64; 3]> {
        let ids = &self.particles.cold.id;
        let stored = |k: usize| self.hist.get(k as u32).shear;
        (0..self.nlist.len()).find_map(|k| {
            let (ia, ib) = (ids[self.nlist.i[k] as usize], ids[self.nlist.j[k] as usize]);
            if (ia, ib) == (a, b) {
                Some(stored(k))
            } else if (ia, ib) == (b, a) {
                Some(scale(stored(k), -1.0))
            } else {
                None
            }
        })
    }

    /// A hash of everything the run's future depends on (positions, velocities, spins,
    /// forces, torques, contact history) and of its energy ledger, value by value in their
    /// bits: two runs (two thread counts, two builds of the engine) with the same hash
    /// reached the same state. The hasher is std's with fixed keys, the same in every
    /// process.
    pub fn state_hash(&self) -> u64 {
        use std::hash::Hasher;
        let mut hs = std::collections::hash_map::DefaultHasher::new();
        let bits = |hs: &mut std::collections::hash_map::DefaultHasher, c: &[f64]| {
            c.iter().for_each(|v| hs.write_u64(v.to_bits()))
        };
        let h = &self.particles.hot;
        for col in [&h.pos, &h.vel, &h.omega, &h.force, &h.torque] {
            col.cols().into_iter().for_each(|c| bits(&mut hs, c));
        }
        self.hist.pairs.iter().for_each(|&k| hs.write_u32(k));
        let states = &self.hist.states;
        let history = states.shear.cols().into_iter().chain([&states.ks[..]]);
        for c in history.chain(states.damping.cols()) {
            bits(&mut hs, c);
        }
        let l = &self.ledger;
        let sums = [
            l.work_in,
            l.damping_normal,
            l.damping_tangential,
            l.friction_slip,
            l.mindlin_stiffness,
            self.stats.elastic_energy,
        ];
        bits(&mut hs, &sums);
        hs.finish()
    }

    /// The contact history as the next force pass reads it: the neighbour pairs
    /// (indices into `nlist`, ascending) that touched in the last pass, and their states
    /// (entry `c` for pair `c`, the shear force on `nlist.i`; one zero entry follows).
    #[doc(hidden)]
    pub fn contact_history(&self) -> (&[u32], &HistoryCols) {
        (&self.hist.pairs, &self.hist.states)
    }

    /// Indices of the kinematic particles in the current order, ascending.
    pub fn kinematic(&self) -> &[u32] {
        &self.kinematic
    }

    /// A number that changes whenever [`Self::kinematic`] may have (a reorder, particles
    /// added or removed, a simulation read back from a checkpoint), unique in the process.
    /// A caller keeping a list derived from the kinematic particles' indices refreshes it
    /// when this differs from the value it kept.
    pub fn kinematic_generation(&self) -> u64 {
        self.kinematic_generation
    }

    /// Index of the particle with stable id `id` in the current order.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.particles.cold.id.iter().position(|&x| x == id)
    }

    /// The particle store: every column as a slice, in the current order (indices change
    /// at each neighbour rebuild's reorder; [`Particles::ids`] are stable).
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The box.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// The material table (a particle's or wall's `material` indexes it).
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The rigid walls, at their current positions.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// Total force each wall exerted on the particles in the last force pass (N).
    pub fn wall_force_totals(&self) -> &[[f64; 3]] {
        &self.wall_force
    }

    /// The run-wide configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The energy ledger: work put in and energy dissipated since the start.
    pub fn ledger(&self) -> &EnergyLedger {
        &self.ledger
    }

    /// Sums over the contacts of the last force pass.
    pub fn stats(&self) -> &StepStats {
        &self.stats
    }

    /// Wall time spent in each stage of the steps run with the stage timers on (see
    /// [`Self::set_stage_timing`]; all zero if they never were).
    pub fn stage_times(&self) -> &StageTimes {
        &self.times
    }

    /// Time each stage of the step from now on (`bagnold bench` does, for its shares) or
    /// stop. Off by default: the timers read the clock sixteen times a step (3.8 % of
    /// `bagnold paper --quick`'s samples on a Zen 5). Results do not depend on it.
    pub fn set_stage_timing(&mut self, on: bool) {
        self.stage_timing = on;
    }

    /// Neighbour list builds since the start.
    pub fn neighbor_builds(&self) -> u64 {
        self.nlist.builds
    }

    /// Pairs in the neighbour list.
    pub fn neighbor_pairs(&self) -> usize {
        self.nlist.len()
    }

    /// The neighbour list (internal; for tests).
    #[doc(hidden)]
    pub fn neighbor_list(&self) -> &NeighborList {
        &self.nlist
    }

    /// The flow a scene imposes, if any (its form, fitted at each build, is used only to
    /// rebuild the list less often).
    pub fn reference_flow(&self) -> Option<&HorizontalFlow> {
        self.reference_flow.as_ref()
    }

    /// Set the flow the scene imposes: the neighbour list is rebuilt for the particles'
    /// departures from a flow of its form fitted to them now and at each build
    /// ([`HorizontalFlow::fitted`]; its `z0` kept); `None`: from all their motion. The
    /// results do not depend on it beyond rounding.
    pub fn set_reference_flow(&mut self, flow: Option<HorizontalFlow>) {
        self.reference_flow = flow;
        // Fitted now too, as at a build, so the list already built follows it: two
        // simulations of the same particles given the same flow test the same motion.
        self.fit_list_flow();
    }

    /// The flow the rebuild test takes out: `reference_flow`'s form fitted to the
    /// particles as they are now (or `reference_flow` itself with
    /// [`Self::set_imposed_flow_only`]).
    fn fit_list_flow(&mut self) {
        let (h, c) = (&self.particles.hot, &self.particles.cold);
        self.list_flow = match self.reference_flow {
            Some(f) if !self.imposed_flow_only => {
                Some(f.fitted(&h.pos, &h.vel, &c.kind, self.config.parallel_min))
            }
            f => f,
        };
    }

    /// Whether each force pass records its contacts ([`Simulation::contacts`]).
    pub fn record_contacts(&self) -> bool {
        self.record_contacts
    }

    /// Record the contacts of the following force passes (the measurement sphere's stress
    /// needs them); off by default, as it costs a store per contact.
    pub fn set_record_contacts(&mut self, on: bool) {
        self.record_contacts = on;
    }

    /// The contacts of the last force pass, if it recorded them.
    pub fn contacts(&self) -> &[ContactRecord] {
        &self.contacts
    }

    /// Keep every particle column at its address across steps (true), so that a view of a
    /// column held by another runtime (a NumPy array, a C pointer) stays valid and shows
    /// the current values; a neighbour rebuild's reorder then copies each column back
    /// instead of swapping buffers (one copy of the store per rebuild). The results are
    /// bitwise the same. Adding or removing particles still moves the columns.
    pub fn set_pinned_columns(&mut self, on: bool) {
        self.pinned_columns = on;
    }

    /// Use the SIMD kernels (true) or the scalar reference (false); the results are
    /// bitwise the same.
    pub fn set_simd(&mut self, on: bool) {
        self.config.simd = on;
    }

    /// Evaluate the contact law in f64 or in f32 lanes (see [`Precision`]); a different
    /// trajectory, not a different speed of the same one.
    pub fn set_precision(&mut self, precision: Precision) {
        self.config.precision = precision;
    }

    /// Run the SIMD kernels on `path` (an error if this CPU cannot run it); the results
    /// are bitwise the same on every path.
    pub fn set_simd_path(&mut self, path: SimdPath) -> Result<()> {
        self.simd_path = path.check()?;
        Ok(())
    }

    /// The SIMD code the kernels run when SIMD is on (see [`Self::set_simd_path`]).
    pub fn simd_path(&self) -> SimdPath {
        self.simd_path
    }

    /// Passes over at least this many items run in parallel on the caller's rayon pool
    /// (the results are bitwise the same on any thread count).
    pub fn set_parallel_min(&mut self, items: usize) {
        self.config.parallel_min = items;
    }

    /// Set the velocity (m/s) of the particle at `index` between steps. The forces are
    /// recomputed from the contact history the last force pass read (so the history does
    /// not advance twice) at the next step or [`Simulation::refresh_forces`]; the energy
    /// ledger books the change of kinetic energy as an edit, not as work.
    pub fn set_velocity(&mut self, index: usize, v: [f64; 3]) -> Result<()> {
        let n = self.particles.len();
        if index >= n {
            return Err(Error::invalid(
                "particle index",
                index,
                &format!("an index below the {n} particles"),
            ));
        }
        if !v.iter().all(|x| x.is_finite()) {
            return Err(Error::invalid(
                "velocity",
                format!("{v:?}"),
                "finite components (m/s)",
            ));
        }
        if self.particles.cold.kind[index] == Kind::Free {
            let (old, m) = (
                self.particles.hot.vel.get(index),
                self.particles.cold.mass[index],
            );
            self.ledger.initial_energy += 0.5 * m * (dot(v, v) - dot(old, old));
        }
        self.rewind();
        let h = &mut self.particles.hot;
        h.vel.set(index, v);
        h.vel_pred.set(index, v);
        Ok(())
    }

    /// Recompute the forces now if an edit ([`Simulation::set_velocity`]) left them stale;
    /// otherwise nothing.
    pub fn refresh_forces(&mut self) -> Result<()> {
        if self.forces_valid {
            return Ok(());
        }
        with_lanes!(self.config.simd, self.simd_path, L => self.refresh::<L>(false))
    }

    /// The contacts of the current state, recorded without changing the run: if the last
    /// force pass did not record them, a pass from the history it read fills them and the
    /// forces, torques, histories and sums are then put back as they were (bitwise). Such
    /// a pass reads the current velocities, half a kick after the ones the step's pass
    /// read, so its contact forces differ from that pass's by the damping of that kick.
    pub(crate) fn ensure_contacts(&mut self) -> Result<()> {
        if self.contacts_recorded {
            return Ok(());
        }
        let h = &self.particles.hot;
        let kept = (
            h.force.clone(),
            h.torque.clone(),
            self.hist.clone(),
            self.hist_prev.clone(),
            self.wall_hist.clone(),
            self.wall_hist_prev.clone(),
            self.stats,
            self.wall_force.clone(),
            self.forces_valid,
        );
        self.rewind();
        let record = std::mem::replace(&mut self.record_contacts, true);
        let out = with_lanes!(self.config.simd, self.simd_path, L => self.refresh::<L>(false));
        self.record_contacts = record;
        let h = &mut self.particles.hot;
        // Copied back, not swapped in: the columns stay at their addresses, which views a
        // foreign runtime holds rely on (`set_pinned_columns`).
        h.force.copy_from(&kept.0);
        h.torque.copy_from(&kept.1);
        (self.hist, self.hist_prev) = (kept.2, kept.3);
        (self.wall_hist, self.wall_hist_prev) = (kept.4, kept.5);
        (self.stats, self.wall_force, self.forces_valid) = (kept.6, kept.7, kept.8);
        out
    }

    /// Put back the history the last force pass read, so that the next pass recomputes
    /// that pass instead of advancing the history again.
    fn rewind(&mut self) {
        if self.forces_valid {
            let c = &self.config;
            // The pairs keep a history with friction, or for the ledger's dashpot forces
            // (as `PairParts::HISTORY`).
            if c.parts.friction || (c.ledger && c.parts.damping) {
                std::mem::swap(&mut self.hist, &mut self.hist_prev);
                std::mem::swap(&mut self.wall_hist, &mut self.wall_hist_prev);
            }
            self.forces_valid = false;
        }
    }

    /// Remove the particles with stable ids `ids` between steps. The neighbour list is
    /// rebuilt, the contact history of every remaining pair is kept (pairs with a removed
    /// particle lose theirs), and the forces are recomputed from the history the last
    /// force pass read, without the removed particles: before the first step this is
    /// bitwise the scene built without them; later the recomputed pass reads the
    /// velocities after the step's last half kick (the step's pass read them before it).
    /// The energy ledger books the energy removed as an edit, not as dissipation.
    pub fn remove_particles(&mut self, ids: &[u32]) -> Result<()> {
        if ids.is_empty() {
            return Ok(());
        }
        let mut want = ids.to_vec();
        want.sort_unstable();
        if let Some(w) = want.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid("particle id", w[0], "each id once"));
        }
        let n = self.particles.len();
        let gone: Vec<bool> = (0..n)
            .map(|i| want.binary_search(&self.particles.cold.id[i]).is_ok())
            .collect();
        let found = gone.iter().filter(|&&g| g).count();
        if found != want.len() {
            let missing = want
                .iter()
                .find(|id| !self.particles.cold.id.contains(id))
                .copied()
                .unwrap_or_default();
            return Err(Error::invalid(
                "particle id",
                missing,
                "the id of a particle in the simulation",
            ));
        }
        let e0 = self.system_energy();
        self.rewind();
        // Removed particles last, the others in their order, then cut off.
        let order: Vec<usize> = (0..n)
            .filter(|&i| !gone[i])
            .chain((0..n).filter(|&i| gone[i]))
            .collect();
        self.apply_order(&order);
        let keep = n - found;
        self.particles.truncate(keep);
        for h in self.wall_hist.iter_mut().chain(&mut self.wall_hist_prev) {
            h.truncate(keep);
        }
        let map = self.nlist.retain_below(keep);
        self.hist.remap_pairs(&map);
        self.hist_prev.remap_pairs(&map);
        self.refresh_kinematic();
        with_lanes!(self.config.simd, self.simd_path, L => self.refresh::<L>(true))?;
        self.ledger.initial_energy += self.system_energy() - e0;
        Ok(())
    }

    /// Add particles between steps; returns their stable ids (new, above every id in
    /// use). The neighbour list is rebuilt with every contact history kept, and the forces
    /// recomputed from the history the last force pass read, with these particles (their
    /// contacts start without history), as [`Simulation::remove_particles`] does. The energy ledger books the energy added
    /// as an edit, not as work. A particle placed deep inside another fails the overlap
    /// check (an error, with the particles added).
    pub fn add_particles(&mut self, inits: &[ParticleInit]) -> Result<Vec<u32>> {
        let nmat = self.materials.len();
        for (k, p) in inits.iter().enumerate() {
            let m = p.material as usize;
            if m >= nmat || self.materials[m].rigid {
                return Err(Error::invalid(
                    format!("particles[{k}].material"),
                    p.material,
                    "the index of a non-rigid material in the table",
                ));
            }
            if !(p.radius.is_finite() && p.radius > 0.0) {
                return Err(Error::invalid(
                    format!("particles[{k}].radius"),
                    p.radius,
                    "a finite radius > 0 m",
                ));
            }
            if !(p.density.is_finite() && p.density > 0.0) {
                return Err(Error::invalid(
                    format!("particles[{k}].density"),
                    p.density,
                    "a finite density > 0 kg/m^3",
                ));
            }
            if !p
                .pos
                .iter()
                .chain(&p.vel)
                .chain(&p.omega)
                .all(|x| x.is_finite())
            {
                return Err(Error::invalid(
                    format!("particles[{k}]"),
                    format!("pos {:?} vel {:?} omega {:?}", p.pos, p.vel, p.omega),
                    "finite position, velocity and spin",
                ));
            }
        }
        if inits.is_empty() {
            return Ok(Vec::new());
        }
        let e0 = self.system_energy();
        self.rewind();
        let first = self.particles.cold.id.iter().max().map_or(0, |&m| m + 1);
        let mut ids = Vec::with_capacity(inits.len());
        for (id, p) in (first..).zip(inits) {
            let i = self.particles.push(*p);
            self.particles.cold.id[i] = id;
            ids.push(id);
        }
        let n = self.particles.len();
        for h in self.wall_hist.iter_mut().chain(&mut self.wall_hist_prev) {
            h.resize(n);
        }
        self.refresh_kinematic();
        with_lanes!(self.config.simd, self.simd_path, L => self.refresh::<L>(true))?;
        self.ledger.initial_energy += self.system_energy() - e0;
        Ok(ids)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::store::ParticleInit;

    fn one_sphere(material: u16) -> Particles {
        let mut p = Particles::new();
        p.push(ParticleInit {
            pos: [0.0, 0.0, 0.1],
            vel: [0.0; 3],
            omega: [0.0; 3],
            radius: 0.01,
            density: 1000.0,
            kind: Kind::Free,
            material,
            group: 0,
        });
        p
    }

    #[test]
    fn a_particle_of_rigid_material_is_refused() {
        let m = Material::seed_polystyrene();
        let mats = vec![m, Material::rigid_wall_for(&m)];
        let cfg = SimConfig::new(1e-6, 0.001);
        let err = Simulation::new(one_sphere(1), Domain::open(), mats.clone(), vec![], cfg)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("particle 0 material") && err.contains("rigid"),
            "{err}"
        );
        assert!(Simulation::new(one_sphere(0), Domain::open(), mats, vec![], cfg).is_ok());
    }
}
