//! Void-ratio targeting (`bagnold target`) converges from either side.
//!
//! Contract: for the seed cell at 25 kPa (d = 1 cm), a target e = 0.90 is reached within
//! ±0.01 in at most 8 trials from a start V 3× too low (8.3 m/s) and 3× too high
//! (75 m/s), and both searches end at speeds within 25 % of each other. The tolerance is
//! ±0.01, not the CLI default ±0.005, because each trial here averages only 4 strain
//! units: a single window's e scatters by ±0.01–0.03 at one V (measured), so ±0.005 needs
//! windows several times longer than CI can afford.

use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};
use bagnold::shear::run::RunSettings;
use bagnold::shear::target::{target_void_ratio, TargetSettings};

fn search(v0: f64) -> f64 {
    let spec = ShearCellSpec::seed(0.01, 25_000.0, v0);
    let mut cell = ShearCell::new(&spec).unwrap();
    let run = RunSettings {
        min_strain: 3.0,
        max_strain: 7.0,
        tol_void_ratio_rel: 1e-9,
        ..RunSettings::default()
    };
    let t = TargetSettings {
        void_ratio: 0.9,
        tolerance: 0.01,
        max_trials: 8,
        retrial: None,
    };
    let r = target_void_ratio(&mut cell, &run, &t, |_| {}).unwrap();
    let path: Vec<(f64, f64)> = r
        .trials
        .iter()
        .map(|t| (t.shear_velocity_m_per_s, t.void_ratio))
        .collect();
    assert!(r.converged, "from V = {v0}: trials {path:?}");
    r.shear_velocity_m_per_s
}

#[test]
fn converges_from_three_times_too_low_and_too_high() {
    let lo = search(8.3);
    let hi = search(75.0);
    assert!((lo / hi - 1.0).abs() < 0.25, "ended at {lo} and {hi} m/s");
}
