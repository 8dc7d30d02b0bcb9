//! One binary impact, sphere–sphere or sphere–wall: the impact-level check of the law.
//!
//! Geometry: the contact normal is +z (from body 2, or the wall, towards sphere 1). The
//! relative approach velocity makes the angle `angle_deg` with −z, tilted towards +x;
//! an initial spin is about +y (the axis normal to the plane of impact). Sphere–sphere
//! impacts start in the centre-of-mass frame. The time step is the Hertz contact time at
//! the normal approach speed divided by `steps_per_contact`.

use serde::Serialize;

use crate::engine::contact::material::{Material, PairCoeffs};
use crate::engine::contact::{hertz_contact_time, LawParts};
use crate::engine::domain::Domain;
use crate::engine::real::{dot, norm, sub};
use crate::engine::sim::{SimConfig, Simulation, Wall};
use crate::engine::store::{Kind, ParticleInit, Particles};
use crate::error::{Error, Result};

/// The impact to simulate.
#[derive(Clone, Copy, Debug)]
pub struct Impact {
    pub diameter_m: f64,
    /// Diameter of the second sphere; `None` means a rigid flat wall.
    pub diameter2_m: Option<f64>,
    pub speed_m_per_s: f64,
    pub angle_deg: f64,
    pub spin_rad_per_s: f64,
    pub material: Material,
    pub steps_per_contact: f64,
}

impl Impact {
    pub fn seed_default() -> Self {
        Self {
            diameter_m: 0.04,
            diameter2_m: Some(0.04),
            speed_m_per_s: 1.0,
            angle_deg: 0.0,
            spin_rad_per_s: 0.0,
            material: Material::seed_polystyrene(),
            steps_per_contact: 200.0,
        }
    }

    /// Refuse values outside their physical range, naming the CLI flag.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "a finite value > 0"))
            }
        };
        pos("--diameter", self.diameter_m)?;
        if let Some(d2) = self.diameter2_m {
            pos("--diameter2", d2)?;
        }
        pos("--speed", self.speed_m_per_s)?;
        pos("--young", self.material.young_pa)?;
        pos("--density", self.material.density_kg_m3)?;
        let m = &self.material;
        if !(m.poisson > -1.0 && m.poisson < 0.5) {
            return Err(Error::invalid("--poisson", m.poisson, "(-1, 0.5)"));
        }
        if !(m.restitution > 0.0 && m.restitution <= 1.0) {
            return Err(Error::invalid("--restitution", m.restitution, "(0, 1]"));
        }
        if !(m.friction.is_finite() && m.friction >= 0.0) {
            return Err(Error::invalid(
                "--friction",
                m.friction,
                "a finite value >= 0",
            ));
        }
        if !(self.angle_deg >= 0.0 && self.angle_deg < 90.0) {
            return Err(Error::invalid(
                "--angle-deg",
                self.angle_deg,
                "[0, 90) degrees from the contact normal",
            ));
        }
        if !self.spin_rad_per_s.is_finite() {
            return Err(Error::invalid(
                "--spin",
                self.spin_rad_per_s,
                "a finite value",
            ));
        }
        if !(self.steps_per_contact.is_finite() && self.steps_per_contact >= 5.0) {
            return Err(Error::invalid(
                "--steps-per-contact",
                self.steps_per_contact,
                "a number >= 5",
            ));
        }
        Ok(())
    }
}

/// What the impact produced. Keys are the `--json` output.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Rebound {
    pub normal_restitution: f64,
    /// Rebound over incident tangential velocity of the centre (relative, sphere–sphere).
    pub tangential_restitution: f64,
    /// Spin of sphere 1 about +y after the impact.
    pub rebound_spin_rad_per_s: f64,
    pub contact_duration_s: f64,
    pub max_overlap_m: f64,
    pub max_normal_force_n: f64,
    /// Angle of the rebound relative velocity from the contact normal.
    pub rebound_angle_deg: f64,
    pub dt_s: f64,
    pub steps: u64,
    /// Energy closure of the impact, (E_end − E_0 − W − S + D) / E_0 (see
    /// `Simulation::energy_residual`): zero for an exact integrator.
    pub energy_closure_rel: f64,
}

/// Simulate the impact until the bodies separate.
pub fn simulate(imp: &Impact) -> Result<Rebound> {
    imp.validate()?;
    let mat = imp.material;
    let r1 = 0.5 * imp.diameter_m;
    let rho = mat.density_kg_m3;
    let m1 = rho * 4.0 / 3.0 * std::f64::consts::PI * r1.powi(3);
    let wall_mat = Material::rigid_wall_for(&mat);
    let (r_eff, m_eff, coeffs) = match imp.diameter2_m {
        Some(d2) => {
            let r2 = 0.5 * d2;
            let m2 = rho * 4.0 / 3.0 * std::f64::consts::PI * r2.powi(3);
            (
                r1 * r2 / (r1 + r2),
                m1 * m2 / (m1 + m2),
                PairCoeffs::mix(&mat, &mat)?,
            )
        }
        None => (r1, m1, PairCoeffs::mix(&mat, &wall_mat)?),
    };
    let theta = imp.angle_deg.to_radians();
    let vn0 = imp.speed_m_per_s * theta.cos();
    let vt0 = imp.speed_m_per_s * theta.sin();
    let tc = hertz_contact_time(m_eff, r_eff, coeffs.e_star, vn0);
    let dt = tc / imp.steps_per_contact;
    // Start a few steps before touching, so the first contact step is a small overlap.
    let gap = 2.0 * vn0 * dt;
    let vrel = [vt0, 0.0, -vn0];

    let mut particles = Particles::new();
    let mut init = ParticleInit {
        pos: [0.0; 3],
        vel: [0.0; 3],
        omega: [0.0, imp.spin_rad_per_s, 0.0],
        radius: r1,
        density: rho,
        kind: Kind::Free,
        material: 0,
        group: 0,
    };
    let mut walls = Vec::new();
    let mut materials = vec![mat];
    match imp.diameter2_m {
        Some(d2) => {
            let r2 = 0.5 * d2;
            let m2 = rho * 4.0 / 3.0 * std::f64::consts::PI * r2.powi(3);
            let f1 = m2 / (m1 + m2);
            init.pos = [0.0, 0.0, r1 + r2 + gap];
            init.vel = [vrel[0] * f1, 0.0, vrel[2] * f1];
            particles.push(init);
            particles.push(ParticleInit {
                pos: [0.0; 3],
                vel: [-vrel[0] * (1.0 - f1), 0.0, -vrel[2] * (1.0 - f1)],
                omega: [0.0; 3],
                radius: r2,
                ..init
            });
        }
        None => {
            init.pos = [0.0, 0.0, r1 + gap];
            init.vel = vrel;
            particles.push(init);
            materials.push(wall_mat);
            walls.push(Wall {
                point: [0.0; 3],
                normal: [0.0, 0.0, 1.0],
                velocity: [0.0; 3],
                material: 1,
            });
        }
    }
    let mut cfg = SimConfig::new(dt, 0.1 * r1);
    cfg.parts = LawParts {
        friction: mat.friction > 0.0,
        damping: mat.restitution < 1.0,
    };
    cfg.morton_reorder = false;
    cfg.check_every = 0;
    let mut sim = Simulation::new(particles, Domain::open(), materials, walls, cfg)?;
    sim.record_contacts = true;

    let relative = |s: &Simulation| -> ([f64; 3], f64) {
        let h = &s.particles.hot;
        let i1 = s.index_of(0).expect("sphere 1");
        let v1 = h.vel.get(i1);
        let z1 = h.pos.z[i1];
        match s.particles.len() {
            2 => {
                let i2 = 1 - i1;
                let v2 = h.vel.get(i2);
                let dist = norm(sub(h.pos.get(i1), h.pos.get(i2)));
                (sub(v1, v2), r1 + s.particles.cold.radius[i2] - dist)
            }
            _ => (v1, r1 - z1),
        }
    };

    // End-of-contact indicator χ, in units of length: with F_raw = δ^{1/4} ψ the unclamped
    // normal force, ψ = K√R* δ^{5/4} − γ√m* R*^{1/4} vn, χ = sign(ψ)|ψ/(K√R*)|^{4/5}. For an
    // elastic contact χ = δ, linear in time at the contact's end; with damping it crosses
    // zero where the no-tension rule ends the contact. Both ends are interpolated linearly.
    let k = coeffs.k_hertz * r_eff.sqrt();
    let gamma = if mat.restitution < 1.0 {
        coeffs.gamma_n * m_eff.sqrt() * r_eff.powf(0.25)
    } else {
        0.0
    };
    let chi = |overlap: f64, vn: f64| {
        let psi = if overlap > 0.0 {
            k * overlap.powf(1.25) - gamma * vn
        } else {
            -k * (-overlap).powf(1.25)
        };
        psi.signum() * (psi.abs() / k).powf(0.8)
    };
    let max_steps = (200.0 * imp.steps_per_contact) as u64 + 100;
    let (mut max_overlap, mut max_force) = (0.0f64, 0.0f64);
    let (mut t_start, mut t_end) = (None, None);
    let (v0, overlap0) = relative(&sim);
    let (mut prev_overlap, mut prev_chi) = (overlap0, chi(overlap0, v0[2]));
    while sim.steps < max_steps {
        sim.step()?;
        let (v, overlap) = relative(&sim);
        let fn_total = sim
            .contacts
            .first()
            .map(|c| dot(c.force, [0.0, 0.0, 1.0]).abs())
            .unwrap_or(0.0);
        max_overlap = max_overlap.max(overlap);
        max_force = max_force.max(fn_total);
        let c = chi(overlap, v[2]);
        if t_start.is_none() && overlap > 0.0 {
            let w = -prev_overlap / (overlap - prev_overlap);
            t_start = Some(sim.time - dt + w * dt);
        } else if t_start.is_some() && t_end.is_none() && c <= 0.0 && prev_chi > 0.0 {
            let w = prev_chi / (prev_chi - c);
            t_end = Some(sim.time - dt + w * dt);
        }
        prev_overlap = overlap;
        prev_chi = c;
        if t_end.is_some() && overlap <= 0.0 {
            break;
        }
    }
    let (t_start, t_end) = match (t_start, t_end) {
        (Some(a), Some(b)) => (a, b),
        _ => {
            return Err(Error::Unstable(format!(
                "the bodies did not separate within {max_steps} steps (dt = {dt:.3e} s)"
            )))
        }
    };
    let (v, _) = relative(&sim);
    let i1 = sim.index_of(0).expect("sphere 1");
    let vn1 = v[2];
    let vt1 = v[0];
    Ok(Rebound {
        normal_restitution: vn1 / vn0,
        tangential_restitution: if vt0 != 0.0 { vt1 / vt0 } else { 0.0 },
        rebound_spin_rad_per_s: sim.particles.hot.omega.y[i1],
        contact_duration_s: t_end - t_start,
        max_overlap_m: max_overlap,
        max_normal_force_n: max_force,
        rebound_angle_deg: vt1.atan2(vn1).to_degrees(),
        dt_s: dt,
        steps: sim.steps,
        energy_closure_rel: sim.energy_residual() / sim.ledger.initial_energy,
    })
}
