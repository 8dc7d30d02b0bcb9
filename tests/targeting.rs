//! Void-ratio targeting (`bagnold target`) converges from either side.
//!
//! Contract: for the seed cell at 25 kPa (d = 1 cm), a target e = 0.90 is reached within
//! ±0.01 in at most 8 trials from a start V 3× too low (8.3 m/s) and 3× too high
//! (75 m/s), and both searches end at speeds within 40 % of each other (the starts are 9×
//! apart). The tolerance is ±0.01, not the CLI default ±0.005, because each trial here
//! averages only 4 strain units: a single window's e scatters by ±0.01–0.03 at one V
//! (measured), so ±0.005 needs windows several times longer than CI can afford.
//!
//! The speeds' bound was 25 % until 2026-12-25, when a new realisation (the neighbour list
//! rebuilt for a fitted flow: other rebuild steps, other sums) ended the searches at 24.7
//! and 33.4 m/s, 26 % apart, both within the ±0.01 band (e 0.893 and 0.903). 25 % was
//! tighter than that band allows: on the low search's branch e rose 0.837 → 0.893 from
//! 12.45 to 24.7 m/s, 0.08 per e-fold of V, so the band's width 0.02 alone spans 0.25 in
//! ln V (28 % in V), and the two searches arrive on different branches (compacting from
//! below, dilated from above: 0.903 at 33.4 after 1.133 at 50). 40 % holds that band with
//! the trials' scatter and still fails a search left near either start.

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
    assert!((lo / hi - 1.0).abs() < 0.40, "ended at {lo} and {hi} m/s");
}
