//! Elastic Hertz impacts against Hertz theory (Chung & Ooi 2011, tests 1 and 2).
//!
//! Contract: with ε = 1 and no friction, the simulated maximum overlap, maximum normal
//! force and contact duration are within 0.5 % of the analytic Hertz values
//! (Johnson 1985, *Contact Mechanics*, ch. 11: δmax = (15 m* v²/(16 E* √R*))^{2/5},
//! Fmax = (4/3)E*√R* δmax^{3/2},
//! tc = 2.868 (m*²/(R* E*² v))^{1/5}). The tolerance is the issue's; at 200 steps per
//! contact the discretisation error is ~1e-4 (peak sampling O((dt/tc)²), duration
//! interpolated at both ends), and the constant 2.868 itself is quoted to 4 figures.

use bagnold::engine::contact::material::{Damping, Material};
use bagnold::engine::contact::{hertz_contact_time, hertz_max_force, hertz_max_overlap};
use bagnold::scene::impact::{simulate, Impact};

fn elastic(young: f64, poisson: f64, density: f64) -> Material {
    Material {
        young_pa: young,
        poisson,
        density_kg_m3: density,
        friction: 0.0,
        restitution: 1.0,
        damping: Damping::Restitution,
        rigid: false,
    }
}

fn check(imp: &Impact, m_eff: f64, r_eff: f64, e_star: f64) {
    let v = imp.speed_m_per_s;
    let r = simulate(imp).expect("impact runs");
    let want = [
        (
            "max overlap",
            r.max_overlap_m,
            hertz_max_overlap(m_eff, r_eff, e_star, v),
        ),
        (
            "max force",
            r.max_normal_force_n,
            hertz_max_force(m_eff, r_eff, e_star, v),
        ),
        (
            "duration",
            r.contact_duration_s,
            hertz_contact_time(m_eff, r_eff, e_star, v),
        ),
    ];
    for (what, got, exp) in want {
        let rel = (got - exp) / exp;
        assert!(
            rel.abs() < 5e-3,
            "{what}: got {got:.6e}, Hertz {exp:.6e}, rel {rel:.2e}"
        );
    }
    assert!(
        (r.normal_restitution - 1.0).abs() < 1e-3,
        "{}",
        r.normal_restitution
    );
}

#[test]
fn chung_ooi_test1_glass_spheres() {
    // Two glass spheres, R = 10 mm, 20 m/s relative (±10 m/s).
    let mat = elastic(4.8e10, 0.20, 2800.0);
    let r = 0.01;
    let m = 2800.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let imp = Impact {
        diameter_m: 2.0 * r,
        diameter2_m: Some(2.0 * r),
        speed_m_per_s: 20.0,
        angle_deg: 0.0,
        spin_rad_per_s: 0.0,
        material: mat,
        steps_per_contact: 200.0,
    };
    let e_star = 4.8e10 / (2.0 * (1.0 - 0.04));
    check(&imp, m / 2.0, r / 2.0, e_star);
}

#[test]
fn chung_ooi_test1_limestone_spheres() {
    let mat = elastic(2.0e10, 0.25, 2500.0);
    let r = 0.01;
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let imp = Impact {
        diameter_m: 2.0 * r,
        diameter2_m: Some(2.0 * r),
        speed_m_per_s: 20.0,
        angle_deg: 0.0,
        spin_rad_per_s: 0.0,
        material: mat,
        steps_per_contact: 200.0,
    };
    check(&imp, m / 2.0, r / 2.0, 2.0e10 / (2.0 * (1.0 - 0.0625)));
}

#[test]
fn chung_ooi_test2_aluminium_and_magnesium_on_wall() {
    for (young, nu, rho) in [(7.0e10, 0.30, 2699.0), (4.0e10, 0.35, 1800.0)] {
        let r = 0.1;
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let imp = Impact {
            diameter_m: 2.0 * r,
            diameter2_m: None,
            speed_m_per_s: 0.2,
            angle_deg: 0.0,
            spin_rad_per_s: 0.0,
            material: elastic(young, nu, rho),
            steps_per_contact: 200.0,
        };
        // Sphere on a rigid wall: E* = E/(1−ν²), R* = R, m* = m.
        check(&imp, m, r, young / (1.0 - nu * nu));
    }
}
