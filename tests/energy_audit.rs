//! The energy audit: the ledger books every force's work as velocity Verlet applies it,
//! so what is left is the integrator's own error, and it converges at its order.
//!
//! The ledger: |ΔE − W − S + D| against W, with E the kinetic + elastic energy, W the work
//! of the platforms, S the energy the incremental Mindlin law creates when ks changes under
//! a stored shear force, and D the damping and friction dissipation. The dashpots and the
//! slider are booked as the trapezoid of the force the last step applied and this step's,
//! times the step's relative displacement (vrel dt at the half-step velocities the drift
//! used): velocity Verlet changes the kinetic energy by exactly that trapezoid of the total
//! force (up to |F|² dt²/8m, which telescopes), so D and the slip are what the integrator
//! dissipated, and the residual is the trapezoid error of the conservative Hertz spring and
//! the contacts' non-smooth onset, second order. Booked with the end force alone (the
//! ledger before), the closure fell like 1/N: 5.9e-3 at 50 steps per contact on this cell,
//! 1.6e-3 at 200, 6.4e-4 at 400 (`bagnold run profiles/seed-dense.toml --set
//! time.steps_per_contact=N --set measure.min_strain=3 --set measure.max_strain=6`).

use bagnold::scene::impact::{simulate, Impact};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};
use bagnold::shear::run::{run_to_steady, RunSettings};

/// Contract: over a steady window of the 950 Pa dense cell at the default resolution (50
/// steps per contact), the ledger closes within 1e-3 of W (the goal at the
/// default resolution). The old booking needed 800 steps per contact for it (5.9e-3 at
/// 50, 6.4e-4 at 400 in one run and 1.16e-3 in another); with the trapezoid the dense
/// state closes to −2.2e-4 at 50 over the quick tradeoff's window and −8.8e-5 over
/// `profiles/table2-e.toml`'s strain 4–40, so the bound leaves a factor 4 or more for the
/// residual's fluctuation with the trajectory.
#[test]
fn ledger_closes_over_a_steady_window() {
    let mut spec = ShearCellSpec::seed(0.01, 950.0, 4.0);
    spec.steps_per_contact = 50.0;
    let mut cell = ShearCell::new(&spec).unwrap();
    let settings = RunSettings {
        min_strain: 3.0,
        max_strain: 4.0,
        ..RunSettings::default()
    };
    let (s, _) = run_to_steady(&mut cell, &settings, |_, _| {}).unwrap();
    assert!(s.energy_work_in_j > 0.0);
    let closure = s.energy_closure_rel.expect("work went in");
    assert!(
        closure.abs() < 1e-3,
        "closure {:.3e} of W = {:.3e} J (S = {:.3e} J)",
        closure,
        s.energy_work_in_j,
        s.energy_mindlin_stiffness_j
    );
}

/// Contract: the closure of an impact with friction, damping and spin converges at the
/// integrator's second order: from 25 to 100 steps per contact the fitted order is at
/// least 1.8, for a head-on impact (dashpots only) and an oblique one that sticks, slips
/// and spins (40°, 30 rad/s, unequal spheres). Measured 2.4 and 2.5
/// (`bagnold collide [--angle-deg 40 --spin 30 --diameter2 0.03] --steps-per-contact N`:
/// −2.4e-3, −4.5e-4, −8.3e-5 head-on; −1.0e-3, −1.8e-4, −3.1e-5 oblique). The old
/// booking (dashpots and slip with the end force alone) measured orders 1.15 and 1.24
/// (+6.5e-3 and +1.3e-3 head-on, +2.5e-3 and +4.5e-4 oblique, at 25 and 100), below
/// the bound by far more than the fit's scatter (±0.1 between these two cases).
#[test]
fn impact_closure_converges_at_second_order() {
    for (name, imp) in [
        ("head-on", Impact::seed_default()),
        (
            "oblique",
            Impact {
                angle_deg: 40.0,
                spin_rad_per_s: 30.0,
                diameter2_m: Some(0.03),
                ..Impact::seed_default()
            },
        ),
    ] {
        let at = |n: f64| {
            simulate(&Impact {
                steps_per_contact: n,
                ..imp
            })
            .unwrap()
            .energy_closure_rel
            .abs()
        };
        let (coarse, fine) = (at(25.0), at(100.0));
        let order = (coarse / fine).log2() / 2.0;
        assert!(
            order >= 1.8,
            "{name}: closure {coarse:.3e} at 25, {fine:.3e} at 100 steps per contact: order \
             {order:.2}"
        );
    }
}
