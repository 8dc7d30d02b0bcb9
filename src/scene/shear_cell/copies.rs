//! Copies of a running cell: tiled in x and y (a large scene in the same state),
//! rescaled in d (the paper's collapse applied to a running state), and with rough
//! platforms frozen from its flow.

use super::{ShearCell, BOTTOM, FLOW, TOP};
use crate::engine::domain::Domain;
use crate::engine::neighbor::HorizontalFlow;
use crate::engine::sim::{SimConfig, Simulation};
use crate::engine::store::{Kind, ParticleInit, Particles};
use crate::error::{Error, Result};

impl ShearCell {
    /// Particle `i` as it is now, to build a copy of the cell from.
    fn particle_init(&self, i: usize) -> ParticleInit {
        let (h, c) = (&self.sim.particles.hot, &self.sim.particles.cold);
        ParticleInit {
            pos: h.pos.get(i),
            vel: h.vel.get(i),
            omega: h.omega.get(i),
            radius: c.radius[i],
            density: self.spec.material.density_kg_m3,
            kind: c.kind[i],
            material: c.material[i],
            group: c.group[i],
        }
    }

    /// A simulation of `p` in an lx × ly periodic box with this cell's materials and pair
    /// table (undamped flow–platform pairs stay undamped; contact history starts afresh).
    fn sim_like(&self, p: Particles, lx: f64, ly: f64, config: SimConfig) -> Result<Simulation> {
        let dom = Domain::new([0.0; 3], [lx, ly, 0.0], [true, true, false])?;
        let mut sim = Simulation::new(p, dom, self.sim.materials.clone(), vec![], config)?;
        if self.spec.platforms.undamped {
            sim.undamp_pair(0, 1)?;
        }
        Ok(sim)
    }

    /// The cell copied `nx` × `ny` times in x and y (platforms and lid included, the lid
    /// still one body): a large scene with the same state. Contact history starts afresh.
    pub fn tiled(&self, nx: usize, ny: usize) -> Result<ShearCell> {
        if nx == 0 || ny == 0 {
            return Err(Error::invalid(
                "tiles",
                format!("{nx} x {ny}"),
                "at least 1 x 1",
            ));
        }
        let (lx, ly) = (self.lx * nx as f64, self.ly * ny as f64);
        let mut p = Particles::new();
        for ty in 0..ny {
            for tx in 0..nx {
                for i in 0..self.sim.particles.len() {
                    let mut init = self.particle_init(i);
                    init.pos[0] += tx as f64 * self.lx;
                    init.pos[1] += ty as f64 * self.ly;
                    p.push(init);
                }
            }
        }
        let mut sim = self.sim_like(p, lx, ly, self.sim.config)?;
        sim.reference_flow = self.sim.reference_flow;
        let k = (nx * ny) as f64;
        let mut spec = self.spec.clone();
        spec.lx_d *= nx as f64;
        spec.ly_d *= ny as f64;
        spec.particles *= nx * ny;
        Ok(ShearCell {
            sim,
            spec,
            lx,
            ly,
            lid_mass: self.lid_mass * k,
            lid_damping: self.lid_damping * k,
            ..self.clone()
        })
    }

    /// The same state at mean diameter `d_m`: every length scaled by s = d_m / d, velocities
    /// kept, spins divided by s, time step and skin scaled by s, lid mass by s³ and its
    /// drag by s² — the paper's "all particles were scaled by the same percentage" applied
    /// to a running state. At fixed σn, density and modulus the dynamics are then
    /// self-similar (the contact law has no other length; Eq. 2 scales exactly), which is
    /// the paper's γ̇d collapse. Contact history starts afresh (it relaxes within a contact
    /// time) and the energy ledger restarts at zero.
    pub fn rescaled(&self, d_m: f64) -> Result<ShearCell> {
        if !(d_m.is_finite() && d_m > 0.0) {
            return Err(Error::invalid("particles.d_m", d_m, "a diameter > 0 m"));
        }
        let s = d_m / self.spec.d_m;
        let mut p = Particles::new();
        for i in 0..self.sim.particles.len() {
            let mut init = self.particle_init(i);
            init.pos = init.pos.map(|x| x * s);
            init.omega = init.omega.map(|w| w / s);
            init.radius *= s;
            p.push(init);
        }
        let (lx, ly) = (self.lx * s, self.ly * s);
        let mut config = self.sim.config;
        config.dt *= s;
        config.skin *= s;
        let mut sim = self.sim_like(p, lx, ly, config)?;
        sim.reference_flow = self.sim.reference_flow.map(|f| HorizontalFlow {
            u0: f.u0,
            z0: f.z0 * s,
            gradient: [f.gradient[0] / s, f.gradient[1] / s],
        });
        let mut spec = self.spec.clone();
        spec.d_m = d_m;
        Ok(ShearCell {
            sim,
            spec,
            lx,
            ly,
            bottom_z: self.bottom_z * s,
            lid_z: self.lid_z * s,
            frozen_reach: self.frozen_reach * s,
            lid_mass: self.lid_mass * s * s * s,
            lid_damping: self.lid_damping * s * s,
            lid_stress_integral: self.lid_stress_integral * s,
            lid_clamp_integral: self.lid_clamp_integral * s,
            ..self.clone()
        })
    }

    /// The cell with rough platforms: every flow particle whose centre lies within
    /// `depth_d`·d of a platform's centre plane joins that platform (kinematic, moving with
    /// it: −V in x at the bottom, the lid's w at the top; spin zeroed; the platform's
    /// material slot), so each platform becomes its lattice plus the random layer the flow
    /// had packed against it — the rougher surface of a platform "made of particles" frozen
    /// from a packing (issue 13 §3; `benches/peers/friction/refreeze.py` does the same to a
    /// LAMMPS state). The lid's mass is its particles' again (heavier by the frozen ones;
    /// the drag follows it when a relaxation strain is set); the centre planes, so the
    /// nominal height and strain, stay; the measurement sphere and the gap's regions keep
    /// clear of the frozen layers. Every particle keeps its id. Contact history starts afresh
    /// and the energy ledger at zero; strain and the lid's integrals continue. Refused (naming
    /// `cell.platform_frozen_depth_d`) when no flow particle would be left.
    pub fn refrozen(&self, depth_d: f64) -> Result<ShearCell> {
        const KEY: &str = "cell.platform_frozen_depth_d";
        if !(depth_d.is_finite() && depth_d > 0.0) {
            return Err(Error::invalid(KEY, depth_d, "a depth > 0 (in d)"));
        }
        let depth = depth_d * self.spec.d_m;
        let v = self.spec.shear_velocity_m_per_s;
        let platform_material = u16::from(self.spec.platforms.undamped);
        let mut p = Particles::new();
        let (mut left, mut frozen) = (0usize, 0usize);
        for i in 0..self.sim.particles.len() {
            let mut init = self.particle_init(i);
            if init.group == FLOW && init.kind == Kind::Free {
                let z = init.pos[2];
                let joins = if z - self.bottom_z <= depth {
                    Some((BOTTOM, [-v, 0.0, 0.0]))
                } else if self.lid_z - z <= depth {
                    Some((TOP, [0.0, 0.0, self.lid_velocity]))
                } else {
                    None
                };
                match joins {
                    Some((group, vel)) => {
                        init.group = group;
                        init.kind = Kind::Kinematic;
                        init.vel = vel;
                        init.omega = [0.0; 3];
                        init.material = platform_material;
                        frozen += 1;
                    }
                    None => left += 1,
                }
            }
            // The particle keeps its id (a frozen one is the same particle, now a
            // platform's).
            let k = p.push(init);
            p.cold.id[k] = self.sim.particles.cold.id[i];
        }
        if left == 0 {
            return Err(Error::invalid(
                KEY,
                depth_d,
                &format!(
                    "a depth that leaves flow between the platforms (all {frozen} flow \
                     particles lie within it of a platform's centre plane)"
                ),
            ));
        }
        let mut sim = self.sim_like(p, self.lx, self.ly, self.sim.config)?;
        sim.reference_flow = self.sim.reference_flow;
        let lid_mass = super::build::lid_mass_of(&sim);
        let mut cell = ShearCell {
            sim,
            lid_mass,
            frozen_reach: depth,
            ..self.clone()
        };
        cell.lid_damping = cell.drag_for(cell.target_sigma_pa, v);
        Ok(cell)
    }
}
