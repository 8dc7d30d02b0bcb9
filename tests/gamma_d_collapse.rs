//! The paper's central claim (its Table 2): at one σn and void ratio, γ̇d is the same for
//! d = 1 mm, 1 cm and 4 cm.
//!
//! Contract: the 912-particle cell at 950 Pa with the same shear velocity V (the
//! dimensionless set-up: with σn, ρp and E fixed, V sets the inertial number) gives γ̇d
//! and e that agree within 1 % across the three sizes. Why it must hold: with σn, ρp and
//! E the same, the Hertz–Mindlin dynamics are exactly self-similar in d (forces ∝ E d²,
//! dashpot forces ∝ d², times ∝ d, and every rule of the scene — cell, skin, time step,
//! servo, sampling — is in units of d or of strain), so the three runs differ only by
//! round-off, which the flow's chaos amplifies into statistically independent
//! realisations of one steady state. A failure means a rule of the engine is not
//! scale-free. The averaging window (strain 3–15) keeps the statistical scatter of γ̇d
//! below 1 %.

use bagnold::run::{run_to_steady, RunSettings, Summary};
use bagnold::scene::shear_cell::{ShearCell, ShearCellSpec};

fn run(d: f64) -> Summary {
    let spec = ShearCellSpec::seed(d, 950.0, 4.0);
    let mut cell = ShearCell::new(&spec).unwrap();
    let settings = RunSettings {
        min_strain: 3.0,
        max_strain: 15.0,
        tol_shear_rate_rel: 0.0,
        tol_void_ratio_rel: 0.0,
        ..RunSettings::default()
    };
    run_to_steady(&mut cell, &settings, |_, _| {}).unwrap().0
}

#[test]
fn gamma_dot_d_is_unique_across_sizes() {
    let runs: Vec<Summary> = [0.04, 0.01, 0.001].into_iter().map(run).collect();
    let r = &runs[0];
    for s in &runs[1..] {
        let dg = s.gamma_dot_d_m_per_s / r.gamma_dot_d_m_per_s - 1.0;
        let de = s.void_ratio / r.void_ratio - 1.0;
        eprintln!(
            "d {} m: γ̇d {:.4} ± {:.4} (4 cm {:.4} ± {:.4}), e {:.4} (4 cm {:.4})",
            s.d_m,
            s.gamma_dot_d_m_per_s,
            s.shear_rate_per_s_stderr * s.d_m,
            r.gamma_dot_d_m_per_s,
            r.shear_rate_per_s_stderr * r.d_m,
            s.void_ratio,
            r.void_ratio
        );
        assert!(dg.abs() < 0.01, "γ̇d differs by {dg:.3e} at d = {}", s.d_m);
        assert!(de.abs() < 0.01, "e differs by {de:.3e} at d = {}", s.d_m);
        // γ̇ itself scales as 1/d.
        let ratio = s.shear_rate_per_s / r.shear_rate_per_s;
        assert!((ratio * s.d_m / r.d_m - 1.0).abs() < 0.01, "γ̇ ratio {ratio}");
    }
}
