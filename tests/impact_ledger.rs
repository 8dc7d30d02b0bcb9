//! An impact on a wall closes its energy ledger as a sphere–sphere impact does.
//!
//! A sphere–sphere impact of equal spheres and a sphere–wall impact at the same approach
//! speed and angle are the same dimensionless contact problem: R* and m* halve, E* and
//! G* halve, and the tangential effective mass stays 2/7 of m* (1/m_t = 1/m* + R²/I per
//! body), so at the same steps per contact the integrator makes the same relative error
//! in both. Contract, at 200 steps per contact with friction and damping on, for angles
//! 0°–80° (sticking, stick–slip and sliding contacts):
//! - each closure (E_end − E_0 − W − S + D) / E_0 is below 2e-3 in magnitude (the
//!   integrator's error at this resolution; measured at most 1.2e-3);
//! - the wall's closure equals the sphere–sphere one within 10 % of it or 5e-5, whichever
//!   is larger (measured: within 9 %, or 3.5e-6 where both are near zero; the lever arm
//!   R − δ against R − δ/2 is the only difference). The Mindlin stiffness energy S of a
//!   wall contact booked twice moves the wall's closure by 9e-4 at 20° and 7e-3 at 60°,
//!   far outside this band.

use bagnold::engine::contact::material::Material;
use bagnold::scene::impact::{simulate, Impact};

fn closure(angle_deg: f64, wall: bool) -> f64 {
    let imp = Impact {
        angle_deg,
        diameter2_m: (!wall).then_some(0.04),
        ..Impact::seed_default()
    };
    assert_eq!(imp.material, Material::seed_polystyrene());
    simulate(&imp).unwrap().energy_closure_rel
}

#[test]
fn wall_and_sphere_impacts_close_alike() {
    for angle in [0.0, 20.0, 40.0, 60.0, 80.0] {
        let (sphere, wall) = (closure(angle, false), closure(angle, true));
        for (what, c) in [("sphere", sphere), ("wall", wall)] {
            assert!(c.abs() < 2e-3, "{what} at {angle}°: closure {c:.3e}");
        }
        let band = (0.1 * sphere.abs()).max(5e-5);
        assert!(
            (wall - sphere).abs() < band,
            "{angle}°: wall closure {wall:.4e} against sphere {sphere:.4e} (band {band:.1e})"
        );
    }
}
