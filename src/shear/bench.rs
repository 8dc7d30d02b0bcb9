//! The standard benchmark scenes, each a steady sheared state, and their timing.
//!
//! The scenes are the profiles `profiles/bench-seed-dense.toml` and
//! `profiles/bench-seed-collisional.toml` and match the LAMMPS peer
//! (`benches/peers/scenes.conf`): the seed cell (912 particles, d = 4 cm, Table 1
//! polystyrene) at 950 Pa and V = 3 m/s (`seed-dense`), at 25 kPa and V = 58 m/s
//! (`seed-collisional`), and the collisional cell tiled 11 × 10 (`tiled-100k`,
//! 100 320 particles). The time step is the peer's,
//! tc/50 for two mean spheres at 1 m/s (5.73e-6 s), so both engines rebuild their lists
//! as often. A scene is prepared by running it to a steady state (4 strain units), which
//! is not timed.

use serde::Serialize;

use crate::engine::contact::hertz_contact_time;
use crate::engine::contact::material::PairCoeffs;
use crate::engine::sim::Simulation;
use crate::error::{Error, Result};
use crate::scene::gas::{gas_simulation, GasModel, GasSpec};
use crate::scene::shear_cell::ShearCell;

pub const SCENES: [&str; 3] = ["seed-dense", "seed-collisional", "tiled-100k"];

/// The gas scenes (not in the default set): 8000 spheres of the seed material at solid
/// fraction 0.3 and 1 m/s rms, fresh from the lattice (not prepared), with the full law
/// (`gas-full`) or frictionless and non-rotating (`gas-frictionless`): the same
/// particles, so their ratio is what the ingredients cost.
pub const GAS_SCENES: [&str; 2] = ["gas-full", "gas-frictionless"];

/// A benchmark scene: a shear cell or a bare simulation (the gas).
pub enum Scene {
    Cell(Box<ShearCell>),
    Gas(Box<Simulation>),
}

impl Scene {
    /// The simulation inside.
    pub fn sim(&self) -> &Simulation {
        match self {
            Scene::Cell(c) => c.sim(),
            Scene::Gas(s) => s,
        }
    }

    fn sim_mut(&mut self) -> &mut Simulation {
        match self {
            Scene::Cell(c) => c.sim_mut(),
            Scene::Gas(s) => s,
        }
    }

    /// Advance `steps` steps.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        match self {
            Scene::Cell(c) => c.run(steps),
            Scene::Gas(s) => s.run(steps),
        }
    }

    /// Use the SIMD kernels or the scalar reference.
    pub fn set_simd(&mut self, on: bool) {
        self.sim_mut().set_simd(on);
    }

    /// Evaluate the contact law in f64 or in f32 lanes (see
    /// [`crate::engine::sim::Precision`]).
    pub fn set_precision(&mut self, p: crate::engine::sim::Precision) {
        self.sim_mut().set_precision(p);
    }

    /// Run the step with gravity, walls and the ledger compiled in, each off at run time
    /// when the scene has none (see `Simulation::set_widest_step`).
    pub fn set_widest_step(&mut self, on: bool) {
        self.sim_mut().set_widest_step(on);
    }

    /// Rebuild the list for departures from the imposed flow itself, not a fitted one
    /// (see `Simulation::set_imposed_flow_only`: on at once, off from the next build): the
    /// prepared state is the same either way, so the two time the same particles.
    pub fn set_imposed_flow_only(&mut self, on: bool) {
        self.sim_mut().set_imposed_flow_only(on);
    }
}

/// Build and prepare any scene: [`SCENES`] through [`prepare`], or [`GAS_SCENES`].
pub fn prepare_scene(name: &str) -> Result<Scene> {
    let model = match name {
        "gas-full" => GasModel::full(),
        "gas-frictionless" => GasModel::frictionless(),
        _ if SCENES.contains(&name) => return Ok(Scene::Cell(Box::new(prepare(name)?))),
        _ => {
            return Err(Error::invalid(
                "--scene",
                name,
                "seed-dense, seed-collisional, tiled-100k, gas-full or gas-frictionless",
            ))
        }
    };
    let spec = GasSpec::seed(8000, 0.3, 1);
    Ok(Scene::Gas(Box::new(gas_simulation(&spec, model)?)))
}

/// The scenes' profiles, compiled in so the benches run from any folder.
const SEED_DENSE: &str = include_str!("../../profiles/bench-seed-dense.toml");
const SEED_COLLISIONAL: &str = include_str!("../../profiles/bench-seed-collisional.toml");

/// Build and prepare a scene.
pub fn prepare(name: &str) -> Result<ShearCell> {
    let (text, tiles) = match name {
        "seed-dense" => (SEED_DENSE, (1, 1)),
        "seed-collisional" => (SEED_COLLISIONAL, (1, 1)),
        "tiled-100k" => (SEED_COLLISIONAL, (11, 10)),
        _ => {
            return Err(Error::invalid(
                "--scene",
                name,
                "seed-dense, seed-collisional or tiled-100k",
            ))
        }
    };
    let spec = crate::shear::profile::parse(text, &[])?.cell_spec();
    let mut cell = ShearCell::new(&spec)?;
    let m = &spec.material;
    let c = PairCoeffs::mix(m, m)?;
    let r = 0.5 * spec.d_m * 0.5 * (spec.dmin_ratio + spec.dmax_ratio);
    let mass = m.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    cell.sim.config.dt = hertz_contact_time(0.5 * mass, 0.5 * r, c.e_star, 1.0) / 50.0;
    cell.run_strain(4.0)?;
    if tiles != (1, 1) {
        cell = cell.tiled(tiles.0, tiles.1)?;
        cell.run(200)?;
    }
    Ok(cell)
}

/// One timing, the `bagnold bench --json` object.
#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub scene: String,
    pub particles: usize,
    pub threads: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub particle_steps_per_s: f64,
    /// CPU time of the calling thread over the timed steps (s; Linux, from
    /// `/proc/thread-self/schedstat`), without the time it waited for a core: on a shared
    /// machine a steadier measure than the wall time. Counts only this thread, so it is
    /// the whole cost only on one thread.
    pub cpu_s: Option<f64>,
    /// Particle-steps per CPU second of this thread.
    pub particle_steps_per_cpu_s: Option<f64>,
    pub kernel: String,
    /// The SIMD code the kernels ran (`avx512`, `avx2`, `baseline`; `scalar` for the
    /// reference), chosen at run time (see `engine::simd`).
    pub simd_path: String,
    /// The contact law's arithmetic: `f64` or `mixed` (`bagnold bench --precision`).
    pub precision: String,
    /// The widest instruction set the build itself targets (`avx512` in a
    /// `target-cpu=native` build on this machine, `baseline` in a portable one).
    pub build_target: String,
    pub contacts_per_particle: f64,
    pub neighbor_builds: u64,
    /// The ingredients the scene ran ([`crate::engine::sim::Ingredients::names_on`]).
    pub model: String,
    /// The step ran with every step part compiled in (`--widest-step`).
    pub widest_step: bool,
    /// The list was rebuilt for departures from the imposed flow, not a fitted one
    /// (`--imposed-flow`).
    pub imposed_flow: bool,
    /// Share of the wall time per stage of the step, in a second window of `steps` steps
    /// with the stage timers on (the throughput's window has them off).
    pub stages: StageShares,
}

#[derive(Clone, Debug, Serialize)]
pub struct StageShares {
    pub integrate: f64,
    pub neighbor: f64,
    pub filter: f64,
    pub force: f64,
    pub scatter: f64,
    pub servo_and_checks: f64,
    /// Of `neighbor`: the rebuilds' wrap, Morton order and permutation of the columns.
    pub rebuild_reorder: f64,
    /// Of `neighbor`: the rebuilds' list build (grid, bins, candidate scan).
    pub rebuild_build: f64,
    /// Of `neighbor`: the rebuilds' contact-history save and restore.
    pub rebuild_history: f64,
    /// Wall time per rebuild (all three parts), µs.
    pub rebuild_us: f64,
}

/// Build `list` from `sim`'s particles as they are, serially and in the SIMD lanes: the
/// neighbour build alone, for the neighbour benches (`benches/neighbor.rs`,
/// `examples/neighbor_build.rs`).
pub fn build_list(
    sim: &Simulation,
    list: &mut crate::engine::neighbor::NeighborList,
) -> Result<()> {
    let p = sim.particles();
    list.build::<crate::engine::real::SimdReal>(
        &p.hot().pos,
        &p.cold().radius,
        &p.cold().kind,
        sim.domain(),
        usize::MAX,
    )
}

/// Time `steps` steps of a prepared scene on the current rayon pool: the throughput with
/// the stage timers off (as every run but the bench's steps), then the shares of the
/// stages from a second window of as many steps with them on (their clock reads, 16 a
/// step, land in `servo_and_checks`).
pub fn time_steps(name: &str, scene: &mut Scene, steps: u64) -> Result<BenchResult> {
    scene.sim_mut().set_stage_timing(false);
    let builds0 = scene.sim().nlist.builds;
    let cpu0 = thread_cpu_ns();
    let t = std::time::Instant::now();
    scene.run(steps)?;
    let wall_s = t.elapsed().as_secs_f64();
    let cpu_s = cpu0
        .zip(thread_cpu_ns())
        .map(|(a, b)| b.saturating_sub(a) as f64 * 1e-9);
    let builds = scene.sim().nlist.builds - builds0;
    // The shares: the same number of steps again, timed stage by stage.
    scene.sim_mut().set_stage_timing(true);
    let builds1 = scene.sim().nlist.builds;
    let t0 = scene.sim().times;
    let t = std::time::Instant::now();
    let ran = scene.run(steps);
    let staged_wall_s = t.elapsed().as_secs_f64();
    scene.sim_mut().set_stage_timing(false);
    ran?;
    let sim = scene.sim();
    let t1 = sim.times;
    let share = |a: f64, b: f64| (a - b) / staged_wall_s;
    let integrate = share(t1.integrate_s, t0.integrate_s);
    let neighbor = share(t1.neighbor_s, t0.neighbor_s);
    let filter = share(t1.filter_s, t0.filter_s);
    let force = share(t1.force_s, t0.force_s);
    let scatter = share(t1.scatter_s, t0.scatter_s);
    let reorder = share(t1.rebuild_reorder_s, t0.rebuild_reorder_s);
    let build = share(t1.rebuild_build_s, t0.rebuild_build_s);
    let history = share(t1.rebuild_history_s, t0.rebuild_history_s);
    let staged_builds = (sim.nlist.builds - builds1).max(1) as f64;
    let stages = StageShares {
        integrate,
        neighbor,
        filter,
        force,
        scatter,
        // The rest of the wall time: walls, energy ledger, checks, the lid servo, the
        // stage timers.
        servo_and_checks: 1.0 - (integrate + neighbor + filter + force + scatter),
        rebuild_reorder: reorder,
        rebuild_build: build,
        rebuild_history: history,
        rebuild_us: 1e6 * staged_wall_s * (reorder + build + history) / staged_builds,
    };
    let n = sim.particles.len();
    Ok(BenchResult {
        scene: name.into(),
        particles: n,
        threads: rayon::current_num_threads(),
        steps,
        wall_s,
        particle_steps_per_s: n as f64 * steps as f64 / wall_s,
        cpu_s,
        particle_steps_per_cpu_s: cpu_s.map(|c| n as f64 * steps as f64 / c),
        kernel: if sim.config.simd {
            format!(
                "simd filter and force ({} lanes)",
                crate::engine::real::LANES
            )
        } else {
            "scalar".into()
        },
        simd_path: if sim.config.simd {
            sim.simd_path().name().into()
        } else {
            "scalar".into()
        },
        precision: sim.config.precision.name().into(),
        build_target: crate::engine::simd::build_target().into(),
        contacts_per_particle: sim.stats.contacts as f64 / n as f64,
        neighbor_builds: builds,
        model: sim.ingredients().names_on().join(" "),
        widest_step: sim.widest_step,
        imposed_flow: sim.imposed_flow_only,
        stages,
    })
}

/// CPU time this thread has run (ns), from `/proc/thread-self/schedstat` (its first
/// field); `None` where that file does not exist.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}
