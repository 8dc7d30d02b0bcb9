//! Contact mechanics: the force law (paper Eq. 1–3) and the calibration of its damping.

pub mod calibration;
pub mod hertz_mindlin;
pub mod material;

pub use hertz_mindlin::{hertz_mindlin, ContactInput, ContactOutput, LawParts};

/// Hertz contact duration of a head-on elastic impact at relative speed `v`
/// (Johnson 1985, *Contact Mechanics*, ch. 11: tc = 2.868 (m*² / (R* E*² v))^{1/5}).
pub fn hertz_contact_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

/// Hertz maximum overlap, δmax = (15 m* v² / (16 E* √R*))^{2/5}.
pub fn hertz_max_overlap(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4)
}

/// The largest time step at which velocity Verlet integrates a Hertz–Mindlin contact of
/// impact speed `v` stably: 2/ω of its stiffest mode at the Hertz maximum overlap δmax,
/// where the tangent stiffnesses are largest. The normal mode has k = dFn/dδ =
/// 2E*√(R*δmax) (paper Eq. 1a) on the reduced mass m*; with `friction` the shear spring
/// ks = 8G*√(R*δmax) (Eq. 2b) acts on m*/3.5 when `rotation` is on (two solid spheres:
/// 1/m* plus r²/I = 5/(2m) each), on m* when it is off. Velocity Verlet is stable for
/// ω dt < 2 (undamped; damping lowers the bound by about its damping ratio). At ν = 0.34
/// with friction and rotation this is tc/3.4, tc the Hertz contact time.
pub fn verlet_stable_dt(
    m_eff: f64,
    r_eff: f64,
    e_star: f64,
    g_star: f64,
    v: f64,
    friction: bool,
    rotation: bool,
) -> f64 {
    let root = (r_eff * hertz_max_overlap(m_eff, r_eff, e_star, v)).sqrt();
    let mut omega2 = 2.0 * e_star * root / m_eff;
    if friction {
        let inv_mass = if rotation { 3.5 } else { 1.0 } / m_eff;
        omega2 = omega2.max(8.0 * g_star * root * inv_mass);
    }
    2.0 / omega2.sqrt()
}

/// Hertz maximum force, (4/3) E* √R* δmax^{3/2}.
pub fn hertz_max_force(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    4.0 / 3.0 * e_star * r_eff.sqrt() * hertz_max_overlap(m_eff, r_eff, e_star, v).powf(1.5)
}
