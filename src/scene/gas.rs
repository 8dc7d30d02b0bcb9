//! A granular gas in a fully periodic cube: particles on a jittered lattice (never
//! overlapping), random velocities with zero total momentum. Used by the conservation
//! tests and as the dilute-regime scene.

use crate::engine::contact::material::{Material, PairCoeffs};
use crate::engine::contact::{hertz_contact_time, LawParts};
use crate::engine::domain::Domain;
use crate::engine::rng::Rng;
use crate::engine::sim::{SimConfig, Simulation};
use crate::engine::store::{Kind, ParticleInit, Particles};
use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug)]
pub struct GasSpec {
    pub particles: usize,
    /// Nominal diameter d (m); diameters are uniform by number in [dmin_ratio, dmax_ratio]·d.
    pub d_m: f64,
    pub dmin_ratio: f64,
    pub dmax_ratio: f64,
    pub solid_fraction: f64,
    /// RMS of each velocity component (m/s); spins get the same RMS surface speed.
    pub speed_rms: f64,
    pub density: f64,
    pub seed: u64,
}

impl GasSpec {
    /// The seed paper's size distribution (its Fig. 2: 0.81–1.13 d).
    pub fn seed(particles: usize, solid_fraction: f64, seed: u64) -> Self {
        Self {
            particles,
            d_m: 0.04,
            dmin_ratio: 0.81,
            dmax_ratio: 1.13,
            solid_fraction,
            speed_rms: 1.0,
            density: 1095.0,
            seed,
        }
    }
}

/// Which ingredients a gas runs: the rest (gravity, walls, platforms) it never has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GasModel {
    /// Spins and torques.
    pub rotation: bool,
    /// Coulomb friction and the tangential spring.
    pub friction: bool,
    /// Viscous damping.
    pub damping: bool,
}

impl GasModel {
    /// The full law of the seed paper's material: friction, damping, rotation.
    pub fn full() -> Self {
        Self {
            rotation: true,
            friction: true,
            damping: true,
        }
    }

    /// Frictionless, non-rotating spheres with damping: what a dissipative hard-sphere
    /// gas needs of the law.
    pub fn frictionless() -> Self {
        Self {
            rotation: false,
            friction: false,
            damping: true,
        }
    }
}

/// The gas of `spec` as a simulation of the seed paper's material (Table 1) with the
/// ingredients of `model`: the time step is the Hertz contact time of two smallest
/// spheres at 4 × the rms component speed over 50, the skin 0.15 d.
pub fn gas_simulation(spec: &GasSpec, model: GasModel) -> Result<Simulation> {
    let (p, dom) = periodic_gas(spec)?;
    let m = Material {
        density_kg_m3: spec.density,
        ..Material::seed_polystyrene()
    };
    let c = PairCoeffs::mix(&m, &m)?;
    let r = 0.5 * spec.dmin_ratio * spec.d_m;
    let mass = m.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let dt = hertz_contact_time(0.5 * mass, 0.5 * r, c.e_star, 4.0 * spec.speed_rms) / 50.0;
    let mut cfg = SimConfig::new(dt, 0.15 * spec.d_m);
    cfg.rotation = model.rotation;
    cfg.parts = LawParts {
        friction: model.friction,
        damping: model.damping,
    };
    // A cooling gas loses energy all the time; the ledger is kept, not checked.
    cfg.check_every = 0;
    Simulation::new(p, dom, vec![m], vec![], cfg)
}

pub fn periodic_gas(spec: &GasSpec) -> Result<(Particles, Domain)> {
    let mut rng = Rng::new(spec.seed);
    let n = spec.particles;
    let radii: Vec<f64> = (0..n)
        .map(|_| 0.5 * spec.d_m * rng.range(spec.dmin_ratio, spec.dmax_ratio))
        .collect();
    let vol: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    let l = (vol / spec.solid_fraction).cbrt();
    let m = (n as f64).cbrt().ceil() as usize;
    let a = l / m as f64;
    let dmax = spec.dmax_ratio * spec.d_m;
    if a <= dmax {
        return Err(Error::invalid(
            "solid_fraction",
            spec.solid_fraction,
            "a value low enough that the lattice spacing exceeds the largest diameter",
        ));
    }
    let jitter = 0.5 * (a - dmax);
    let sites = rng.permutation(m * m * m);
    let mut p = Particles::new();
    let mut mom = [0.0; 3];
    let mut mass = 0.0;
    for (k, &r) in radii.iter().enumerate() {
        let s = sites[k];
        let (ix, iy, iz) = (s % m, (s / m) % m, s / (m * m));
        let c = |i: usize, rng: &mut Rng| (i as f64 + 0.5) * a + rng.range(-jitter, jitter);
        let pos = [c(ix, &mut rng), c(iy, &mut rng), c(iz, &mut rng)];
        let vel = [
            spec.speed_rms * rng.normal(),
            spec.speed_rms * rng.normal(),
            spec.speed_rms * rng.normal(),
        ];
        let w = spec.speed_rms / r;
        let omega = [w * rng.normal(), w * rng.normal(), w * rng.normal()];
        let i = p.push(ParticleInit {
            pos,
            vel,
            omega,
            radius: r,
            density: spec.density,
            kind: Kind::Free,
            material: 0,
            group: 0,
        });
        let mi = p.cold.mass[i];
        mass += mi;
        for d in 0..3 {
            mom[d] += mi * vel[d];
        }
    }
    // Remove the centre-of-mass drift.
    for i in 0..n {
        let v = p.hot.vel.get(i);
        p.hot.vel.set(
            i,
            [
                v[0] - mom[0] / mass,
                v[1] - mom[1] / mass,
                v[2] - mom[2] / mass,
            ],
        );
    }
    let dom = Domain::new([0.0; 3], [l; 3], [true; 3])?;
    Ok((p, dom))
}
