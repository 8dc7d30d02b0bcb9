//! Where explicit DEM fails, bagnold stops with an error that names the cause, never
//! writing NaN.
//!
//! Contract:
//! - a time step far too large (2 steps per contact at the shear speed) in the sheared
//!   seed cell ends in `Error::Unstable` whose message names the time step, before any
//!   non-finite value escapes into the state;
//! - a head-on impact so fast that Hertz theory breaks down (overlap beyond 10 % of the
//!   radius: polystyrene spheres at 300 m/s) is refused the same way;
//! - an elastic, frictionless dilute gas with a time step 5× too large for its fastest
//!   impacts still runs, but its energy is no longer conserved to 1e-5 — the conservation
//!   test's bound is a property of the resolution, not luck (measured 1.8e-5 at 20 steps
//!   per contact against < 1e-5 at 100; the error scales as (dt/tc)²).

use bagnold::engine::contact::material::{Material, PairCoeffs};
use bagnold::engine::contact::{hertz_contact_time, LawParts};
use bagnold::engine::sim::{SimConfig, Simulation};
use bagnold::scene::gas::{periodic_gas, GasSpec};
use bagnold::scene::impact::{simulate, Impact};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};
use bagnold::Error;

#[test]
fn time_step_too_large_is_an_error_naming_dt() {
    let mut spec = ShearCellSpec::seed(0.04, 25_000.0, 30.0);
    spec.steps_per_contact = 2.0;
    let mut cell = ShearCell::new(&spec).unwrap();
    let err = cell
        .run(200_000)
        .expect_err("a 2-steps-per-contact run must fail");
    let msg = err.to_string();
    assert!(matches!(err, Error::Unstable(_)), "{msg}");
    assert!(msg.contains("dt = "), "{msg}");
    let h = &cell.sim().particles().hot();
    assert!(
        h.pos.x().iter().chain(h.pos.z()).all(|x| x.is_finite()),
        "non-finite positions escaped"
    );
}

#[test]
fn impact_beyond_hertz_validity_is_refused() {
    let mut imp = Impact::seed_default();
    imp.speed_m_per_s = 300.0;
    let err = simulate(&imp).expect_err("300 m/s polystyrene impact overlaps > 10 %");
    assert!(err.to_string().contains("overlap"), "{err}");
}

#[test]
fn under_resolved_elastic_gas_loses_conservation() {
    let mat = Material {
        restitution: 1.0,
        friction: 0.0,
        ..Material::seed_polystyrene()
    };
    let (p, dom) = periodic_gas(&GasSpec::seed(1000, 0.3, 11)).unwrap();
    let c = PairCoeffs::mix(&mat, &mat).unwrap();
    let r: f64 = 0.5 * 0.81 * 0.04;
    let m = 1095.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // 20 steps per contact at the mean impact speed, ~5x coarser than the conservation test.
    let dt = hertz_contact_time(m / 2.0, r / 2.0, c.e_star, 8.0) / 20.0;
    let mut cfg = SimConfig::new(dt, 0.006);
    cfg.parts = LawParts {
        friction: false,
        damping: false,
    };
    cfg.check_every = 0;
    let mut sim = Simulation::new(p, dom, vec![mat], vec![], cfg).unwrap();
    let e0 = sim.system_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        sim.run(100).unwrap();
        worst = worst.max(((sim.system_energy() - e0) / e0).abs());
    }
    assert!(
        worst > 1e-5,
        "energy error {worst:.2e} should exceed the 1e-5 bound here"
    );
}
