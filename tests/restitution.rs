//! Restitution of head-on impacts in both damping calibrations.
//!
//! Contract:
//! - `restitution` mode: the measured normal restitution is within 0.1 % of the requested
//!   ε for ε ∈ {0.3, 0.5, 0.75, 0.9} at 0.01, 0.1, 1 and 10 m/s, sphere–sphere and
//!   sphere–wall, at 500 steps per contact. 500 because the error falls only like
//!   N^{-0.8} to N^{-1.5}: velocity Verlet evaluates the dashpot with the half-step
//!   velocity (a first-order error that grows with the damping) and the contact's ends
//!   are non-smooth (the δ^{1/4} dashpot switches on at first touch, the no-tension cut
//!   switches the force off). Measured: ε = 0.3 is 1.0e-3 low at N = 200 and 6.6e-4 at
//!   N = 400; ε = 0.75 is 2.3e-4 high at N = 200.
//! - the error falls monotonically as steps per contact grow (100 → 200 → 400 → 800).
//! - `seed-formula` mode (Eq. 3c's linear β) is velocity independent too but misses ε:
//!   at ε = 0.75 it gives 0.744 (tangent k) and 0.784 (secant k), the values of an
//!   independent computation of the same dimensionless impact, within 2e-3 (their
//!   third figure).

use bagnold::engine::contact::material::{Damping, DampingStiffness, Material};
use bagnold::scene::impact::{simulate, Impact};

fn impact(eps: f64, v: f64, wall: bool, n: f64, damping: Damping) -> f64 {
    let mat = Material {
        restitution: eps,
        friction: 0.0,
        damping,
        ..Material::seed_polystyrene()
    };
    let imp = Impact {
        diameter_m: 0.04,
        diameter2_m: if wall { None } else { Some(0.04) },
        speed_m_per_s: v,
        angle_deg: 0.0,
        spin_rad_per_s: 0.0,
        material: mat,
        steps_per_contact: n,
    };
    simulate(&imp).expect("impact runs").normal_restitution
}

#[test]
fn restitution_mode_hits_eps_at_every_speed() {
    for &eps in &[0.3, 0.5, 0.75, 0.9] {
        for &v in &[0.01, 0.1, 1.0, 10.0] {
            for wall in [false, true] {
                let e = impact(eps, v, wall, 500.0, Damping::Restitution);
                let rel = (e - eps) / eps;
                assert!(
                    rel.abs() < 1e-3,
                    "eps {eps} v {v} wall {wall}: measured {e:.6} (rel {rel:.2e})"
                );
            }
        }
    }
}

#[test]
fn error_falls_with_resolution() {
    for &eps in &[0.3, 0.75] {
        let errs: Vec<f64> = [100.0, 200.0, 400.0, 800.0]
            .iter()
            .map(|&n| (impact(eps, 1.0, false, n, Damping::Restitution) - eps).abs() / eps)
            .collect();
        for w in errs.windows(2) {
            assert!(w[1] < w[0], "eps {eps}: errors {errs:?} do not fall");
        }
        assert!(
            errs[3] < errs[0] / 2.5,
            "eps {eps}: errors {errs:?} fall too slowly"
        );
    }
}

#[test]
fn seed_formula_misses_eps_by_the_reference_amount() {
    for (stiffness, want) in [
        (DampingStiffness::Tangent, 0.744),
        (DampingStiffness::Secant, 0.784),
    ] {
        let d = Damping::SeedFormula { stiffness };
        let e_slow = impact(0.75, 0.1, false, 400.0, d);
        let e_fast = impact(0.75, 10.0, false, 400.0, d);
        assert!(
            (e_slow - want).abs() < 2e-3,
            "{stiffness:?}: {e_slow} vs {want}"
        );
        // Velocity independence of the δ^{1/4} dashpot, to the discretisation error.
        assert!((e_slow - e_fast).abs() < 5e-4, "{e_slow} vs {e_fast}");
    }
}
