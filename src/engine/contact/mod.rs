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

/// Hertz maximum force, (4/3) E* √R* δmax^{3/2}.
pub fn hertz_max_force(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    4.0 / 3.0 * e_star * r_eff.sqrt() * hertz_max_overlap(m_eff, r_eff, e_star, v).powf(1.5)
}
