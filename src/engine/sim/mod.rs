//! The simulation: particle store, walls, neighbour list, contact history and the step.
//!
//! All state that determines the future lives in [`Simulation`] (no globals), so a run is a
//! pure function of its initial state and configuration: the same on every thread count
//! and resumable from a copy of this struct.
//!
//! One step (velocity Verlet, see [`crate::engine::integrator`]):
//! 1. half kick and drift;
//! 2. rebuild the neighbour list (with Morton reorder) if some particle moved > skin/2;
//! 3. forces: particle pairs, then walls, then gravity — each optional part chosen once
//!    per step outside the loops;
//! 4. half kick; energy ledger and stability checks.

use crate::engine::contact::hertz_mindlin::ShearState;
use crate::engine::contact::material::{Material, PairTable};
use crate::engine::contact::{hertz_mindlin, ContactInput, LawParts};
use crate::engine::domain::Domain;
use crate::engine::history::{HistoryCols, PairHistory};
use crate::engine::kernel::scatter::scatter;
use crate::engine::kernel::{self, ForceOut, PairView};
use crate::engine::neighbor::{morton_order, HorizontalFlow, NeighborList};
use crate::engine::real::LANES;
use crate::engine::store::{cross, dot, Kind, Particles};
use crate::engine::{integrator, store};
use crate::error::{Error, Result};

/// An infinite rigid flat wall. `normal` points into the half-space the particles live in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    pub point: [f64; 3],
    pub normal: [f64; 3],
    pub velocity: [f64; 3],
    pub material: u16,
}

/// Run-wide choices, fixed for a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    pub dt: f64,
    /// Verlet skin (m).
    pub skin: f64,
    pub rotation: bool,
    /// Evaluate velocity-dependent forces with the predicted end-of-step velocity
    /// (see [`crate::engine::integrator`]); off (the default, measured better): the half-step
    /// velocity, as LAMMPS.
    pub predict_velocity: bool,
    pub parts: LawParts,
    pub gravity: Option<[f64; 3]>,
    /// Reorder particles by Morton code at every neighbour rebuild.
    pub morton_reorder: bool,
    /// Largest overlap allowed, as a fraction of the smaller radius in contact.
    pub max_overlap_ratio: f64,
    /// Allowed energy growth beyond what is injected, relative to the energy scale of the
    /// run, before the run is declared unstable.
    pub max_energy_gain: f64,
    /// Steps between energy-growth checks (0: never).
    pub check_every: u64,
    /// Passes over fewer items than this run serially (results are identical either way).
    pub parallel_min: usize,
    /// Use the SIMD kernels (`kernel::filter_simd` and the SIMD lanes of
    /// `kernel::forces`); off forces the scalar reference. The results are bitwise equal.
    pub simd: bool,
}

impl SimConfig {
    pub fn new(dt: f64, skin: f64) -> Self {
        Self {
            dt,
            skin,
            rotation: true,
            predict_velocity: false,
            parts: LawParts {
                friction: true,
                damping: true,
            },
            gravity: None,
            morton_reorder: true,
            max_overlap_ratio: 0.1,
            max_energy_gain: 0.05,
            check_every: 1000,
            parallel_min: 4096,
            simd: true,
        }
    }
}

/// Energy bookkeeping since the start of the run (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyLedger {
    /// Work done on the free particles by kinematic particles, walls and gravity.
    pub work_in: f64,
    pub damping_normal: f64,
    pub damping_tangential: f64,
    pub friction_slip: f64,
    /// Energy created in the shear springs by ks changing under a stored force (the
    /// incremental Mindlin law is not conservative; see `ContactOutput`).
    pub mindlin_stiffness: f64,
    /// System energy (free kinetic + elastic) at the start.
    pub initial_energy: f64,
}

impl EnergyLedger {
    pub fn dissipated(&self) -> f64 {
        self.damping_normal + self.damping_tangential + self.friction_slip
    }
}

/// One contact as the measurement sees it: force on `i` at `point`, branch vector
/// `branch` = x_i − x_j (minimum image). For a wall contact `j` is `u32::MAX - wall`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    pub i: u32,
    pub j: u32,
    pub force: [f64; 3],
    pub point: [f64; 3],
    pub branch: [f64; 3],
}

/// Per-step observations of the force pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    pub contacts: usize,
    pub max_overlap_ratio: f64,
    pub elastic_energy: f64,
    pub damping_power_n: f64,
    pub damping_power_t: f64,
    pub slip_energy: f64,
    pub stiffness_energy: f64,
}

/// Wall time spent in each stage of the step since the start (s), from `Instant` timers
/// around each stage (cheap next to a step: a few tens of ns each).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Kicks and drift.
    pub integrate_s: f64,
    /// Rebuild checks and rebuilds (Morton reorder, cell grid, history remap).
    pub neighbor_s: f64,
    /// Distance filter over candidate pairs.
    pub filter_s: f64,
    /// Contact law over touching pairs.
    pub force_s: f64,
    /// Scatter of forces and torques, energy sums, zeroing.
    pub scatter_s: f64,
    /// Walls, gravity, energy ledger, stability checks.
    pub other_s: f64,
}

#[derive(Clone, Debug)]
pub struct Simulation {
    pub particles: Particles,
    pub domain: Domain,
    pub materials: Vec<Material>,
    table: PairTable,
    pub walls: Vec<Wall>,
    /// Contact history per wall, per particle (current order).
    wall_hist: Vec<HistoryCols>,
    pub nlist: NeighborList,
    /// Contact history of the neighbour pairs that touched in the last force pass.
    hist: PairHistory,
    /// Scratch of the force passes: the touching pairs, where each finds its history in
    /// `prev_hist`, and the law's results (`pair_out`: blocks of `LANES`).
    touching: Vec<u32>,
    hist_src: Vec<u32>,
    pair_out: ForceOut,
    pub config: SimConfig,
    pub time: f64,
    pub steps: u64,
    pub ledger: EnergyLedger,
    pub stats: StepStats,
    pub times: StageTimes,
    /// Total force each wall exerts on the particles, from the last force pass.
    pub wall_force: Vec<[f64; 3]>,
    /// The flow the scene imposes, used only to rebuild the neighbour list less often.
    pub reference_flow: Option<HorizontalFlow>,
    built_at: f64,
    /// Indices of the kinematic particles (refreshed at every reorder).
    kinematic: Vec<u32>,
    /// When set, the force pass fills `contacts`.
    pub record_contacts: bool,
    pub contacts: Vec<ContactRecord>,
    forces_valid: bool,
    last_check_energy_budget: f64,
}

impl Simulation {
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
            nlist: NeighborList::new(config.skin),
            hist: PairHistory::default(),
            touching: Vec::new(),
            hist_src: Vec::new(),
            pair_out: ForceOut::default(),
            config,
            time: 0.0,
            steps: 0,
            ledger: EnergyLedger::default(),
            stats: StepStats::default(),
            times: StageTimes::default(),
            wall_force: vec![[0.0; 3]; nw],
            reference_flow: None,
            kinematic: Vec::new(),
            built_at: 0.0,
            record_contacts: false,
            contacts: Vec::new(),
            forces_valid: false,
            last_check_energy_budget: 0.0,
        };
        sim.refresh_kinematic();
        sim.prepare()?;
        sim.ledger.initial_energy = sim.system_energy();
        Ok(sim)
    }

    pub fn pair_table(&self) -> &PairTable {
        &self.table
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
    fn prepare(&mut self) -> Result<()> {
        let h = &mut self.particles.hot;
        h.vel_pred = h.vel.clone();
        h.omega_pred = h.omega.clone();
        self.rebuild()?;
        self.compute_forces();
        self.check_overlap()?;
        self.forces_valid = true;
        Ok(())
    }

    /// Force a neighbour rebuild (and reorder) now, keeping contact history.
    pub fn rebuild(&mut self) -> Result<()> {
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
            // Relabels the old list too, so its pairs below are in the new order.
            self.apply_order(&order);
        }
        let saved = self.hist.save(&self.nlist, self.particles.len());
        let p = &self.particles;
        self.nlist.build_with(
            &p.hot.pos,
            &p.cold.radius,
            &p.cold.kind,
            &self.domain,
            self.config.parallel_min,
            self.config.simd,
        )?;
        self.built_at = self.time;
        self.hist.restore(&self.nlist, &saved);
        Ok(())
    }

    /// Permute particles (and their wall histories) so new index k holds old `order[k]`.
    pub fn apply_order(&mut self, order: &[usize]) {
        self.particles.permute(order);
        for h in &mut self.wall_hist {
            h.permute(order);
        }
        self.nlist.relabel(order);
        self.refresh_kinematic();
    }

    fn refresh_kinematic(&mut self) {
        let kind = &self.particles.cold.kind;
        self.kinematic = (0..kind.len() as u32)
            .filter(|&i| kind[i as usize] == Kind::Kinematic)
            .collect();
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<()> {
        if !self.forces_valid {
            self.prepare()?;
        }
        let dt = self.config.dt;
        let t0 = std::time::Instant::now();
        let p_before = self.external_power();
        let t1 = std::time::Instant::now();
        let par = self.particles.len() >= self.config.parallel_min;
        integrator::kick_drift(
            &mut self.particles,
            dt,
            self.config.rotation,
            self.config.predict_velocity,
            par,
        );
        for w in &mut self.walls {
            for k in 0..3 {
                w.point[k] += w.velocity[k] * dt;
            }
        }
        // Positions are now at t + dt.
        self.time += dt;
        let t2 = std::time::Instant::now();
        if self.nlist.needs_rebuild(
            &self.particles.hot.pos,
            &self.domain,
            self.reference_flow.as_ref(),
            self.time - self.built_at,
            self.config.parallel_min,
        ) {
            self.rebuild()?;
        }
        let t3 = std::time::Instant::now();
        self.compute_forces();
        let t4 = std::time::Instant::now();
        let p_after = self.external_power();
        let t5 = std::time::Instant::now();
        integrator::half_kick(&mut self.particles, dt, self.config.rotation, par);
        let t6 = std::time::Instant::now();
        // Trapezoidal work of the prescribed motions and of gravity over the step.
        self.ledger.work_in += 0.5 * (p_before + p_after) * dt;
        self.ledger.damping_normal += self.stats.damping_power_n * dt;
        self.ledger.damping_tangential += self.stats.damping_power_t * dt;
        self.ledger.friction_slip += self.stats.slip_energy;
        self.ledger.mindlin_stiffness += self.stats.stiffness_energy;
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
        let t7 = std::time::Instant::now();
        let tm = &mut self.times;
        tm.integrate_s += ((t2 - t1) + (t6 - t5)).as_secs_f64();
        tm.neighbor_s += (t3 - t2).as_secs_f64();
        // compute_forces booked filter, force and scatter itself.
        tm.other_s += ((t1 - t0) + (t5 - t4) + (t7 - t6)).as_secs_f64();
        Ok(())
    }

    /// Recompute the forces of the current state (no time advance): the force pass alone,
    /// for benchmarks and for callers that changed positions or velocities by hand.
    /// Contact history advances as in a step.
    pub fn recompute_forces(&mut self) {
        self.compute_forces();
    }

    /// Advance `n` steps.
    pub fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Power put into the free particles by kinematic particles, moving walls and gravity.
    fn external_power(&self) -> f64 {
        let mut p = integrator::kinematic_power(&self.particles, &self.kinematic);
        for (w, f) in self.walls.iter().zip(&self.wall_force) {
            // The wall pushes the particles with f; the agent moving it supplies that power.
            p += dot(*f, w.velocity);
        }
        if let Some(g) = self.config.gravity {
            let (h, c) = (&self.particles.hot, &self.particles.cold);
            for i in 0..self.particles.len() {
                if c.kind[i] == Kind::Free {
                    p += c.mass[i] * dot(g, h.vel.get(i));
                }
            }
        }
        p
    }

    fn check_finite(&self) -> Result<()> {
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

    fn check_overlap(&self) -> Result<()> {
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

    fn check_energy(&mut self) -> Result<()> {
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
        self.last_check_energy_budget = gain;
        Ok(())
    }

    /// Zero forces, then add pair, wall and body forces.
    fn compute_forces(&mut self) {
        let t0 = std::time::Instant::now();
        // The pair scatter sets (not adds) forces and torques; walls and gravity add.
        self.stats = StepStats::default();
        self.contacts.clear();
        let parts = self.config.parts;
        self.times.scatter_s += t0.elapsed().as_secs_f64();
        // Select the law's optional parts once, outside the pair loop.
        match (parts.friction, parts.damping) {
            (true, true) => self.pair_forces::<true, true>(),
            (true, false) => self.pair_forces::<true, false>(),
            (false, true) => self.pair_forces::<false, true>(),
            (false, false) => self.pair_forces::<false, false>(),
        }
        let t1 = std::time::Instant::now();
        if !self.walls.is_empty() {
            match (parts.friction, parts.damping) {
                (true, true) => self.wall_forces::<true, true>(),
                (true, false) => self.wall_forces::<true, false>(),
                (false, true) => self.wall_forces::<false, true>(),
                (false, false) => self.wall_forces::<false, false>(),
            }
        }
        if let Some(g) = self.config.gravity {
            let (h, c) = (&mut self.particles.hot, &self.particles.cold);
            for i in 0..c.mass.len() {
                if c.kind[i] == Kind::Free {
                    h.force.add(i, store::scale(g, c.mass[i]));
                }
            }
        }
        self.times.other_s += t1.elapsed().as_secs_f64();
    }

    /// Particle pairs: filter, force and scatter passes (see [`crate::engine::kernel`]).
    fn pair_forces<const FRICTION: bool, const DAMPING: bool>(&mut self) {
        let Simulation {
            particles,
            nlist,
            hist,
            touching,
            hist_src,
            pair_out,
            table,
            domain,
            config,
            stats,
            contacts,
            record_contacts,
            times,
            ..
        } = self;
        let ta = std::time::Instant::now();
        let (h, c) = (&particles.hot, &particles.cold);
        let (vel, omega) = if config.predict_velocity {
            (&h.vel_pred, &h.omega_pred)
        } else {
            (&h.vel, &h.omega)
        };
        let view = PairView {
            pos: &h.pos,
            vel,
            omega,
            radius: &c.radius,
            mass: &c.mass,
            material: &c.material,
            table,
            domain,
            dt: config.dt,
            rotation: config.rotation,
            parallel_min: config.parallel_min,
        };
        let filter = if config.simd {
            kernel::filter_simd
        } else {
            kernel::filter
        };
        filter(
            nlist,
            &h.pos,
            &c.radius,
            domain,
            config.parallel_min,
            touching,
        );
        let tb = std::time::Instant::now();
        hist_src.clear();
        if FRICTION {
            hist.sources(touching, hist_src);
        }
        kernel::forces::<FRICTION, DAMPING>(
            &view,
            nlist,
            kernel::OldHistory {
                cols: &hist.states,
                src: hist_src,
            },
            touching,
            config.simd,
            *record_contacts,
            pair_out,
        );
        let tc = std::time::Instant::now();
        times.filter_s += (tb - ta).as_secs_f64();
        times.force_s += (tc - tb).as_secs_f64();
        let h = &mut particles.hot;
        let h_len = h.pos.len();
        let (force, torque) = (&mut h.force, &mut h.torque);
        let pm = config.parallel_min;
        let torques = FRICTION && config.rotation;
        let out = &*pair_out;
        let mut scatter_pass = || {
            if torques {
                scatter::<true>(out, force, torque, pm);
            } else {
                scatter::<false>(out, force, torque, pm);
            }
        };
        let mut bookkeeping = || {
            if FRICTION {
                // This step's histories replace last step's: pairs that stopped touching
                // lose theirs.
                kernel::collect_history(&out.blocks, touching.len(), &mut hist.states);
                hist.pairs.clear();
                hist.pairs.extend_from_slice(touching);
            }
            pair_sums(out, stats, record_contacts.then_some(contacts));
        };
        if h_len >= pm {
            // The scatter (parallel over particle ranges) beside the serial bookkeeping;
            // they share only the read-only force-pass output.
            rayon::join(scatter_pass, bookkeeping);
        } else {
            // Small scenes: no fork (a join costs microseconds, more from outside a pool).
            scatter_pass();
            bookkeeping();
        }
        times.scatter_s += tc.elapsed().as_secs_f64();
    }

    /// Sphere–wall contacts: the wall as a body of infinite mass and radius (R* = R, m* = m).
    fn wall_forces<const FRICTION: bool, const DAMPING: bool>(&mut self) {
        let dt = self.config.dt;
        let rotation = self.config.rotation;
        let (h, c) = (&mut self.particles.hot, &self.particles.cold);
        let (vel, omega) = if self.config.predict_velocity {
            (&h.vel_pred, &h.omega_pred)
        } else {
            (&h.vel, &h.omega)
        };
        for (wk, w) in self.walls.iter().enumerate() {
            let mut total = [0.0; 3];
            let hist = &mut self.wall_hist[wk];
            let n = w.normal;
            for i in 0..c.radius.len() {
                let gap = dot(store::sub(h.pos.get(i), w.point), n);
                let r = c.radius[i];
                if gap >= r {
                    if FRICTION {
                        hist.set(i, ShearState::default());
                    }
                    continue;
                }
                let overlap = r - gap;
                // The contact point lies on the wall plane.
                let a = gap;
                let mut vrel = store::sub(vel.get(i), w.velocity);
                if rotation {
                    vrel = store::sub(vrel, cross(store::scale(omega.get(i), a), n));
                }
                let inp = ContactInput {
                    n,
                    overlap,
                    r_eff: r,
                    m_eff: c.mass[i],
                    vrel,
                    dt,
                };
                let coeffs = self.table.get(c.material[i], w.material);
                let out = hertz_mindlin::<FRICTION, DAMPING>(coeffs, &inp, hist.get(i));
                if FRICTION {
                    hist.set(i, out.history);
                }
                let f = out.force;
                h.force.add(i, f);
                total = store::add(total, f);
                if FRICTION && rotation {
                    h.torque.add(i, store::scale(cross(n, f), -a));
                }
                let s = &mut self.stats;
                s.contacts += 1;
                s.max_overlap_ratio = s.max_overlap_ratio.max(overlap / r);
                s.elastic_energy += out.elastic_energy;
                s.damping_power_n += out.damping_power_n;
                s.damping_power_t += out.damping_power_t;
                s.slip_energy += out.slip_energy;
                s.stiffness_energy += out.stiffness_energy;
                s.stiffness_energy += out.stiffness_energy;
                if self.record_contacts {
                    let p = store::sub(h.pos.get(i), store::scale(n, a));
                    self.contacts.push(ContactRecord {
                        i: i as u32,
                        j: u32::MAX - wk as u32,
                        force: f,
                        point: p,
                        branch: store::scale(n, a),
                    });
                }
            }
            self.wall_force[wk] = total;
        }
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
                Some(store::scale(stored(k), -1.0))
            } else {
                None
            }
        })
    }

    /// The contact history as the next force pass reads it: the neighbour pairs
    /// (indices into `nlist`, ascending) that touched in the last pass, and their states
    /// (entry `c` for pair `c`, the shear force on `nlist.i`; one zero entry follows).
    pub fn contact_history(&self) -> (&[u32], &HistoryCols) {
        (&self.hist.pairs, &self.hist.states)
    }

    /// Indices of the kinematic particles in the current order, ascending.
    pub fn kinematic(&self) -> &[u32] {
        &self.kinematic
    }

    /// Index of the particle with stable id `id` in the current order.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.particles.cold.id.iter().position(|&x| x == id)
    }
}

/// The energy sums and the largest overlap over the touching pairs, serially in pair
/// order, and the contact records when asked for.
fn pair_sums(out: &ForceOut, stats: &mut StepStats, mut contacts: Option<&mut Vec<ContactRecord>>) {
    for (c, &[i, j]) in out.ends.iter().enumerate() {
        let (o, l) = (&out.blocks[c / LANES], c % LANES);
        stats.contacts += 1;
        stats.max_overlap_ratio = stats
            .max_overlap_ratio
            .max(kernel::lane(&o.overlap_ratio, l));
        stats.elastic_energy += kernel::lane(&o.elastic_energy, l);
        stats.damping_power_n += kernel::lane(&o.damping_power_n, l);
        stats.damping_power_t += kernel::lane(&o.damping_power_t, l);
        stats.slip_energy += kernel::lane(&o.slip_energy, l);
        stats.stiffness_energy += kernel::lane(&o.stiffness_energy, l);
        if let Some(records) = contacts.as_deref_mut() {
            records.push(ContactRecord {
                i,
                j,
                force: kernel::lane3(&o.force, l),
                point: kernel::lane3(&o.point, l),
                branch: kernel::lane3(&o.branch, l),
            });
        }
    }
}
