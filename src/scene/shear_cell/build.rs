//! The initial state of a cell: two platforms of particles on square lattices, the flow
//! between them at a low solid fraction with a linear velocity profile, and the time step
//! from the Hertz contact time.

use super::packing::{draw_ratio, random_sequential};
use super::servo::servo_drag;
use super::{ShearCell, ShearCellSpec, BOTTOM, FLOW, TOP};
use crate::engine::contact::material::PairCoeffs;
use crate::engine::contact::{hertz_contact_time, LawParts};
use crate::engine::domain::Domain;
use crate::engine::neighbor::HorizontalFlow;
use crate::engine::rng::Rng;
use crate::engine::sim::{SimConfig, Simulation};
use crate::engine::store::{Kind, ParticleInit, Particles};
use crate::error::{Error, Result};
use crate::shear::profile::{self, Profile};
use std::path::Path;

/// The lid's mass: its particles' (group [`TOP`]), summed in index order.
pub(super) fn lid_mass_of(sim: &Simulation) -> f64 {
    let c = &sim.particles.cold;
    (0..sim.particles.len())
        .filter(|&i| c.group[i] == TOP)
        .map(|i| c.mass[i])
        .sum()
}

impl ShearCell {
    /// The cell a resolved profile describes (its run settings: [`Profile::run_settings`]).
    pub fn from_profile(profile: &Profile) -> Result<Self> {
        Self::new(&profile.cell_spec())
    }

    /// The cell of the TOML profile at `path`, with `key.path=value` overrides; errors name
    /// the file, the key, the value and what is allowed.
    pub fn from_profile_path(path: &Path, overrides: &[String]) -> Result<Self> {
        let profile = profile::load(path, overrides)?;
        Self::from_profile(&profile)
    }

    /// The cell of a TOML profile's text, with `key.path=value` overrides.
    pub fn from_profile_str(text: &str, overrides: &[String]) -> Result<Self> {
        let profile = profile::parse(text, overrides)?;
        Self::from_profile(&profile)
    }

    /// Build the cell `spec` describes: both platforms, the flow as a random packing with
    /// a linear velocity profile, the time step from the Hertz contact time at the impact
    /// speed. Errors name the spec field at fault.
    pub fn new(spec: &ShearCellSpec) -> Result<Self> {
        let s = spec;
        s.material.validate("material")?;
        let d = s.d_m;
        let lx = s.lx_d * d;
        let ly = s.ly_d * d;
        let mut rng = Rng::new(s.seed);
        let [nx, ny] = s.platforms.lattice.unwrap_or([
            s.lx_d.round().max(1.0) as usize,
            s.ly_d.round().max(1.0) as usize,
        ]);
        if nx == 0 || ny == 0 {
            return Err(Error::invalid(
                "cell.platform_lattice",
                format!("[{nx}, {ny}]"),
                "at least one particle per side in x and in y",
            ));
        }
        let n_plat = nx * ny;
        if s.particles <= 2 * n_plat {
            return Err(Error::invalid(
                "cell.particles",
                s.particles,
                &format!(
                    "more than the {} platform particles of a {nx} × {ny} lattice each side",
                    2 * n_plat
                ),
            ));
        }
        let n_flow = s.particles - 2 * n_plat;
        let rmax = 0.5 * s.dmax_ratio * d;
        let mut radii: Vec<f64> = (0..n_flow)
            .map(|_| 0.5 * d * draw_ratio(&mut rng, s.dmin_ratio, s.dmax_ratio, s.by_mass))
            .collect();
        // Place large particles first: random sequential addition packs them more easily.
        radii.sort_by(|a, b| b.total_cmp(a));
        let v_solid: f64 = radii
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .sum();
        // Flow region between the platforms' particle tops; its height sets φ0.
        let gap = v_solid / (s.initial_solid_fraction * lx * ly);
        let bottom_z = 0.0;
        let zlo = bottom_z + 2.0 * rmax;
        let lid_z = (zlo + gap + 2.0 * rmax).max(s.height_d * d);
        let zhi = lid_z - 2.0 * rmax;

        let mut p = Particles::new();
        let base = ParticleInit {
            pos: [0.0; 3],
            vel: [0.0; 3],
            omega: [0.0; 3],
            radius: 0.5 * d,
            density: s.material.density_kg_m3,
            kind: Kind::Kinematic,
            material: 0,
            group: BOTTOM,
        };
        let v = s.shear_velocity_m_per_s;
        for (group, z, vel) in [(BOTTOM, bottom_z, [-v, 0.0, 0.0]), (TOP, lid_z, [0.0; 3])] {
            for iy in 0..ny {
                for ix in 0..nx {
                    let (mut x, mut y) = (
                        (ix as f64 + 0.5) * lx / nx as f64,
                        (iy as f64 + 0.5) * ly / ny as f64,
                    );
                    if s.random_platform {
                        x += rng.range(-0.25, 0.25) * lx / nx as f64;
                        y += rng.range(-0.25, 0.25) * ly / ny as f64;
                    }
                    // Drawn even when monodisperse, so the flow's packing stays the same.
                    let ratio = draw_ratio(&mut rng, s.dmin_ratio, s.dmax_ratio, s.by_mass);
                    p.push(ParticleInit {
                        pos: [x, y, z],
                        vel,
                        radius: 0.5 * d * if s.platforms.monodisperse { 1.0 } else { ratio },
                        group,
                        // Undamped platforms: the same material under another index, whose
                        // pair with the flow's has no dashpots (below).
                        material: u16::from(s.platforms.undamped),
                        ..base
                    });
                }
            }
        }
        let placed = random_sequential(&radii, [lx, ly], zlo, zhi, &mut rng).ok_or_else(|| {
            Error::invalid(
                "cell.initial_solid_fraction",
                s.initial_solid_fraction,
                "a value random sequential addition reaches for these particles (try <= 0.3)",
            )
        })?;
        for (pos, &r) in placed.iter().zip(&radii) {
            // A linear shear profile from −V at the bottom to 0 at the lid, plus a little noise.
            let frac = (pos[2] - bottom_z) / (lid_z - bottom_z);
            let vel = [
                -v * (1.0 - frac) + 0.01 * v * rng.normal(),
                0.01 * v * rng.normal(),
                0.01 * v * rng.normal(),
            ];
            p.push(ParticleInit {
                pos: *pos,
                vel,
                radius: r,
                kind: Kind::Free,
                group: FLOW,
                ..base
            });
        }

        let coeffs = PairCoeffs::mix(&s.material, &s.material)?;
        let rmin = 0.5 * s.dmin_ratio * d;
        let mmin = s.material.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * rmin.powi(3);
        let v_imp = s.impact_speed_m_per_s.unwrap_or(v);
        if !(v_imp.is_finite() && v_imp > 0.0) {
            return Err(Error::invalid(
                "time.impact_speed_m_per_s",
                v_imp,
                "a speed > 0 (or 0 to use the shear velocity)",
            ));
        }
        let tc = hertz_contact_time(0.5 * mmin, 0.5 * rmin, coeffs.e_star, v_imp);
        let dt = tc / s.steps_per_contact;
        let mut cfg = SimConfig::new(dt, s.skin_d * d);
        let has_friction = s.material.friction > 0.0;
        let has_damping = s.material.restitution < 1.0;
        if s.model.friction == Some(true) && !has_friction {
            return Err(Error::invalid(
                "model.friction",
                true,
                "false or unset while the material's friction coefficient is 0",
            ));
        }
        if s.model.damping == Some(true) && !has_damping {
            return Err(Error::invalid(
                "model.damping",
                true,
                "false or unset while the material's restitution is 1",
            ));
        }
        cfg.parts = LawParts {
            friction: s.model.friction.unwrap_or(has_friction),
            damping: s.model.damping.unwrap_or(has_damping),
        };
        cfg.rotation = s.model.rotation;
        cfg.ledger = s.model.ledger;
        cfg.local_damping = s.model.local_damping;
        cfg.max_overlap_ratio = s.max_overlap_ratio;
        cfg.precision = s.precision;
        // The platforms inject energy all the time; the ledger is audited by the run.
        cfg.check_every = 0;
        let dom = Domain::new([0.0, 0.0, 0.0], [lx, ly, 0.0], [true, true, false])?;
        let materials = if s.platforms.undamped {
            vec![s.material, s.material]
        } else {
            vec![s.material]
        };
        let mut sim = Simulation::new(p, dom, materials, vec![], cfg)?;
        if s.platforms.undamped {
            sim.undamp_pair(0, 1)?;
        }
        // The platforms impose u = −V at the bottom and 0 at the lid; with it the
        // neighbour list is rebuilt for the flow's departures from that shear only.
        sim.reference_flow = Some(HorizontalFlow {
            u0: [-v, 0.0],
            z0: bottom_z,
            gradient: [v / (lid_z - bottom_z), 0.0],
        });

        let area = lx * ly;
        let lid_mass = lid_mass_of(&sim);
        let servo_w_max = s.servo_max_speed_ratio * v;
        let lid_damping = servo_drag(s, area, lid_mass, s.sigma_n_pa, v);
        let cell = Self {
            sim,
            spec: s.clone(),
            lx,
            ly,
            bottom_z,
            lid_z,
            lid_velocity: 0.0,
            lid_mass,
            lid_damping,
            servo_w_max,
            lid_stress_pa: 0.0,
            strain: 0.0,
            target_sigma_pa: s.sigma_n_pa,
            lid_stress_integral: 0.0,
            lid_clamp_integral: 0.0,
            frozen_reach: 0.0,
            lid: Vec::new(),
            lid_generation: None,
        };
        cell.check_servo(s.sigma_n_pa, v, cell.sim.config.dt)?;
        match s.platforms.frozen {
            None => Ok(cell),
            Some(f) => {
                let mut cell = cell;
                cell.run_strain(f.after_strain)?;
                cell.refrozen(f.depth_d)
            }
        }
    }
}
