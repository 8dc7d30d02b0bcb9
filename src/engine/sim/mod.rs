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
//!
//! Files: [`config`] (run-wide choices), [`ledger`] (energy ledger, step sums, timers,
//! contact records), `checks` (stability), [`walls`] (rigid walls), `pairs` (the pair
//! loop's three passes, see [`crate::engine::kernel`]).

mod checks;
pub mod config;
pub mod ledger;
mod pairs;
pub mod walls;

pub use config::SimConfig;
pub use ledger::{ContactRecord, EnergyLedger, StageTimes, StepStats};
pub use walls::Wall;

use std::time::Instant;

use crate::engine::contact::material::{Material, PairTable};
use crate::engine::domain::Domain;
use crate::engine::history::{HistoryCols, PairHistory};
use crate::engine::integrator;
use crate::engine::kernel::PairForces;
use crate::engine::neighbor::{morton_order, HorizontalFlow, NeighborList};
use crate::engine::real::{dot, scale, Real, SimdReal};
use crate::engine::store::{Kind, Particles};
use crate::error::{Error, Result};

/// Run `$body` with the lane type `$L` the configuration selects: the one place the
/// SIMD kernels or the scalar reference are chosen.
macro_rules! with_lanes {
    ($simd:expr, $L:ident => $body:expr) => {
        if $simd {
            type $L = SimdReal;
            $body
        } else {
            type $L = f64;
            $body
        }
    };
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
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
    /// `hist.states`, and the law's results. Each pass writes before it reads them, so a
    /// checkpoint leaves them out.
    #[serde(skip)]
    touching: Vec<u32>,
    #[serde(skip)]
    hist_src: Vec<u32>,
    #[serde(skip)]
    pair_out: PairForces,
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
    /// Filled by the force pass when `record_contacts` is set (cleared by every pass).
    #[serde(skip)]
    pub contacts: Vec<ContactRecord>,
    forces_valid: bool,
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
            nlist: NeighborList::new(config.skin),
            hist: PairHistory::default(),
            touching: Vec::new(),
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
            kinematic: Vec::new(),
            built_at: 0.0,
            record_contacts: false,
            contacts: Vec::new(),
            forces_valid: false,
        };
        sim.refresh_kinematic();
        with_lanes!(sim.config.simd, L => sim.prepare::<L>())?;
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

    /// Force a neighbour rebuild (and reorder) now, keeping contact history.
    pub fn rebuild(&mut self) -> Result<()> {
        with_lanes!(self.config.simd, L => self.rebuild_with::<L>())
    }

    fn rebuild_with<L: Real>(&mut self) -> Result<()> {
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
        self.nlist.build::<L>(
            &p.hot.pos,
            &p.cold.radius,
            &p.cold.kind,
            &self.domain,
            self.config.parallel_min,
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
        with_lanes!(self.config.simd, L => self.step_with::<L>())
    }

    fn step_with<L: Real>(&mut self) -> Result<()> {
        if !self.forces_valid {
            self.prepare::<L>()?;
        }
        let dt = self.config.dt;
        let t0 = Instant::now();
        let p_before = self.external_power();
        let t1 = Instant::now();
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
        let t2 = Instant::now();
        let motion = self.nlist.motion::<L>(
            &self.particles.hot.pos,
            &self.domain,
            self.reference_flow.as_ref(),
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
        let t3 = Instant::now();
        self.compute_forces::<L>();
        let t4 = Instant::now();
        let p_after = self.external_power();
        let t5 = Instant::now();
        integrator::half_kick(&mut self.particles, dt, self.config.rotation, par);
        let t6 = Instant::now();
        self.ledger.book(p_before, p_after, &self.stats, dt);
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
        let t7 = Instant::now();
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
        with_lanes!(self.config.simd, L => self.compute_forces::<L>())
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

    /// Zero forces, then add pair, wall and body forces; the law's optional parts are
    /// selected once here, outside the loops.
    fn compute_forces<L: Real>(&mut self) {
        let t0 = Instant::now();
        // The pair scatter sets (not adds) forces and torques; walls and gravity add.
        self.stats = StepStats::default();
        self.contacts.clear();
        let parts = self.config.parts;
        self.times.scatter_s += t0.elapsed().as_secs_f64();
        match (parts.friction, parts.damping) {
            (true, true) => self.pair_forces::<L, true, true>(),
            (true, false) => self.pair_forces::<L, true, false>(),
            (false, true) => self.pair_forces::<L, false, true>(),
            (false, false) => self.pair_forces::<L, false, false>(),
        }
        let t1 = Instant::now();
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
                    h.force.add(i, scale(g, c.mass[i]));
                }
            }
        }
        self.times.other_s += t1.elapsed().as_secs_f64();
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
