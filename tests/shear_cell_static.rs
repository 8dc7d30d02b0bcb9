//! A static compressed packing in the shear cell: servo and stress measurement agree.
//!
//! Contract: with the bottom platform at rest, the servo compresses the packing to the
//! target stress; once it is static (kinetic pressure below 1e-5 of the target and the lid
//! within 0.2 % of it for 5000 steps),
//! (a) the lid stress equals the target within 1 %, and (b) the contact stress σzz that
//! the measurement sphere reports, (1/V) Σ f ⊗ l over contacts inside it, equals the lid
//! stress within 2 % (the tolerance). Without gravity a static packing carries a
//! σzz whose average over any horizontal slab equals the lid stress, but force chains
//! make it vary from place to place: one sphere of radius ≈ 3.8 d read 3.7–4.7 % high.
//! So the sphere is moved over a 3 × 3 grid of centres spanning the periodic cell at
//! mid-height and the readings averaged, which approximates the slab average.

use bagnold::measure::{sample, SpherePlacement};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec, BOTTOM};

#[test]
fn static_packing_contact_stress_equals_lid_stress() {
    // V only sets the lid's drag σA/V and speed limit here (the bottom is held still):
    // 1 m/s, a drag that settles the packing within the step budget.
    let mut spec = ShearCellSpec::seed(0.01, 2000.0, 1.0);
    spec.servo_max_speed_ratio = 1.0;
    spec.impact_speed_m_per_s = Some(1.0);
    spec.steps_per_contact = 30.0;
    let mut cell = ShearCell::new(&spec).unwrap();
    // Hold the bottom platform still: a pure compression.
    for i in 0..cell.sim().particles().len() {
        if cell.sim().particles().cold().group[i] == BOTTOM {
            cell.sim_mut().set_velocity(i, [0.0; 3]).unwrap();
        }
    }
    let mut settled = false;
    let mut quiet = 0;
    for _ in 0..1000 {
        cell.run(500).unwrap();
        let ke = cell.sim().particles().kinetic_energy();
        // Static: the kinetic pressure 2KE/(3V) is below 1e-5 of the target (rattlers
        // in their cages keep some kinetic energy without a contact to lose it to) and
        // the lid stress within 0.2 % of it, for ten checks (5000 steps) in a row.
        let volume = cell.area() * cell.height();
        if 2.0 * ke / (3.0 * volume) < 1e-5 * spec.sigma_n_pa
            && (cell.lid_stress_pa() / spec.sigma_n_pa - 1.0).abs() < 0.002
        {
            quiet += 1;
        } else {
            quiet = 0;
        }
        if quiet == 10 {
            settled = true;
            break;
        }
    }
    assert!(
        settled,
        "packing did not settle: lid {} Pa, h {} d, ke/elastic {}",
        cell.lid_stress_pa(),
        cell.height() / spec.d_m,
        cell.sim().particles().kinetic_energy() / cell.sim().stats().elastic_energy
    );
    cell.set_record_contacts(true);
    cell.step().unwrap();
    let base = SpherePlacement::default().resolve(&cell);
    let (lid, mut szz) = (cell.lid_stress_pa(), 0.0);
    for ix in 0..3 {
        for iy in 0..3 {
            let mut sphere = base;
            sphere.center[0] += ix as f64 * cell.lx() / 3.0;
            sphere.center[1] += iy as f64 * cell.ly() / 3.0;
            let s = sample(&cell, &sphere).unwrap();
            szz += s.stress_contact_pa[2][2] / 9.0;
        }
    }
    eprintln!(
        "lid {lid:.2} Pa, sphere σzz {szz:.2} Pa, ratio {:.4}",
        szz / lid
    );
    assert!((lid / spec.sigma_n_pa - 1.0).abs() < 0.01, "lid {lid}");
    assert!(
        (szz / lid - 1.0).abs() < 0.02,
        "sphere σzz {szz} vs lid {lid}"
    );
}
