//! The seed paper's plane-shear cell (its §2 and Figure 1).
//!
//! A box periodic in x and y, Lx × Ly, between two platforms of particles:
//! - the bottom platform (the paper's red particles, group [`BOTTOM`]) is kinematic and
//!   moves only horizontally, in −x, at the prescribed shear velocity V, without rotation;
//! - the top platform (green, group [`TOP`]) is one rigid body moving only in z, driven by
//!   a servo so that the vertical stress it feels equals the target σn;
//! - the flow particles (group [`FLOW`]) between them; no gravity (after Da Cruz et al.
//!   2005, as the paper).
//!
//! Each platform is one layer of particles of the flow's size distribution on a square
//! lattice of spacing ≈ d (jittered in the plane for `random` layers), which makes the
//! platforms bumpy. The flow starts as a random sequential packing at a low solid
//! fraction with a linear velocity profile; the servo then closes the cell.
//!
//!
//! Files: [`spec`] (what defines a run), `build` (the initial state: platforms and a
//! random packing), [`servo`] (the lid and the step), `copies` (tiled and rescaled
//! copies of a running cell), `drive` (changing V mid-run).

mod build;
mod copies;
mod drive;
mod packing;
pub mod servo;
pub mod spec;
mod stability;

pub use stability::SERVO_MAX_DRAG_PER_STEP;

pub use spec::{ShearCellSpec, DEFAULT_STEPS_PER_CONTACT};

use crate::engine::sim::Simulation;
use crate::engine::store::{Kind, ParticleInit};
use crate::error::{Error, Result};

/// The flow particles' group.
pub const FLOW: u16 = 0;
/// The bottom platform's group (kinematic, moving at −V in x).
pub const BOTTOM: u16 = 1;
/// The top platform's group (the lid: kinematic, moved in z by the servo).
pub const TOP: u16 = 2;

/// The running cell: the simulation plus the platforms' state and the servo.
///
/// ```
/// use bagnold::{ShearCell, ShearCellSpec};
///
/// // The paper's 912-particle cell of 4 cm beads at 950 Pa and V = 3 m/s.
/// let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0))?;
/// cell.run(20)?;
/// assert_eq!(cell.sim().particles().positions().x().len(), 912);
/// cell.set_sigma_n(1900.0)?;
/// cell.run(20)?;
/// assert!(cell.strain() > 0.0);
/// # Ok::<(), bagnold::Error>(())
/// ```
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ShearCell {
    pub(crate) sim: Simulation,
    pub(crate) spec: ShearCellSpec,
    pub(crate) lx: f64,
    pub(crate) ly: f64,
    /// z of the bottom and top platform centre planes.
    pub(crate) bottom_z: f64,
    pub(crate) lid_z: f64,
    pub(crate) lid_velocity: f64,
    /// Lid mass (kg), damping (N s/m) and speed limit (m/s).
    pub(crate) lid_mass: f64,
    pub(crate) lid_damping: f64,
    pub(crate) servo_w_max: f64,
    /// Stress the lid felt in the last step (Pa), vertical force over area.
    pub(crate) lid_stress_pa: f64,
    /// Accumulated nominal shear strain ∫ V/h dt.
    pub(crate) strain: f64,
    pub(crate) target_sigma_pa: f64,
    /// ∫ σ_lid dt since the start (Pa s): its differences give exact time averages of the
    /// stress the lid felt, every step counted.
    pub(crate) lid_stress_integral: f64,
    /// Σ M (w_free − w)/A over the steps (Pa s): the impulse per area the lid's speed
    /// limit removed (w_free the speed the servo law gave, w the clamped one). With it a
    /// window's mean lid stress splits exactly into the servo's terms
    /// ([`crate::shear::run::LidBudget`]).
    pub(crate) lid_clamp_integral: f64,
    /// How much farther than the lattice's particles (rmax) the platforms reach into the
    /// gap from their centre planes (m): 0, or the depth of frozen rough platforms
    /// ([`ShearCell::refrozen`]). The measurement sphere and the gap's regions keep clear
    /// of it.
    pub(crate) frozen_reach: f64,
    /// Scratch: indices of the lid's particles in the current order, refreshed when the
    /// simulation's kinematic particles are ([`Simulation::kinematic_generation`]).
    #[serde(skip)]
    lid: Vec<u32>,
    /// The kinematic generation `lid` was listed at (`None`: not yet).
    #[serde(skip)]
    lid_generation: Option<u64>,
}

impl ShearCell {
    /// The simulation inside: particles and their columns, time, steps, ledger.
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The simulation, mutable (internal; for tests: the cell's drive and servo assume
    /// its platforms are left alone).
    #[doc(hidden)]
    pub fn sim_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }

    /// What the cell was built from, with the current V and the σn it was built with.
    pub fn spec(&self) -> &ShearCellSpec {
        &self.spec
    }

    /// Box length in x (m).
    pub fn lx(&self) -> f64 {
        self.lx
    }

    /// Box length in y (m).
    pub fn ly(&self) -> f64 {
        self.ly
    }

    /// Horizontal area Lx Ly (m²).
    pub fn area(&self) -> f64 {
        self.lx * self.ly
    }

    /// z of the bottom platform's centre plane (m).
    pub fn bottom_z(&self) -> f64 {
        self.bottom_z
    }

    /// z of the lid's centre plane (m).
    pub fn lid_z(&self) -> f64 {
        self.lid_z
    }

    /// The lid's vertical speed (m/s), set by the servo.
    pub fn lid_velocity(&self) -> f64 {
        self.lid_velocity
    }

    /// The lid's mass (kg).
    pub fn lid_mass(&self) -> f64 {
        self.lid_mass
    }

    /// The servo's drag on the lid (N s/m).
    pub fn lid_damping(&self) -> f64 {
        self.lid_damping
    }

    /// Platform-to-platform distance (centre planes).
    pub fn height(&self) -> f64 {
        self.lid_z - self.bottom_z
    }

    /// Normal stress the lid felt in the last step (Pa): its vertical force over the area.
    pub fn lid_stress_pa(&self) -> f64 {
        self.lid_stress_pa
    }

    /// ∫ σ_lid dt since the start (Pa s).
    pub fn lid_stress_integral(&self) -> f64 {
        self.lid_stress_integral
    }

    /// Σ M (w_free − w)/A since the start (Pa s): the impulse per area the lid's speed
    /// limit removed.
    pub fn lid_clamp_integral(&self) -> f64 {
        self.lid_clamp_integral
    }

    /// Nominal shear strain ∫ V/h dt since the start.
    pub fn strain(&self) -> f64 {
        self.strain
    }

    /// The normal stress the servo holds (Pa).
    pub fn sigma_n_pa(&self) -> f64 {
        self.target_sigma_pa
    }

    /// The shear velocity V of the bottom platform (m/s).
    pub fn shear_velocity_m_per_s(&self) -> f64 {
        self.spec.shear_velocity_m_per_s
    }

    /// Change the normal stress σn the servo holds, between steps (the paper's stress
    /// control; see [`ShearCell::set_target_stress`]).
    pub fn set_sigma_n(&mut self, sigma_n_pa: f64) -> Result<()> {
        self.set_target_stress(sigma_n_pa)
    }

    /// Record the contacts of the following steps (a measurement needs the last step's).
    pub fn set_record_contacts(&mut self, on: bool) {
        self.sim.set_record_contacts(on);
    }

    /// Keep the particle columns at their addresses across steps (see
    /// [`Simulation::set_pinned_columns`]).
    pub fn set_pinned_columns(&mut self, on: bool) {
        self.sim.set_pinned_columns(on);
    }

    /// Use the SIMD kernels or the scalar reference (bitwise the same results).
    pub fn set_simd(&mut self, on: bool) {
        self.sim.set_simd(on);
    }

    /// Evaluate the contact law in f64 or in f32 lanes from here on (the spec records
    /// it; see [`crate::engine::sim::Precision`]).
    pub fn set_precision(&mut self, precision: crate::engine::sim::Precision) {
        self.spec.precision = precision;
        self.sim.set_precision(precision);
    }

    /// Run the SIMD kernels on `path` (see [`Simulation::set_simd_path`]).
    pub fn set_simd_path(&mut self, path: crate::SimdPath) -> Result<()> {
        self.sim.set_simd_path(path)
    }

    /// Passes over at least this many items run in parallel (bitwise the same results).
    pub fn set_parallel_min(&mut self, items: usize) {
        self.sim.set_parallel_min(items);
    }

    /// Remove flow particles by stable id between steps (see
    /// [`Simulation::remove_particles`]); a platform particle is refused.
    pub fn remove_particles(&mut self, ids: &[u32]) -> Result<()> {
        let c = &self.sim.particles.cold;
        if let Some(i) = (0..c.id.len()).find(|&i| c.group[i] != FLOW && ids.contains(&c.id[i])) {
            return Err(Error::invalid(
                "particle id",
                c.id[i],
                "the id of a flow particle (the platforms stay whole)",
            ));
        }
        self.sim.remove_particles(ids)?;
        self.spec.particles = self.sim.particles.len();
        Ok(())
    }

    /// Add free flow particles between steps (see [`Simulation::add_particles`]): each
    /// must be of [`Kind::Free`], group [`FLOW`], material 0, inside the
    /// gap between the platforms. Returns their ids.
    pub fn add_particles(&mut self, inits: &[ParticleInit]) -> Result<Vec<u32>> {
        for (k, p) in inits.iter().enumerate() {
            if p.kind != Kind::Free || p.group != FLOW || p.material != 0 {
                return Err(Error::invalid(
                    format!("particles[{k}]"),
                    format!(
                        "kind {:?}, group {}, material {}",
                        p.kind, p.group, p.material
                    ),
                    "a free flow particle: kind Free, group 0, material 0",
                ));
            }
            if !(p.pos[2] > self.bottom_z && p.pos[2] < self.lid_z) {
                return Err(Error::invalid(
                    format!("particles[{k}].pos[2]"),
                    p.pos[2],
                    &format!(
                        "a height between the platforms, ({}, {}) m",
                        self.bottom_z, self.lid_z
                    ),
                ));
            }
        }
        let ids = self.sim.add_particles(inits)?;
        self.spec.particles = self.sim.particles.len();
        Ok(ids)
    }

    /// Run until the nominal strain has grown by `strain`.
    pub fn run_strain(&mut self, strain: f64) -> Result<()> {
        if !(strain.is_finite() && strain >= 0.0) {
            return Err(Error::invalid("strain", strain, "a finite strain >= 0"));
        }
        let end = self.strain + strain;
        while self.strain < end {
            self.step()?;
        }
        Ok(())
    }

    /// Advance `steps` steps.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The servo's list of the lid's particles, kept between steps, is the list taken
    /// afresh after every step: through 1 500 steps and the rebuilds (reorders) among them.
    #[test]
    fn the_lid_list_follows_the_reorders() {
        let spec = ShearCellSpec::seed(0.04, 25_000.0, 30.0);
        let mut cell = ShearCell::new(&spec).unwrap();
        let builds = cell.sim().neighbor_builds();
        for _ in 0..1500 {
            cell.step().unwrap();
            let group = &cell.sim.particles.cold.group;
            let fresh: Vec<u32> = cell
                .sim
                .kinematic()
                .iter()
                .copied()
                .filter(|&i| group[i as usize] == TOP)
                .collect();
            assert!(!fresh.is_empty());
            assert_eq!(cell.lid, fresh);
        }
        assert!(
            cell.sim().neighbor_builds() > builds + 3,
            "the steps rebuild (and reorder) several times"
        );
    }

    /// A fresh cell (no contact history yet) rescaled by an exact power of two runs the
    /// same trajectory, scaled: positions ×s and velocities equal, bitwise.
    #[test]
    fn rescaled_by_a_power_of_two_is_the_same_run() {
        let mut a = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
        let mut b = a.rescaled(0.01).unwrap();
        assert_eq!(b.spec.d_m, 0.01);
        a.run(300).unwrap();
        b.run(300).unwrap();
        let (pa, pb) = (&a.sim.particles, &b.sim.particles);
        assert_eq!(pa.len(), pb.len());
        for i in 0..pa.len() {
            let (xa, xb) = (pa.hot.pos.get(i), pb.hot.pos.get(i));
            let (va, vb) = (pa.hot.vel.get(i), pb.hot.vel.get(i));
            for k in 0..3 {
                assert_eq!((xa[k] * 0.25).to_bits(), xb[k].to_bits(), "particle {i}");
                assert_eq!(va[k].to_bits(), vb[k].to_bits(), "particle {i}");
            }
        }
        assert_eq!((a.lid_z * 0.25).to_bits(), b.lid_z.to_bits());
        assert_eq!(a.strain.to_bits(), b.strain.to_bits());
    }

    /// Rough platforms: exactly the flow particles within the depth of a centre plane
    /// join that platform, and then move with it rigidly (their offsets from the
    /// platform's lattice particles stay fixed to rounding over a strain of shear); the
    /// lid's mass is its particles'; the sphere keeps clear of the frozen layers; a
    /// depth that leaves no flow is refused by key.
    #[test]
    fn refrozen_platforms_take_the_layer_next_to_them_and_carry_it() {
        let mut cell = ShearCell::new(&ShearCellSpec::seed(0.04, 25_000.0, 58.0)).unwrap();
        cell.run_strain(3.0).unwrap();
        let depth_d = 1.0;
        let f = cell.refrozen(depth_d).unwrap();
        let d = 0.04;
        let (pc, pf) = (&cell.sim.particles, &f.sim.particles);
        assert_eq!(pc.len(), pf.len());
        let index = |p: &crate::engine::store::Particles, id: u32| {
            (0..p.len()).find(|&i| p.cold.id[i] == id).unwrap()
        };
        let mut frozen = [0usize; 3];
        for i in 0..pc.len() {
            let j = index(pf, pc.cold.id[i]);
            let z = pc.hot.pos.z[i];
            let want = match pc.cold.group[i] {
                FLOW if z - cell.bottom_z <= depth_d * d => BOTTOM,
                FLOW if cell.lid_z - z <= depth_d * d => TOP,
                g => g,
            };
            assert_eq!(pf.cold.group[j], want, "particle {i}");
            let kinematic = pf.cold.kind[j] == Kind::Kinematic;
            assert_eq!(kinematic, want != FLOW, "particle {i}");
            if pc.cold.group[i] == FLOW && want != FLOW {
                frozen[want as usize] += 1;
                assert_eq!(pf.hot.omega.get(j), [0.0; 3]);
            }
        }
        assert!(frozen[1] > 10 && frozen[2] > 10, "{frozen:?}");
        let lid_mass: f64 = (0..pf.len())
            .filter(|&i| pf.cold.group[i] == TOP)
            .map(|i| pf.cold.mass[i])
            .sum();
        assert_eq!(f.lid_mass.to_bits(), lid_mass.to_bits());
        assert!(f.lid_mass > cell.lid_mass);
        let (s0, s1) = (
            crate::measure::SpherePlacement::default().resolve(&cell),
            crate::measure::SpherePlacement::default().resolve(&f),
        );
        let rmax = 0.5 * f.spec.dmax_ratio * d;
        let mid = 0.5 * (f.bottom_z + f.lid_z);
        let clear = (mid - f.bottom_z - rmax - depth_d * d).min(0.5 * f.lx.min(f.ly) - rmax);
        assert!((s1.radius - clear).abs() < 1e-15, "{} {clear}", s1.radius);
        assert!(s1.radius <= s0.radius && s1.radius <= mid - f.bottom_z - rmax - depth_d * d);

        // Carried rigidly: every platform particle's offset from a lattice particle of the
        // same platform is unchanged (x modulo the period) after a strain of shear.
        let offsets = |c: &ShearCell| {
            let p = &c.sim.particles;
            // The platform's particle of the smallest id (the order changes at rebuilds).
            let lattice = |g| {
                (0..p.len())
                    .filter(|&i| p.cold.group[i] == g)
                    .min_by_key(|&i| p.cold.id[i])
                    .unwrap()
            };
            let mut out: Vec<(u32, [f64; 3])> = Vec::new();
            for g in [BOTTOM, TOP] {
                let a = p.hot.pos.get(lattice(g));
                for i in (0..p.len()).filter(|&i| p.cold.group[i] == g) {
                    let b = p.hot.pos.get(i);
                    let dx = (b[0] - a[0]).rem_euclid(c.lx);
                    let dy = (b[1] - a[1]).rem_euclid(c.ly);
                    out.push((p.cold.id[i], [dx, dy, b[2] - a[2]]));
                }
            }
            out.sort_by_key(|o| o.0);
            out
        };
        let mut g = f.clone();
        let before = offsets(&g);
        g.run_strain(1.0).unwrap();
        let after = offsets(&g);
        assert_eq!(before.len(), after.len());
        for (a, b) in before.iter().zip(&after) {
            assert_eq!(a.0, b.0);
            for k in 0..3 {
                // Rounding of x += v dt over the steps, and of the wrap (m).
                let (x, y) = (a.1[k], b.1[k]);
                let period = [g.lx, g.ly, f64::INFINITY][k];
                let diff = (x - y).abs().min(period - (x - y).abs());
                assert!(diff < 1e-9, "particle {}: offset {k} {x} -> {y}", a.0);
            }
        }
        assert!(g
            .sim
            .particles
            .hot
            .pos
            .cols()
            .iter()
            .all(|c| c.iter().all(|v| v.is_finite())));

        let e = cell.refrozen(10.0).unwrap_err().to_string();
        assert!(e.contains("cell.platform_frozen_depth_d"), "{e}");
        let e = cell.refrozen(f64::NAN).unwrap_err().to_string();
        assert!(e.contains("cell.platform_frozen_depth_d"), "{e}");
    }

    #[test]
    fn rescaled_rejects_a_bad_diameter() {
        let a = ShearCell::new(&ShearCellSpec::seed(0.04, 950.0, 3.0)).unwrap();
        let e = a.rescaled(-1.0).unwrap_err().to_string();
        assert!(e.contains("particles.d_m"), "{e}");
    }
}
