//! Conservation laws of the integrator and the contact law.
//!
//! Contract:
//! - ε = 1, μ = 0: the total energy (kinetic + Hertz elastic) of a periodic gas of 1000
//!   polydisperse spheres stays within 1e-5 relative of its initial value over 1e5 steps,
//!   with no drift (the mean of the last tenth within 2e-6 of the first tenth's).
//!   Velocity Verlet is symplectic, so the error is bounded and oscillates with the
//!   contacts; the bound is set by dt = tc/100 at the fastest expected impact.
//! - friction and damping on: total linear momentum of the periodic gas is conserved to
//!   round-off (forces are applied pairwise equal and opposite), relative 1e-12 of Σ m|v|;
//! - an isolated cluster (no periodic images): linear and angular momentum (orbital +
//!   spin) conserved to round-off, 1e-12 relative. Contact torques are taken about the
//!   common contact point, so Σ x × F + τ vanishes pair by pair at each configuration,
//!   and the drift x += v dt leaves Σ m x × v unchanged.

use bagnold::engine::contact::material::{Material, PairCoeffs};
use bagnold::engine::contact::{hertz_contact_time, LawParts};
use bagnold::engine::domain::Domain;
use bagnold::engine::real::cross;
use bagnold::engine::sim::{SimConfig, Simulation};
use bagnold::engine::store::Particles;
use bagnold::scene::gas::{periodic_gas, GasSpec};

fn dt_for(mat: &Material, v: f64, steps_per_contact: f64) -> f64 {
    let c = PairCoeffs::mix(mat, mat).unwrap();
    let r: f64 = 0.5 * 0.81 * 0.04;
    let m = 1095.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    hertz_contact_time(m / 2.0, r / 2.0, c.e_star, v) / steps_per_contact
}

fn momentum(p: &Particles) -> ([f64; 3], [f64; 3], f64) {
    let (h, c) = (&p.hot(), &p.cold());
    let (mut lin, mut ang, mut scale) = ([0.0; 3], [0.0; 3], 0.0);
    for i in 0..p.len() {
        let v = h.vel.get(i);
        let m = c.mass[i];
        let x = h.pos.get(i);
        let l = cross(x, v);
        let w = h.omega.get(i);
        for k in 0..3 {
            lin[k] += m * v[k];
            ang[k] += m * l[k] + c.inertia[i] * w[k];
        }
        scale += m * (v[0].abs() + v[1].abs() + v[2].abs());
    }
    (lin, ang, scale)
}

#[test]
fn elastic_frictionless_gas_conserves_energy() {
    let mat = Material {
        restitution: 1.0,
        friction: 0.0,
        ..Material::seed_polystyrene()
    };
    let (p, dom) = periodic_gas(&GasSpec::seed(1000, 0.3, 11)).unwrap();
    let mut cfg = SimConfig::new(dt_for(&mat, 8.0, 100.0), 0.006);
    cfg.parts = LawParts {
        friction: false,
        damping: false,
    };
    let mut sim = Simulation::new(p, dom, vec![mat], vec![], cfg).unwrap();
    let e0 = sim.system_energy();
    let steps = 100_000;
    let mut dev = Vec::with_capacity(steps / 100);
    let mut contacts = 0usize;
    for _ in 0..steps / 100 {
        sim.run(100).unwrap();
        dev.push((sim.system_energy() - e0) / e0);
        contacts += sim.stats().contacts;
    }
    assert!(
        contacts > 1000,
        "the gas must collide: {contacts} contacts sampled"
    );
    let worst = dev.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    assert!(worst < 1e-5, "energy deviation {worst:.3e}");
    let tenth = dev.len() / 10;
    let first: f64 = dev[..tenth].iter().sum::<f64>() / tenth as f64;
    let last: f64 = dev[dev.len() - tenth..].iter().sum::<f64>() / tenth as f64;
    assert!(
        (last - first).abs() < 2e-6,
        "drift {first:.3e} -> {last:.3e}"
    );
}

#[test]
fn frictional_damped_gas_conserves_linear_momentum() {
    let mat = Material::seed_polystyrene();
    let (p, dom) = periodic_gas(&GasSpec::seed(1000, 0.3, 5)).unwrap();
    let cfg = SimConfig::new(dt_for(&mat, 8.0, 50.0), 0.006);
    let mut sim = Simulation::new(p, dom, vec![mat], vec![], cfg).unwrap();
    let (l0, _, scale) = momentum(sim.particles());
    sim.run(20_000).unwrap();
    let (l1, _, _) = momentum(sim.particles());
    for k in 0..3 {
        assert!(
            (l1[k] - l0[k]).abs() < 1e-12 * scale,
            "axis {k}: {} -> {}",
            l0[k],
            l1[k]
        );
    }
}

#[test]
fn isolated_cluster_conserves_linear_and_angular_momentum() {
    let mat = Material::seed_polystyrene();
    // A dense gas released without periodic images: it collides and expands.
    let (p, _) = periodic_gas(&GasSpec::seed(500, 0.28, 9)).unwrap();
    let cfg = SimConfig::new(dt_for(&mat, 8.0, 50.0), 0.006);
    let mut sim = Simulation::new(p, Domain::open(), vec![mat], vec![], cfg).unwrap();
    let (l0, a0, scale) = momentum(sim.particles());
    let mut contacts = 0;
    for _ in 0..100 {
        sim.run(100).unwrap();
        contacts += sim.stats().contacts;
    }
    assert!(contacts > 100, "{contacts}");
    let (l1, a1, _) = momentum(sim.particles());
    let size = 20.0 * 0.04;
    for k in 0..3 {
        assert!((l1[k] - l0[k]).abs() < 1e-12 * scale, "linear {k}");
        assert!(
            (a1[k] - a0[k]).abs() < 1e-12 * scale * size,
            "angular {k}: {} -> {}",
            a0[k],
            a1[k]
        );
    }
}
