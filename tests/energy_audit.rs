//! The energy audit of a sheared steady state.
//!
//! Contract: over a steady window of the 950 Pa dense cell, the energy ledger closes:
//! |ΔE − W − S + D| < 1e-3 W, with E the kinetic + elastic energy, W the work of the
//! platforms, S the energy the incremental Mindlin law creates when ks changes under a
//! stored shear force, and D the damping and friction dissipation — at 800 steps per
//! contact (at 400 it measured 6.4e-4 in one run and 1.16e-3 in another: the residual
//! also fluctuates with the trajectory, so the test uses 800). What limits it is the
//! first-order error of evaluating the dashpots and the shear increment with the half-step velocity, and the contact's non-smooth onset: the
//! closure falls like 1/N, measured 5.9e-3 at N = 50, 1.6e-3 at 200, 6.4e-4 at 400
//! (`bagnold run profiles/seed-dense.toml --set time.steps_per_contact=N
//! --set measure.min_strain=3 --set measure.max_strain=6`). S is reported, not hidden:
//! it is a few percent of W and must be booked for the audit to close at all.

use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};
use bagnold::shear::run::{run_to_steady, RunSettings};

#[test]
fn ledger_closes_over_a_steady_window() {
    let mut spec = ShearCellSpec::seed(0.01, 950.0, 4.0);
    spec.steps_per_contact = 800.0;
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
