//! PFC's local damping (`SimConfig::local_damping`, a profile's `model.local_damping`)
//! against its analytic effect, and its energy booking.
//!
//! - A free sphere falling under gravity with α: the force each step after the first is
//!   m g (1 − α) (the damping is α |F| against the velocity's sign), so the velocity changes
//!   by −(1 − α) g dt a step, to rounding (1e-12 relative); at rest it is not held
//!   (sign(0) = 0: the first force is m g).
//! - The ledger books α |F|·|v| at the half-step velocity: the closure (energy now − start −
//!   work in + dissipated) is the booking's first-order error, so it halves with dt (ratio
//!   within [1.8, 2.2]) and is below 1e-2 of the work in at dt = 1e-4 s over 0.1 s.
//! - Spins: the rule scales the torque, not ω: a spinning sphere without torque keeps ω.
//! - α outside [0, 1) is refused by name; off (0), the fall is free (v = −g t exactly)
//!   and nothing is booked.

use bagnold::engine::contact::material::Material;
use bagnold::engine::domain::Domain;
use bagnold::engine::sim::{SimConfig, Simulation};
use bagnold::engine::store::{Kind, ParticleInit, Particles};

const G: f64 = 9.81;

fn falling(alpha: f64, dt: f64, omega: [f64; 3]) -> Simulation {
    let mat = Material::seed_polystyrene();
    let mut p = Particles::new();
    p.push(ParticleInit {
        pos: [0.0; 3],
        vel: [0.0; 3],
        omega,
        radius: 0.02,
        density: mat.density_kg_m3,
        kind: Kind::Free,
        material: 0,
        group: 0,
    });
    let mut cfg = SimConfig::new(dt, 0.004);
    cfg.gravity = Some([0.0, 0.0, -G]);
    cfg.local_damping = alpha;
    cfg.check_every = 0;
    Simulation::new(p, Domain::open(), vec![mat], vec![], cfg).unwrap()
}

fn vz(sim: &Simulation) -> f64 {
    sim.particles().velocities().get(0)[2]
}

#[test]
fn a_falling_sphere_accelerates_at_one_minus_alpha_g() {
    let (alpha, dt) = (0.4, 1e-4);
    let mut sim = falling(alpha, dt, [0.0; 3]);
    sim.step().unwrap();
    // The first half kick used the force at rest (no damping), the second the damped one.
    let v1 = vz(&sim);
    let want1 = -0.5 * G * dt - 0.5 * (1.0 - alpha) * G * dt;
    assert!((v1 - want1).abs() < 1e-12 * want1.abs(), "{v1} vs {want1}");
    for _ in 0..100 {
        let before = vz(&sim);
        sim.step().unwrap();
        let dv = vz(&sim) - before;
        let want = -(1.0 - alpha) * G * dt;
        assert!((dv - want).abs() < 1e-9 * want.abs(), "{dv} vs {want}");
    }
}

#[test]
fn the_ledger_books_the_damping_to_first_order() {
    let closure = |dt: f64| {
        let mut sim = falling(0.5, dt, [0.0; 3]);
        sim.run((0.1 / dt).round() as u64).unwrap();
        let l = sim.ledger();
        assert!(l.local_damping > 0.0 && l.work_in > 0.0);
        sim.energy_residual() / l.work_in
    };
    let (a, b) = (closure(1e-4), closure(5e-5));
    eprintln!("closure {a:e} at dt 1e-4, {b:e} at 5e-5");
    assert!(a.abs() < 1e-2, "{a:e}");
    let ratio = a / b;
    assert!((1.8..=2.2).contains(&ratio), "first order: ratio {ratio}");
}

#[test]
fn spins_are_damped_by_the_same_rule() {
    // No torque: ω stays (|T| = 0, nothing to damp); the rule scales |T|, not ω.
    let mut sim = falling(0.7, 1e-4, [5.0, 0.0, 0.0]);
    sim.run(50).unwrap();
    assert_eq!(sim.particles().angular_velocities().get(0), [5.0, 0.0, 0.0]);
}

#[test]
fn alpha_outside_zero_to_one_is_refused_and_zero_is_the_plain_step() {
    for bad in [-0.1, 1.0, f64::NAN] {
        let mat = Material::seed_polystyrene();
        let mut cfg = SimConfig::new(1e-4, 0.004);
        cfg.local_damping = bad;
        let e = Simulation::new(Particles::new(), Domain::open(), vec![mat], vec![], cfg)
            .expect_err("refused")
            .to_string();
        assert!(e.contains("local_damping"), "{e}");
    }
    // Off: free fall, exact for velocity Verlet under a constant force; nothing booked.
    let mut a = falling(0.0, 1e-4, [1.0, 2.0, 3.0]);
    a.run(100).unwrap();
    let want = -G * 100.0 * 1e-4;
    assert!(
        (vz(&a) - want).abs() < 1e-12 * want.abs(),
        "{} vs {want}",
        vz(&a)
    );
    assert_eq!(a.ledger().local_damping, 0.0);
    assert!(!a.ingredients().local_damping);
    assert!(falling(0.7, 1e-4, [0.0; 3]).ingredients().local_damping);
}
