//! Range checks: every value against its allowed range, then the cross-field rules.

use super::error::ProfileError;
use super::Profile;
use std::fmt;

/// Floats as a user would write them: `-5`, `0.04`, `3250000000`, `1e-12`.
pub(super) fn show(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn check(ok: bool, key: &str, value: impl fmt::Display, allowed: &str) -> Result<(), ProfileError> {
    match ok {
        true => Ok(()),
        false => Err(ProfileError::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }),
    }
}

/// The range a float key allows; NaN fails every one.
#[derive(Clone, Copy)]
enum Bound {
    Above(f64),
    AtLeast(f64),
    /// (lo, hi]
    OpenClosed(f64, f64),
    /// (lo, hi)
    Open(f64, f64),
}

/// Check `v` against `bound`; `noun` and `unit` (may be empty) word the allowed range.
#[rustfmt::skip]
fn range(key: &str, v: f64, bound: Bound, noun: &str, unit: &str) -> Result<(), ProfileError> {
    let (ok, allowed) = match bound {
        Bound::Above(lo) => (v.is_finite() && v > lo, format!("a finite {noun} > {}", show(lo))),
        Bound::AtLeast(lo) => (v.is_finite() && v >= lo, format!("a finite {noun} >= {}", show(lo))),
        Bound::OpenClosed(lo, hi) => (v > lo && v <= hi, format!("a {noun} in ({}, {}]", show(lo), show(hi))),
        Bound::Open(lo, hi) => (v > lo && v < hi, format!("a {noun} in ({}, {})", show(lo), show(hi))),
    };
    let allowed = if unit.is_empty() { allowed } else { format!("{allowed} {unit}") };
    check(ok, key, show(v), &allowed)
}

impl Profile {
    /// Check every range, then the cross-field constraints; the first violation is returned.
    pub fn validate(&self) -> Result<(), ProfileError> {
        use Bound::*;
        let (m, p, c) = (&self.material, &self.particles, &self.cell);
        let (d, t, s) = (&self.drive, &self.time, &self.measure);
        #[rustfmt::skip]
        let rows = [
            ("material.young_pa", m.young_pa, Above(0.0), "modulus", "Pa"),
            ("material.poisson", m.poisson, Open(-1.0, 0.5), "ratio", ""),
            ("material.density_kg_m3", m.density_kg_m3, Above(0.0), "density", "kg/m3"),
            ("material.friction", m.friction, AtLeast(0.0), "coefficient", ""),
            ("material.restitution", m.restitution, OpenClosed(0.0, 1.0), "coefficient", ""),
            ("particles.d_m", p.d_m, Above(0.0), "diameter", "m"),
            ("particles.dmin_ratio", p.dmin_ratio, Above(0.0), "ratio", ""),
            ("particles.dmax_ratio", p.dmax_ratio, Above(0.0), "ratio", ""),
            ("cell.lx_d", c.lx_d, Above(0.0), "length", "(in d)"),
            ("cell.ly_d", c.ly_d, Above(0.0), "length", "(in d)"),
            ("cell.height_d", c.height_d, Above(0.0), "height", "(in d)"),
            ("cell.initial_solid_fraction", c.initial_solid_fraction, OpenClosed(0.0, 0.38),
                "solid fraction", "(random sequential packing)"),
            ("drive.sigma_n_pa", d.sigma_n_pa, Above(0.0), "stress", "Pa"),
            ("drive.shear_velocity_m_per_s", d.shear_velocity_m_per_s, Above(0.0), "speed", "m/s"),
            ("drive.servo_max_speed_ratio", d.servo_max_speed_ratio, OpenClosed(0.0, 1.0),
                "fraction", "of the shear velocity"),
            ("time.steps_per_contact", t.steps_per_contact, AtLeast(5.0), "step count", ""),
            ("time.impact_speed_m_per_s", t.impact_speed_m_per_s, AtLeast(0.0), "speed",
                "m/s (0: the shear velocity)"),
            ("time.skin_d", t.skin_d, OpenClosed(0.0, 1.0), "skin", "(in d)"),
            ("time.max_overlap_ratio", t.max_overlap_ratio, OpenClosed(0.0, 0.5), "fraction",
                "of the smaller radius"),
            ("measure.sample_every_strain", s.sample_every_strain, Above(0.0), "strain", ""),
            ("measure.min_strain", s.min_strain, AtLeast(0.0), "strain", ""),
            ("measure.tol_shear_rate_rel", s.tol_shear_rate_rel, Above(0.0), "relative error", ""),
            ("measure.tol_void_ratio_rel", s.tol_void_ratio_rel, Above(0.0), "relative error", ""),
            ("measure.max_strain", s.max_strain, Above(s.min_strain), "strain",
                "(measure.min_strain)"),
        ];
        for (key, v, bound, noun, unit) in rows {
            range(key, v, bound, noun, unit)?;
        }
        // Batch means need a sample in every batch of the measuring window.
        let window = (s.max_strain - s.min_strain) / s.batches as f64;
        let r_max = (c.lx_d.min(c.ly_d) / 2.0).min(c.height_d / 2.0);
        let r = s.sphere_radius_d;
        let o = s.sphere_center_d;
        let inside = |o: [f64; 3]| {
            o.iter()
                .zip([c.lx_d, c.ly_d, c.height_d])
                .all(|(&x, l)| x >= 0.0 && x <= l)
        };
        // An off-centre sphere must still clear both platforms, z = 0 and z = height_d.
        let clear = match (o, r) {
            (Some([_, _, z]), Some(r)) => z - r >= 0.0 && z + r <= c.height_d,
            _ => true,
        };
        let o_shown = o.map_or(String::new(), |o| {
            format!("[{}, {}, {}]", show(o[0]), show(o[1]), show(o[2]))
        });
        let r_shown = r.map_or(String::new(), show);
        #[rustfmt::skip]
        let rules = [
            // TOML integers are signed, so a larger seed could not be written back out.
            (i64::try_from(p.seed).is_ok(), "particles.seed", p.seed.to_string(),
                format!("an integer in 0..={}", i64::MAX)),
            (c.particles >= 50, "cell.particles", c.particles.to_string(),
                "a count >= 50, platforms included".to_string()),
            (s.batches >= 4, "measure.batches", s.batches.to_string(), "a count >= 4".to_string()),
            (p.dmin_ratio < p.dmax_ratio, "particles.dmin_ratio", show(p.dmin_ratio),
                format!("a ratio below particles.dmax_ratio ({})", show(p.dmax_ratio))),
            (s.sample_every_strain <= window, "measure.sample_every_strain",
                show(s.sample_every_strain),
                format!("a strain <= (max_strain - min_strain) / batches = {}", show(window))),
            (o.is_none_or(inside), "measure.sphere_center_d", o_shown,
                format!("a point in the cell (in d): x in [0, {}], y in [0, {}], z in [0, {}]",
                    show(c.lx_d), show(c.ly_d), show(c.height_d))),
            (r.is_none_or(|r| r.is_finite() && r > 0.0 && r <= r_max), "measure.sphere_radius_d",
                r_shown.clone(),
                format!("a radius > 0 and <= min(cell.lx_d, cell.ly_d, cell.height_d)/2 = {}",
                    show(r_max))),
            (clear, "measure.sphere_radius_d", r_shown,
                format!("a radius keeping the sphere centred at z = {} clear of both platforms \
                    (z = 0 and z = cell.height_d)", o.map_or(String::new(), |o| show(o[2])))),
        ];
        for (ok, key, value, allowed) in rules {
            check(ok, key, value, &allowed)?;
        }
        Ok(())
    }
}
