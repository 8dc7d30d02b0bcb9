//! The top-platform servo (a damped rigid lid under the target load).
//!
//! Contract:
//! - in a sheared steady state, the time average of the stress the lid feels equals the
//!   target within 1 %. For this lid law the average over a window T is exactly
//!   σ + (M Δw + c Δz)/(A T) (checked to 1e-3, the discretisation of the integral):
//!   the deviation is a boundary term that falls like 1/T — momentum and gap stay
//!   bounded — so 1 % is reached over 8 units of strain (over 4 it was still ±1.3 %);
//! - after the target doubles, the lid settles within 2 strain units: the average lid
//!   stress over the following 2 strain units is within 3 % of the new target (3 %:
//!   over a 2-strain window the boundary term above is ~1 % and the state is still
//!   relaxing towards the new void ratio), and the packing never flies apart (the
//!   platform gap stays within 0.5–2× its value before the step);
//! - unset, `drive.servo_relaxation_strain` leaves the drag σA/V bit for bit; set to s, the
//!   drag is max(σA/V, M·V/(s·h0)): in a dense state (950 Pa, V = 2.6 m/s,
//!   M V²/(σ A h0) ≈ 0.5) still σA/V at s = 1; in a fast collisional one (25 kPa,
//!   V = 118 m/s, M V²/(σ A h0) ≈ 32) the lid's momentum relaxes in one nominal strain unit
//!   (M/c = h0/V to 1e-12), a free lid sinks at V/32, below the speed limit 0.2 V, and the
//!   lid law's budget holds over the compression of the loose start (to 1e-3 of σ, as
//!   above: the limit took no impulse there);
//! - unset, `drive.servo_inertia_strain` leaves the law's mass the platform's M bit for bit;
//!   set to s, the mass is min(M, s·c·h0/V) with the drag c unchanged: in the dense state
//!   (M/c ≈ 0.5 strain units) still M at s = 1; in the fast collisional one the lid's
//!   momentum relaxes in one strain unit (M_s/c = h0/V to 1e-12) under the load's drag σA/V
//!   (bit for bit), the budget holds over the loose start as above, and an s below one
//!   step's strain is refused naming the key and the smallest s the update stands.

use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};

/// Mean lid stress over the next `strain`, and the same mean predicted from the lid's
/// momentum and position change, σ + (M Δw + c Δz)/(A T).
fn window_mean(cell: &mut ShearCell, strain: f64) -> (f64, f64) {
    let (i0, t0) = (cell.lid_stress_integral(), cell.sim().time());
    let (z0, w0) = (cell.lid_z(), cell.lid_velocity());
    cell.run_strain(strain).unwrap();
    let t = cell.sim().time() - t0;
    let boundary = (cell.servo_mass() * (cell.lid_velocity() - w0)
        + cell.lid_damping() * (cell.lid_z() - z0))
        / (cell.area() * t);
    (
        (cell.lid_stress_integral() - i0) / t,
        cell.sigma_n_pa() + boundary,
    )
}

#[test]
fn lid_holds_the_target_and_settles_after_a_step() {
    let spec = ShearCellSpec::seed(0.01, 950.0, 4.0);
    let mut cell = ShearCell::new(&spec).unwrap();
    cell.run_strain(8.0).unwrap();
    let (mean, predicted) = window_mean(&mut cell, 8.0);
    // The lid law itself: exact up to the time discretisation of the integral.
    assert!(
        (mean - predicted).abs() < 1e-3 * 950.0,
        "mean {mean} vs lid-law prediction {predicted}"
    );
    assert!(
        (mean / 950.0 - 1.0).abs() < 0.01,
        "mean lid stress {mean:.1} Pa vs 950"
    );
    let h0 = cell.height();
    cell.set_target_stress(1900.0).unwrap();
    let mut hmin = f64::INFINITY;
    let mut hmax: f64 = 0.0;
    for _ in 0..20 {
        cell.run_strain(0.1).unwrap();
        hmin = hmin.min(cell.height());
        hmax = hmax.max(cell.height());
    }
    let (after, _) = window_mean(&mut cell, 2.0);
    assert!(
        (after / 1900.0 - 1.0).abs() < 0.03,
        "lid stress {after:.1} Pa after the step to 1900"
    );
    assert!(
        hmin > 0.5 * h0 && hmax < 2.0 * h0,
        "gap {hmin}..{hmax} vs {h0}"
    );
}

#[test]
fn the_drag_relaxes_a_fast_lid_within_one_strain_and_leaves_the_dense_law_alone() {
    // Unset, and dense with s = 1: the load's drag σA/V, bit for bit the law of before.
    let mut dense_spec = ShearCellSpec::seed(0.04, 950.0, 2.6);
    let dense = ShearCell::new(&dense_spec).unwrap();
    let load = 950.0 * dense.area() / 2.6;
    assert_eq!(dense.lid_damping().to_bits(), load.to_bits());
    dense_spec.servo_relaxation_strain = Some(1.0);
    let dense = ShearCell::new(&dense_spec).unwrap();
    assert_eq!(dense.lid_damping().to_bits(), load.to_bits());

    // Fast collisional with s = 1: the relaxation's M·V/(s·h0) is the larger.
    let mut spec = ShearCellSpec::seed(0.04, 25_000.0, 118.0);
    spec.max_overlap_ratio = 0.2;
    spec.servo_relaxation_strain = Some(1.0);
    let mut cell = ShearCell::new(&spec).unwrap();
    let h0 = spec.height_d * spec.d_m;
    let relax_strain = cell.lid_mass() / cell.lid_damping() * 118.0 / h0;
    assert!((relax_strain - 1.0).abs() < 1e-12, "{relax_strain}");
    let free_speed = 25_000.0 * cell.area() / cell.lid_damping();
    assert!(
        free_speed < spec.servo_max_speed_ratio * 118.0,
        "a free lid sinks at {free_speed} m/s"
    );
    // The budget over the loose start's compression: the speed limit took nothing.
    cell.run_strain(1.0).unwrap();
    let (mean, predicted) = window_mean(&mut cell, 2.0);
    assert!(
        (mean - predicted).abs() < 1e-3 * 25_000.0,
        "mean {mean} vs lid-law prediction {predicted}"
    );
}

#[test]
fn a_lighter_law_mass_relaxes_a_fast_lid_within_one_strain_and_leaves_the_dense_law_alone() {
    // Dense with s = 1: the platform's mass, bit for bit.
    let mut dense_spec = ShearCellSpec::seed(0.04, 950.0, 2.6);
    dense_spec.servo_inertia_strain = Some(1.0);
    let dense = ShearCell::new(&dense_spec).unwrap();
    assert_eq!(dense.servo_mass().to_bits(), dense.lid_mass().to_bits());

    // Fast collisional with s = 1: the law's mass is s·c·h0/V, the drag still σA/V.
    let mut spec = ShearCellSpec::seed(0.04, 25_000.0, 118.0);
    spec.max_overlap_ratio = 0.2;
    spec.servo_inertia_strain = Some(1.0);
    let mut cell = ShearCell::new(&spec).unwrap();
    let load = 25_000.0 * cell.area() / 118.0;
    assert_eq!(cell.lid_damping().to_bits(), load.to_bits());
    let h0 = spec.height_d * spec.d_m;
    let relax_strain = cell.servo_mass() / cell.lid_damping() * 118.0 / h0;
    assert!((relax_strain - 1.0).abs() < 1e-12, "{relax_strain}");
    // M V²/(σ A h0) ≈ 32 here: the law's mass is a thirtieth of the platform's.
    let ratio = cell.lid_mass() / cell.servo_mass();
    assert!((20.0..50.0).contains(&ratio), "M / M_s = {ratio}");
    cell.run_strain(1.0).unwrap();
    let (mean, predicted) = window_mean(&mut cell, 2.0);
    assert!(
        (mean - predicted).abs() < 1e-3 * 25_000.0,
        "mean {mean} vs lid-law prediction {predicted}"
    );

    // Below one step's strain (V·dt/h0) the update would overshoot: refused, with the key.
    let step_strain = 118.0 * cell.sim().config().dt / h0;
    spec.servo_inertia_strain = Some(0.5 * step_strain);
    let err = match ShearCell::new(&spec) {
        Err(e @ bagnold::Error::Invalid { .. }) => e.to_string(),
        other => panic!("s below one step accepted: {:?}", other.map(|_| ())),
    };
    assert!(err.contains("drive.servo_inertia_strain"), "{err}");
    spec.servo_inertia_strain = Some(2.0 * step_strain);
    assert!(ShearCell::new(&spec).is_ok());
}

/// The summary's `lid_budget` splits the window's lid-stress deviation into the servo's
/// terms, M Δw/A, c Δz/A and the speed limit's impulse J, each over σ T, exactly: the
/// step sums them as the lid law applies them (z advances with the w the drag used), so
/// only rounding separates their sum from the deviation (1e-9: ~10⁵ steps of sums of
/// order σ dt). A window over a fresh packing's compression, where the lid sinks at its
/// speed limit, has all three terms.
#[test]
fn the_lid_budget_adds_up_to_the_deviation() {
    use bagnold::shear::run::run_to_steady;
    let spec = ShearCellSpec::seed(0.01, 950.0, 4.0);
    let mut cell = ShearCell::new(&spec).unwrap();
    let (s, _) =
        run_to_steady(&mut cell, &bagnold::paper::window(0.0, 2.0, 0.1), |_, _| {}).unwrap();
    let b = s.lid_budget.expect("the budget is reported");
    let dev = s.lid_stress_deviation_rel.unwrap();
    let sum = b.momentum_rel + b.drag_rel + b.clamp_rel;
    assert!(
        (sum - dev).abs() < 1e-9,
        "budget {b:?} sums to {sum}, deviation {dev}"
    );
    assert!(
        b.clamp_rel.abs() > 1e-3 && b.drag_rel.abs() > 1e-3,
        "the compression hits the speed limit and moves the lid: {b:?}"
    );
}
