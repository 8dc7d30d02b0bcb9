//! Oblique impact of a sphere on a rigid wall (Chung & Ooi 2011, test 4).
//!
//! Alumina sphere (E 3.8e11 Pa, ν 0.23, ρ 4000, R 2.5 mm) at 3.9 m/s, μ 0.092, ε 0.98,
//! angles 5°–85° from the normal. Contract:
//! - above the critical angle, tan θ ≥ 3.5 μ(1+ε), where the contact slides throughout,
//!   the rebound tangential velocity of the centre and the spin are within 1 % of
//!   rigid-body sliding theory, 1 − μ(1+ε)/tan θ and 5μ(1+ε)v cos θ/(2R). The tolerance
//!   allows for the damping part of the normal impulse, which the Coulomb limit (on the
//!   elastic force only, Eq. 1c) does not see, and the lever arm R − δ instead of R;
//! - below it, where the contact sticks for part of the impact, the tangential
//!   restitution lies above the sliding line and the spin is smaller than sliding theory
//!   gives (Mindlin stick–slip, Maw et al. 1976).

use bagnold::engine::contact::material::{Damping, Material};
use bagnold::scene::impact::{simulate, Impact};

const MU: f64 = 0.092;
const EPS: f64 = 0.98;
const R: f64 = 0.0025;
const V: f64 = 3.9;

fn impact(angle_deg: f64) -> (f64, f64) {
    let mat = Material {
        young_pa: 3.8e11,
        poisson: 0.23,
        density_kg_m3: 4000.0,
        friction: MU,
        restitution: EPS,
        damping: Damping::Restitution,
        rigid: false,
    };
    let r = simulate(&Impact {
        diameter_m: 2.0 * R,
        diameter2_m: None,
        speed_m_per_s: V,
        angle_deg,
        spin_rad_per_s: 0.0,
        material: mat,
        steps_per_contact: 400.0,
    })
    .expect("impact runs");
    (r.tangential_restitution, r.rebound_spin_rad_per_s)
}

fn sliding(angle_deg: f64) -> (f64, f64) {
    let t = angle_deg.to_radians();
    (
        1.0 - MU * (1.0 + EPS) / t.tan(),
        5.0 * MU * (1.0 + EPS) * V * t.cos() / (2.0 * R),
    )
}

#[test]
fn gross_sliding_matches_rigid_body_theory() {
    let crit = (3.5 * MU * (1.0 + EPS)).atan().to_degrees();
    let mut checked = 0;
    for k in 1..=17 {
        let a = 5.0 * k as f64;
        if a <= crit {
            continue;
        }
        let (et, w) = impact(a);
        let (et0, w0) = sliding(a);
        assert!(
            ((et - et0) / et0).abs() < 0.01,
            "{a}°: et {et:.5} vs {et0:.5}"
        );
        assert!(((w - w0) / w0).abs() < 0.01, "{a}°: spin {w:.3} vs {w0:.3}");
        checked += 1;
    }
    assert!(checked >= 10);
}

#[test]
fn partial_sticking_below_the_critical_angle() {
    let crit = (3.5 * MU * (1.0 + EPS)).atan().to_degrees();
    for a in [5.0, 10.0, 15.0, 20.0, 25.0, 30.0] {
        assert!(a < crit);
        let (et, w) = impact(a);
        let (et0, w0) = sliding(a);
        assert!(et > et0, "{a}°: et {et:.5} not above sliding line {et0:.5}");
        assert!(
            w.abs() < w0.abs(),
            "{a}°: spin {w:.3} not below sliding {w0:.3}"
        );
        assert!(w > 0.0, "{a}°: friction spins the sphere forward, got {w}");
    }
}
