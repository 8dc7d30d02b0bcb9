//! Measurements in a spherical region of the shear cell (the paper's "measurement
//! sphere"): void ratio from exact particle–sphere volumes, the stress tensor (contact
//! and kinetic parts), and the velocity gradient by least squares.

pub mod batch_means;
pub mod geometry;
pub mod profiles;
pub mod velocity_gradient;

use serde::{Deserialize, Serialize};

use crate::engine::real::dot;
use crate::error::{Error, Result};
use crate::scene::shear_cell::ShearCell;

/// Centre and radius of the measurement sphere (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasurementSphere {
    /// Centre (m).
    pub center: [f64; 3],
    /// Radius (m).
    pub radius: f64,
}

/// Where to put the sphere: fixed in units of d, or (each `None`) the default, centred in
/// the cell at mid-height and as large as stays clear of both platforms' particles and
/// of its own periodic images.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpherePlacement {
    /// Centre in units of d (None: the cell centre at mid-height).
    pub center_d: Option<[f64; 3]>,
    /// Radius in units of d (None: as large as stays clear).
    pub radius_d: Option<f64>,
}

impl SpherePlacement {
    /// The sphere in the cell as it is now.
    pub fn resolve(&self, cell: &ShearCell) -> MeasurementSphere {
        let d = cell.spec.d_m;
        let rmax = 0.5 * cell.spec.dmax_ratio * d;
        let center = match self.center_d {
            Some(c) => [c[0] * d, c[1] * d, c[2] * d],
            None => [
                0.5 * cell.lx,
                0.5 * cell.ly,
                0.5 * (cell.bottom_z + cell.lid_z),
            ],
        };
        let radius = match self.radius_d {
            Some(r) => r * d,
            None => {
                // Clear of the lattice's particles (rmax) and of any frozen layer on them.
                let reach = rmax + cell.frozen_reach;
                let clear_platforms =
                    (center[2] - cell.bottom_z - reach).min(cell.lid_z - reach - center[2]);
                let clear_images = 0.5 * cell.lx.min(cell.ly) - rmax;
                clear_platforms.min(clear_images)
            }
        };
        MeasurementSphere { center, radius }
    }
}

/// One measurement. Stresses are compression positive (Pa), `stress[i][j]` = σ_ij.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Sample {
    /// Simulated time (s).
    pub time_s: f64,
    /// Nominal strain.
    pub strain: f64,
    /// Stress the lid felt (Pa).
    pub lid_stress_pa: f64,
    /// Void ratio e.
    pub void_ratio: f64,
    /// Solid fraction.
    pub solid_fraction: f64,
    /// Contact stress tensor (Pa).
    pub stress_contact_pa: [[f64; 3]; 3],
    /// Kinetic stress tensor (Pa).
    pub stress_kinetic_pa: [[f64; 3]; 3],
    /// Velocity gradient ∂u_i/∂x_j (1/s).
    pub grad_per_s: [[f64; 3]; 3],
    /// Shear rate ∂u_x/∂z (1/s).
    pub shear_rate_per_s: f64,
    /// σzz, contact + kinetic.
    pub sigma_n_pa: f64,
    /// |σxz|, contact + kinetic.
    pub tau_pa: f64,
    /// Particles touching the sphere.
    pub particles_in_sphere: usize,
    /// Touching contacts in the whole cell at the sampled step.
    #[serde(default)]
    pub contacts: usize,
}

/// Measure the cell now. The last step must have recorded its contacts
/// (`cell.sim.record_contacts = true` before it).
pub fn sample(cell: &ShearCell, sphere: &MeasurementSphere) -> Result<Sample> {
    sample_with(cell, sphere, true)
}

/// [`sample`], with the kinetic stress only when `kinetic` (a run's
/// `model.kinetic_stress`; off, the stress is the contact stress alone and
/// `stress_kinetic_pa` is zero).
pub fn sample_with(cell: &ShearCell, sphere: &MeasurementSphere, kinetic: bool) -> Result<Sample> {
    let sim = &cell.sim;
    let (h, c) = (&sim.particles.hot, &sim.particles.cold);
    let periodic = [Some(cell.lx), Some(cell.ly), None];
    let dom = &sim.domain;
    let rel = |p: [f64; 3]| {
        dom.min_image([
            p[0] - sphere.center[0],
            p[1] - sphere.center[1],
            p[2] - sphere.center[2],
        ])
    };
    let geo_err = |e| Error::caused("measurement sphere", e);
    let frac = geometry::region_fraction(
        sphere.center,
        sphere.radius,
        &h.pos.x,
        &h.pos.y,
        &h.pos.z,
        &c.radius,
        periodic,
    )
    .map_err(geo_err)?;
    let volume = frac.region_volume_m3;

    // Contact stress (1/V) Σ w_c f ⊗ l (Christoffersen et al. 1981), f the force on i,
    // l = x_i − x_j, each contact weighted by the fraction w_c of its branch segment
    // inside the sphere: the top-hat coarse-graining of the stress along the branch
    // (Goldhirsch 2010), which has no boundary bias for a uniform stress. Counting whole
    // contacts whose contact point is inside read 3.7 % high on a static packing.
    let mut sc = [[0.0; 3]; 3];
    for rec in &sim.contacts {
        let xi = rel(h.pos.get(rec.i as usize));
        let w = segment_fraction_in_sphere(xi, rec.branch, sphere.radius);
        if w > 0.0 {
            for (a, row) in sc.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v += w * rec.force[a] * rec.branch[b] / volume;
                }
            }
        }
    }

    // Particles touching the sphere, weighted by the fraction of their volume inside.
    let (mut pos, mut vel, mut mass, mut w) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for i in 0..sim.particles.len() {
        let r = rel(h.pos.get(i));
        let dist = dot(r, r).sqrt();
        let ri = c.radius[i];
        let inside = geometry::sphere_sphere_intersection_volume(ri, sphere.radius, dist);
        if inside > 0.0 {
            // Positions unwrapped next to the centre, so the fit sees no periodic jump.
            pos.push([
                sphere.center[0] + r[0],
                sphere.center[1] + r[1],
                sphere.center[2] + r[2],
            ]);
            vel.push(h.vel.get(i));
            mass.push(c.mass[i]);
            w.push((inside / geometry::sphere_volume_m3(ri)).min(1.0));
        }
    }
    let vg_err = |e| Error::caused("measurement sphere velocity fit", e);
    let fit = velocity_gradient::fit_velocity_gradient(&pos, &vel, Some(&w), sphere.center)
        .map_err(vg_err)?;
    let sk = if kinetic {
        velocity_gradient::fluctuation_kinetic_stress(&pos, &vel, &mass, Some(&w), &fit, volume)
            .map_err(vg_err)?
    } else {
        [[0.0; 3]; 3]
    };
    let total = |a: usize, b: usize| sc[a][b] + sk[a][b];
    Ok(Sample {
        time_s: sim.time,
        strain: cell.strain,
        lid_stress_pa: cell.lid_stress_pa,
        void_ratio: frac.void_ratio,
        solid_fraction: frac.solid_fraction,
        stress_contact_pa: sc,
        stress_kinetic_pa: sk,
        grad_per_s: fit.grad,
        shear_rate_per_s: fit.shear_rate_xz(),
        sigma_n_pa: total(2, 2),
        tau_pa: (0.5 * (total(0, 2) + total(2, 0))).abs(),
        particles_in_sphere: pos.len(),
        contacts: sim.stats.contacts,
    })
}

/// The cell now: its state and the default measurement sphere's sample
/// ([`ShearCell::snapshot`]); what the C ABI and the Python module hand out as a summary.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Snapshot {
    /// Simulated time (s).
    pub time_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Nominal shear strain ∫ V/h dt.
    pub strain: f64,
    /// Particles, platforms included.
    pub particles: usize,
    /// Mean diameter d (m).
    pub d_m: f64,
    /// Platform-to-platform height h (m).
    pub height_m: f64,
    /// The normal stress the servo holds (Pa).
    pub sigma_n_target_pa: f64,
    /// The shear velocity V (m/s).
    pub shear_velocity_m_per_s: f64,
    /// Normal stress the lid felt in the last step (Pa).
    pub lid_stress_pa: f64,
    /// Void ratio e in the sphere.
    pub void_ratio: f64,
    /// Solid fraction in the sphere.
    pub solid_fraction: f64,
    /// Shear rate γ̇ = ∂u/∂z in the sphere (1/s).
    pub shear_rate_per_s: f64,
    /// γ̇ d (m/s), the paper's collapsed rate.
    pub gamma_dot_d_m_per_s: f64,
    /// σzz in the sphere, contact plus kinetic (Pa).
    pub sigma_n_pa: f64,
    /// |σxz| in the sphere, contact plus kinetic (Pa).
    pub tau_pa: f64,
    /// Particles touching the sphere.
    pub particles_in_sphere: usize,
}

impl ShearCell {
    /// The measurement sphere's results now, between steps. Its stress needs the contacts
    /// of the last force pass: if that pass did not record them
    /// ([`ShearCell::set_record_contacts`]), a pass of the current state records them and
    /// the run is left bitwise as it was (its contact forces then read the velocities after
    /// the step's last half kick, not before it: a difference of that kick's damping).
    pub fn measure(&mut self, placement: &SpherePlacement) -> Result<Sample> {
        self.sim.ensure_contacts()?;
        let sphere = placement.resolve(self);
        sample(self, &sphere)
    }

    /// The profile across the gap now, in `bins` bins ([`profiles::profile_row`]; contacts
    /// as for [`ShearCell::measure`]).
    pub fn profile(&mut self, bins: usize) -> Result<profiles::Row> {
        if bins == 0 {
            return Err(Error::invalid("profile bins", bins, ">= 1"));
        }
        self.sim.ensure_contacts()?;
        Ok(profiles::profile_row(self, bins))
    }

    /// The cell's state and the default measurement sphere's sample now (see
    /// [`ShearCell::measure`]).
    pub fn snapshot(&mut self) -> Result<Snapshot> {
        let s = self.measure(&SpherePlacement::default())?;
        Ok(Snapshot {
            time_s: self.sim.time,
            steps: self.sim.steps,
            strain: self.strain,
            particles: self.sim.particles.len(),
            d_m: self.spec.d_m,
            height_m: self.height(),
            sigma_n_target_pa: self.target_sigma_pa,
            shear_velocity_m_per_s: self.spec.shear_velocity_m_per_s,
            lid_stress_pa: self.lid_stress_pa,
            void_ratio: s.void_ratio,
            solid_fraction: s.solid_fraction,
            shear_rate_per_s: s.shear_rate_per_s,
            gamma_dot_d_m_per_s: s.shear_rate_per_s * self.spec.d_m,
            sigma_n_pa: s.sigma_n_pa,
            tau_pa: s.tau_pa,
            particles_in_sphere: s.particles_in_sphere,
        })
    }
}

/// Fraction of the segment from x_i − l to x_i (positions relative to the sphere centre)
/// that lies inside a sphere of radius `r` at the origin.
fn segment_fraction_in_sphere(xi: [f64; 3], l: [f64; 3], r: f64) -> f64 {
    // p(t) = x_j + t l, t ∈ [0, 1], x_j = x_i − l: solve |p(t)|² = r².
    let xj = [xi[0] - l[0], xi[1] - l[1], xi[2] - l[2]];
    let a = dot(l, l);
    let b = 2.0 * dot(xj, l);
    let c = dot(xj, xj) - r * r;
    let disc = b * b - 4.0 * a * c;
    if a == 0.0 || disc <= 0.0 {
        return if c <= 0.0 { 1.0 } else { 0.0 };
    }
    let sq = disc.sqrt();
    let t0 = ((-b - sq) / (2.0 * a)).max(0.0);
    let t1 = ((-b + sq) / (2.0 * a)).min(1.0);
    (t1 - t0).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::segment_fraction_in_sphere;

    #[test]
    fn segment_fractions() {
        // Fully inside, fully outside, half in along a diameter.
        assert_eq!(
            segment_fraction_in_sphere([0.1, 0.0, 0.0], [0.2, 0.0, 0.0], 1.0),
            1.0
        );
        assert_eq!(
            segment_fraction_in_sphere([5.0, 0.0, 0.0], [0.2, 0.0, 0.0], 1.0),
            0.0
        );
        let f = segment_fraction_in_sphere([1.5, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0);
        assert!((f - 0.5).abs() < 1e-12, "{f}");
    }
}
